// bin/isomatch, the launcher (tool/launcher/isomatch_launcher.cpp): a copy of the built launcher
// in a temporary folder starts a stand-in tool (a shell script at the launcher's relative path,
// libexec/isomatch/isomatch, that prints its environment's GLIBC_TUNABLES and its arguments), so
// that what the launcher hands the tool can be read: the arguments unchanged, the huge-page
// tunable added when the kernel gives huge pages on request only, the caller's tunables kept, and
// a clear error with the internal-error exit code when the tool is missing.
#define BOOST_TEST_MODULE tool_launcher
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

namespace fs = std::filesystem;
using namespace isomatch::test_support;

namespace {

/// The launcher copied to FOLDER/isomatch, with the stand-in tool beside it unless `without_tool`.
std::string launcher_in(const Temporary_folder& folder, bool without_tool = false) {
  const std::string launcher = folder.file("isomatch");
  fs::copy_file(ISOMATCH_TOOL, launcher);
  if (without_tool) return launcher;
  const fs::path tool = folder.path() / "libexec" / "isomatch" / "isomatch";
  fs::create_directories(tool.parent_path());
  write_bytes(tool.string(), "#!/bin/sh\nprintf '%s\\n' \"GLIBC_TUNABLES=${GLIBC_TUNABLES-unset}\" \"$@\"\n");
  fs::permissions(tool, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  return launcher;
}

/// Whether this machine's kernel gives huge pages only when asked (the launcher's condition).
bool huge_pages_on_request() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(in, mode);
  return mode.find("[madvise]") != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_tool_gets_the_arguments_and_the_huge_page_tunable) {
  Temporary_folder folder("launcher");
  const std::string launcher = launcher_in(folder);
  const std::string added = huge_pages_on_request() ? "glibc.malloc.hugetlb=1" : "";
  const Command_result plain = run_command("env", "-u GLIBC_TUNABLES " + quoted(launcher) + " spectrum 'a mesh.off' --k 3",
                                           folder.path().string());
  BOOST_TEST(plain.code == 0);
  BOOST_TEST(plain.out == "GLIBC_TUNABLES=" + (added.empty() ? std::string("unset") : added) +
                              "\nspectrum\na mesh.off\n--k\n3\n");
  // The caller's tunables are kept, the huge pages added after them.
  const Command_result kept = run_command("env", "GLIBC_TUNABLES=glibc.malloc.check=0 " + quoted(launcher) + " info x.off",
                                          folder.path().string());
  BOOST_TEST(kept.code == 0);
  BOOST_TEST(kept.out == "GLIBC_TUNABLES=glibc.malloc.check=0" + (added.empty() ? "" : ":" + added) + "\ninfo\nx.off\n");
  // A caller who chose the heap's pages has chosen.
  const Command_result chosen = run_command("env", "GLIBC_TUNABLES=glibc.malloc.hugetlb=0 " + quoted(launcher) + " info x.off",
                                            folder.path().string());
  BOOST_TEST(chosen.out == "GLIBC_TUNABLES=glibc.malloc.hugetlb=0\ninfo\nx.off\n");
  // index describes one mesh per core, where huge pages cost memory and gained nothing.
  const Command_result index = run_command("env", "-u GLIBC_TUNABLES " + quoted(launcher) + " index m.off -o db",
                                           folder.path().string());
  BOOST_TEST(index.out == "GLIBC_TUNABLES=unset\nindex\nm.off\n-o\ndb\n");
}

BOOST_AUTO_TEST_CASE(a_missing_tool_is_an_internal_error_naming_its_path) {
  Temporary_folder folder("launcher");
  const std::string launcher = launcher_in(folder, true);
  const Command_result r = run_command(launcher, "info x.off", folder.path().string());
  BOOST_TEST(r.code == 4);
  BOOST_TEST(r.out.empty());
  BOOST_TEST(r.err.find("cannot run the tool " + (fs::canonical(folder.path()) / "libexec/isomatch/isomatch").string()) !=
             std::string::npos);
}
