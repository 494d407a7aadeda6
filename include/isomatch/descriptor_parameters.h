// The settings of a shape descriptor: Descriptor_parameters, their text form and their checks,
// all derived from the one list of internal/descriptor_parameter_list.h.
//
// Light on purpose (no CGAL, no Eigen): the stage headers take their defaults from here, and the
// tool, the benchmark and the bindings read the list to make their options.
#ifndef ISOMATCH_DESCRIPTOR_PARAMETERS_H
#define ISOMATCH_DESCRIPTOR_PARAMETERS_H

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

namespace isomatch {

/// How critical points are simplified with the threshold epsilon = ratio * max edge variation.
/// The text names (to_string(), the manifest, the tool) are the enumerators' names.
enum class Critical_point_simplification {
  /// Exact classification of §3.1 (epsilon is ignored).
  none,
  /// The literal epsilon-sensitive rule of §3.2: a neighbour is above (below) only if its value
  /// exceeds f(v) + epsilon (is less than f(v) - epsilon); neighbours within epsilon are neutral
  /// and break the runs of the mixed link. Not monotone in epsilon: once epsilon exceeds the
  /// variations around a vertex its upper link is empty and it becomes a "maximum" (see
  /// doc/critical_points.md for what this does on TOSCA eigenfunctions).
  paper_epsilon,
  /// Default. Cancels extremum-saddle pairs of 0-dimensional persistence below epsilon: never
  /// adds a critical point as epsilon grows, equals `none` at epsilon = 0 and keeps the Euler
  /// relation (see Euler_relation).
  persistence
};

/// How the sample set Q is chosen. The enumerators are named as the paper's Table 2 rows, and
/// so are the text names (to_string(), the manifest, the tool's --sampling).
enum class Sampling_strategy {
  /// The paper's sampling (§3.3): the anchors, then the farthest candidate passing the chi^2
  /// test, candidates being the Voronoi vertices and the farthest node when it is not one.
  ours,
  /// Plain farthest point sampling, without anchors, from the node farthest from node 0.
  fps,
  /// Area-uniform random points: the paper's UNIF.
  uniform,
  /// Default. The anchors, then plain farthest points: `ours` without the chi^2 test. At the
  /// paper's threshold the test accepts the first candidate, the farthest node, every time on the
  /// 42 synthetic and 83 TOSCA shapes, so the two give the same descriptors there, all but g_max
  /// (doc/results.md); without the test no candidate needs its distances to every sample, so with
  /// a spectral `distance` the sampling keeps only the Voronoi diagram, updated by searches that
  /// stop at each new cell's border, instead of |Q| full geodesic fields.
  anchored_fps
};

/// The intrinsic distance the PSSD histograms and statistics, their normalization and the
/// reference-point distances are made of. The sample set Q is chosen with geodesic distances
/// whatever this choice (on the eSIG, as the paper); spectral_distances.h defines the others.
enum class Descriptor_distance {
  /// The paper's: shortest paths on the eSIG.
  geodesic,
  /// Default. Diffusion distance at time t = diffusion_time / lambda_2 (Coifman & Lafon 2006):
  /// little sensitive to local stretch and to short cuts, the spectral distance of Bronstein &
  /// Bronstein, TPAMI 2011. Chosen as the default on the synthetic databases, where its BGM is
  /// above the geodesic one in every measure (doc/results.md).
  diffusion,
  /// Biharmonic distance (Lipman, Rustamov & Funkhouser, TOG 2010).
  biharmonic
};

/// @{
/// The text name of an enumerator ("persistence", "ours", "diffusion", ...): the one of the
/// tool's options, the manifest and Python.
const char* enumerator_name(Critical_point_simplification value);
const char* enumerator_name(Sampling_strategy value);
const char* enumerator_name(Descriptor_distance value);
/// @}

/// The default of every descriptor parameter (internal/descriptor_parameter_list.h), for the
/// stages' own option structs.
namespace descriptor_defaults {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  inline constexpr type name = default_value;
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
}  // namespace descriptor_defaults

/// Every setting that changes a descriptor (one member per entry of
/// internal/descriptor_parameter_list.h, which documents each). Two descriptors are comparable
/// only when their parameters are equal (a database refuses to mix them).
struct Descriptor_parameters {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  type name = default_value;
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter

  /// Member by member (doubles compared exactly).
  bool operator==(const Descriptor_parameters& other) const;
  /// Not operator==().
  bool operator!=(const Descriptor_parameters& other) const { return !(*this == other); }
  /// One line "name=value ..." naming every parameter in the order of the list, for messages and
  /// database manifests: booleans as 0/1, reals with 17 significant digits, enumerations by
  /// enumerator_name().
  std::string to_string() const;
};

/// Sets the parameter called `name` from its text form (as to_string() writes it).
/// @throws Parameter_error naming the parameter if `name` is not a parameter or `value` is not a
///         value of its type
void set_descriptor_parameter(Descriptor_parameters& parameters, const std::string& name, const std::string& value);

/// Parses a line written by Descriptor_parameters::to_string(). The text must be exactly what
/// to_string() writes for the returned value, so a line with a missing, unknown or repeated
/// key, or from a version of isomatch with other parameters, is refused rather than half read.
/// @param text one line "name=value ..."
/// @param source names the text in messages (e.g. the manifest's path)
/// @return the parameters
/// @throws Input_error naming `source` and the offending key or value
Descriptor_parameters parse_descriptor_parameters(const std::string& text, const std::string& source);

/// Checks every number against the range of its list entry.
/// @throws Parameter_error naming the first parameter out of its range
void validate_descriptor_parameters(const Descriptor_parameters& parameters);

}  // namespace isomatch

#endif  // ISOMATCH_DESCRIPTOR_PARAMETERS_H
