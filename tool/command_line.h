// Argument handling of the isomatch tool: options of the form --name VALUE or --name, positional
// arguments, and the error type that makes the tool exit with the usage exit code.
#ifndef ISOMATCH_TOOL_COMMAND_LINE_H
#define ISOMATCH_TOOL_COMMAND_LINE_H

#include <isomatch/exceptions.h>

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace isomatch {
namespace tool {

/// Exit codes: distinct for wrong usage and for bad input, so scripts can tell them apart.
enum Exit_code : int {
  exit_success = 0,
  exit_input_error = 1,   ///< unreadable or invalid mesh, descriptor or CSV file
  exit_usage_error = 2,   ///< unknown command or option, missing or malformed argument
  exit_solver_error = 3,  ///< an iterative solver failed to converge
  exit_internal_error = 4 ///< anything else (a bug: please report it)
};

class Usage_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses `argv[first..]` against the options a command accepts. `flags` take no value,
/// `valued` take one (and may repeat; `values()` returns all, `value()` the last).
class Arguments {
 public:
  Arguments(int argc, char** argv, int first, const std::set<std::string>& flags,
            const std::set<std::string>& valued);

  bool flag(const std::string& name) const { return m_flags.count(name) > 0; }
  bool has(const std::string& name) const { return m_values.count(name) > 0; }
  std::string value(const std::string& name, const std::string& fallback = "") const;
  std::vector<std::string> values(const std::string& name) const;
  long integer(const std::string& name, long fallback, long min, long max) const;
  double real(const std::string& name, double fallback, double min, double max) const;
  const std::vector<std::string>& positional() const { return m_positional; }
  /// Throws Usage_error unless the number of positional arguments is in [min, max].
  void expect_positional(std::size_t min, std::size_t max, const std::string& what) const;

 private:
  std::set<std::string> m_flags;
  std::map<std::string, std::vector<std::string>> m_values;
  std::vector<std::string> m_positional;
};

/// Runs `work()` and rethrows a library error that escapes it with "`path`: " in front of its
/// message, as the same type (so the exit code is kept): the library works on meshes, not files,
/// and this is how its errors come to name the file they are about.
template <typename Work>
auto about_file(const std::string& path, Work&& work) -> decltype(work()) {
  auto named = [&](const Error& e) {
    const std::string message = e.what();
    return message.compare(0, path.size(), path) == 0 ? message : path + ": " + message;
  };
  try {
    return work();
  } catch (const Invalid_mesh_error& e) {
    throw Invalid_mesh_error(named(e));
  } catch (const Input_error& e) {
    throw Input_error(named(e));
  } catch (const Solver_error& e) {
    throw Solver_error(named(e));
  } catch (const Parameter_error& e) {
    throw Parameter_error(named(e));
  }
}

/// Parses an integer list such as "2-5" or "2,3,7" (as used by --eigenfunctions).
std::vector<int> parse_index_list(const std::string& text, const std::string& option);

}  // namespace tool
}  // namespace isomatch

#endif  // ISOMATCH_TOOL_COMMAND_LINE_H
