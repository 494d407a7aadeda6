// The subcommands of the isomatch tool. Each takes the arguments after its name, prints its
// result (human-readable, or one JSON object with --json) on stdout, and returns an exit code;
// errors are thrown and turned into messages and exit codes by main().
#ifndef ISOMATCH_TOOL_COMMANDS_H
#define ISOMATCH_TOOL_COMMANDS_H

#include "command_line.h"

#include <isomatch/descriptors.h>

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

/// Options every mesh-reading command accepts: --all-components.
extern const char* const mesh_reading_help;

}  // namespace tool
}  // namespace isomatch

#endif  // ISOMATCH_TOOL_COMMANDS_H
