// Shared by the libFuzzer targets: the readers of isomatch take a path, so each input goes to a
// per-process temporary file first; an isomatch::Error is the expected outcome of a bad input,
// anything else that escapes a reader (another exception type, a violated postcondition) is a
// finding and aborts, so that libFuzzer saves the input as a crash.
#ifndef ISOMATCH_FUZZ_SUPPORT_H
#define ISOMATCH_FUZZ_SUPPORT_H

#include <isomatch/exceptions.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>
#include <typeinfo>
#include <unistd.h>

namespace isomatch {
namespace fuzz {

/// Reports a finding that is not a crash by itself and aborts (libFuzzer then writes the input
/// to crash-<sha1>).
[[noreturn]] inline void finding(const std::string& what) {
  std::fprintf(stderr, "\n==isomatch fuzz finding== %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

#define ISOMATCH_FUZZ_CHECK(condition, what)                                                 \
  do {                                                                                       \
    if (!(condition))                                                                        \
      ::isomatch::fuzz::finding(std::string("postcondition failed: ") + #condition + " (" + \
                                (what) + ") at " __FILE__ ":" + std::to_string(__LINE__));   \
  } while (false)

/// A file name unique to this process with the given extension (e.g. ".off.xz": the readers
/// choose the format from it), in /dev/shm when it is usable (no disk traffic at thousands of
/// inputs per second), else in /tmp. The files are removed when the process exits normally.
inline std::string input_path(const std::string& extension) {
  static const std::string stem = std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                  "/isomatch_fuzz_" + std::to_string(::getpid());
  static std::set<std::string> used;
  static const int registered = std::atexit([] {
    for (const std::string& path : used) std::remove(path.c_str());
  });
  (void)registered;
  return *used.insert(stem + extension).first;
}

/// Replaces the content of `path` with the bytes of the input.
inline void write_input(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) finding("cannot create the temporary input file " + path);
  const bool written = size == 0 || std::fwrite(data, 1, size, file) == size;
  if (std::fclose(file) != 0 || !written) finding("cannot write the temporary input file " + path);
}

/// Runs `read()`, which calls one reader; returns whether it succeeded. An isomatch::Error is
/// the reader rejecting the input, as documented; any other exception is a finding.
template <typename Read>
bool reader_accepts(const char* reader, Read&& read) {
  try {
    read();
    return true;
  } catch (const Error&) {
    return false;
  } catch (const std::exception& e) {
    finding(std::string(reader) + " threw " + typeid(e).name() + " (not an isomatch::Error): " + e.what());
  } catch (...) {
    finding(std::string(reader) + " threw a non-standard exception");
  }
}

}  // namespace fuzz
}  // namespace isomatch

#endif  // ISOMATCH_FUZZ_SUPPORT_H
