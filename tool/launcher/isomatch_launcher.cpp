// bin/isomatch: starts the tool (ISOMATCH_TOOL_PATH, relative to this program's folder) with
// glibc's transparent huge pages for its heap. glibc reads the tunable glibc.malloc.hugetlb=1 only
// when a process starts, so it has to be in the environment before the tool starts; this program
// links the C library alone, so setting it here costs a start of about 1 ms, where the tool
// executing itself again had cost a second start of the tool and its libraries (4-5 ms:
// CGAL's GMP and MPFR, Boost.Iostreams and its four codecs, TBB, libstdc++; doc/results.md).
// The sparse triangular solves and the factorizations walk tens of megabytes, and with 4 KB pages
// the TLB misses and page faults cost a third of `spectrum --k 11` on the median TOSCA mesh.
// Only the C library on purpose: no iostreams, no std::string.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

#ifndef ISOMATCH_TOOL_PATH
#error "ISOMATCH_TOOL_PATH (the tool's path relative to this program's folder) is not defined"
#endif

namespace {

constexpr int exit_internal_error = 4;  // the tool's code for "internal error" (isomatch --help)

/// Whether the kernel gives the heap huge pages only when asked ("[madvise]", the usual default;
/// with "[always]" it gives them anyway, with "[never]" not at all).
bool huge_pages_on_request() {
  std::FILE* file = std::fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
  if (!file) return false;
  char mode[128] = {};
  const bool read = std::fgets(mode, sizeof mode, file) != nullptr;
  std::fclose(file);
  return read && std::strstr(mode, "[madvise]") != nullptr;
}

/// Adds glibc.malloc.hugetlb=1 to GLIBC_TUNABLES, keeping the caller's other tunables; a caller
/// who set glibc.malloc.hugetlb has chosen. Not for index: with one mesh per core the two cores
/// share the memory bus, and huge pages gained nothing there (TOSCA, --jobs 2: 27.2 s without,
/// 27.4 s with) but 46 MB of peak memory (278 against 324 MB).
void ask_for_huge_pages(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "index") == 0) return;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb")) return;
  if (!huge_pages_on_request()) return;
  static const char setting[] = "glibc.malloc.hugetlb=1";
  if (!tunables || !*tunables) {
    setenv("GLIBC_TUNABLES", setting, 1);
    return;
  }
  const std::size_t size = std::strlen(tunables) + 1 + sizeof setting;
  char* value = static_cast<char*>(std::malloc(size));
  if (!value) return;  // the tool then runs with 4 KB pages, as it would on another system
  std::snprintf(value, size, "%s:%s", tunables, setting);
  setenv("GLIBC_TUNABLES", value, 1);
  std::free(value);
}

}  // namespace

int main(int argc, char** argv) {
  // The tool's path from this program's own (not argv[0], which need not name a file).
  char self[4096];
  const ssize_t length = readlink("/proc/self/exe", self, sizeof self - 1);
  if (length <= 0 || static_cast<std::size_t>(length) >= sizeof self - 1) {
    std::fprintf(stderr, "isomatch: cannot find this program's own file (/proc/self/exe): %s\n",
                 length < 0 ? std::strerror(errno) : "path too long");
    return exit_internal_error;
  }
  self[length] = '\0';
  char* slash = std::strrchr(self, '/');
  if (slash) slash[1] = '\0';
  char tool[sizeof self + sizeof ISOMATCH_TOOL_PATH];
  std::snprintf(tool, sizeof tool, "%s%s", slash ? self : "", ISOMATCH_TOOL_PATH);

  ask_for_huge_pages(argc, argv);
  execv(tool, argv);
  std::fprintf(stderr, "isomatch: cannot run the tool %s: %s\n", tool, std::strerror(errno));
  return exit_internal_error;
}
