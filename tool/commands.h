// The subcommands of the isomatch tool. Each takes the arguments after its name, prints its
// result (human-readable, or one JSON object with --json) on stdout, and returns an exit code;
// errors are thrown and turned into messages and exit codes by main().
#ifndef ISOMATCH_TOOL_COMMANDS_H
#define ISOMATCH_TOOL_COMMANDS_H

#include "command_line.h"

#include <isomatch/descriptors.h>
#include <isomatch/mesh_io.h>

#include <string>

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

/// The descriptor settings of describe, export, index and match (--refs, --bins, --sampling,
/// --max-samples, --esig-points, --seed) applied over `base`.
Descriptor_parameters descriptor_parameters(const Arguments& args, Descriptor_parameters base = {});

/// Options every mesh-reading command accepts: --all-components, --strict.
extern const char* const mesh_reading_help;

/// Reads the mesh `path` with the mesh-reading options of `args` (--all-components, --strict).
Mesh read_mesh_argument(const Arguments& args, const std::string& path, Mesh_report* report = nullptr);

/// The repairs of `report` on stderr, one line each, naming the file: what the user should know
/// of a mesh that was processed although it was not clean.
void print_repairs(const Mesh_report& report);

}  // namespace tool
}  // namespace isomatch

#endif  // ISOMATCH_TOOL_COMMANDS_H
