// The subcommands of the isomatch tool. Each takes the arguments after its name, prints its
// result (human-readable, or one JSON object with --json) on stdout, and returns an exit code;
// errors are thrown and turned into messages and exit codes by main().
#ifndef ISOMATCH_TOOL_COMMANDS_H
#define ISOMATCH_TOOL_COMMANDS_H

#include "command_line.h"

#include <isomatch/descriptors.h>
#include <isomatch/mesh_io.h>

#include <set>
#include <string>
#include <vector>

namespace isomatch {
namespace tool {

struct Command {
  const char* name;
  int (*run)(int argc, char** argv);  ///< argv[0] is the command name
  const char* synopsis;
};

int run_info(int argc, char** argv);
int run_spectrum(int argc, char** argv);
int run_critical(int argc, char** argv);
int run_geodesic(int argc, char** argv);
int run_describe(int argc, char** argv);
int run_export(int argc, char** argv);
int run_index(int argc, char** argv);
int run_merge(int argc, char** argv);
int run_match(int argc, char** argv);
int run_query(int argc, char** argv);
int run_distances(int argc, char** argv);
int run_evaluate(int argc, char** argv);

/// The options of the descriptor parameters called `names` (member names; all of them when
/// empty): the `flag` column of internal/descriptor_parameter_list.h. Each takes one value, in the
/// text form of Descriptor_parameters::to_string() (booleans 0/1).
std::set<std::string> descriptor_options(const std::vector<std::string>& names = {});

/// `valued` and the options of every descriptor parameter.
std::set<std::string> with_descriptor_options(std::set<std::string> valued);

/// Whether any descriptor option is given.
bool any_descriptor_option(const Arguments& args);

/// The descriptor parameters given as options, applied over `base` (an option not given keeps the
/// base value), checked by validate_descriptor_parameters().
/// @throws Usage_error naming the option if a value is malformed or out of range
Descriptor_parameters descriptor_parameters(const Arguments& args, Descriptor_parameters base = {});

/// One line per descriptor option (`--flag VALUE  help (default ...)`), for the usage text.
std::string descriptor_options_help();

/// Options every mesh-reading command accepts: --all-components, --strict.
extern const char* const mesh_reading_help;

/// Reads the mesh `path` with the mesh-reading options of `args` (--all-components, --strict).
Mesh read_mesh_argument(const Arguments& args, const std::string& path, Mesh_report* report = nullptr);
/// read_mesh_argument() as the arrays the pipeline runs on, without the halfedge mesh
/// (internal::triangle_arrays_from_polygon_soup): a command that only describes or solves
/// needs none.
internal::Triangle_arrays read_triangle_arrays_argument(const Arguments& args, const std::string& path,
                                                        Mesh_report* report = nullptr);

/// The repairs of `report` on stderr, one line each, naming the file: what the user should know
/// of a mesh that was processed although it was not clean.
void print_repairs(const Mesh_report& report);

}  // namespace tool
}  // namespace isomatch

#endif  // ISOMATCH_TOOL_COMMANDS_H
