// Point-based statistical shape descriptors (paper §4.1) and the whole extraction pipeline:
// mesh -> spectrum -> critical points -> anchors -> eSIG -> sampling -> PSSDs, plus the
// versioned `.isod` descriptor file format (documented in doc/isod_format.md).
#ifndef ISOMATCH_DESCRIPTORS_H
#define ISOMATCH_DESCRIPTORS_H

#include <isomatch/critical_points.h>
#include <isomatch/descriptor_parameters.h>
#include <isomatch/esig_geodesics.h>
#include <isomatch/matching.h>
#include <isomatch/sampling.h>
#include <isomatch/spectral_distances.h>
#include <isomatch/spectrum.h>

#include <array>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace isomatch {

/// Laplace-Beltrami eigenvalues every descriptor stores at least, lambda_1..lambda_11, whatever
/// number_of_eigenfunctions (which only chooses the eigenfunctions of the anchors): the 10
/// non-zero ones are ShapeDNA (Reuter et al. 2006), compared by Matching_method::shape_dna, so
/// every database can be searched with it (Matching_method::combined reads all the stored ones
/// up to weyl_spectrum_eigenvalues, see eigenvalues_stored()).
constexpr int stored_eigenvalues = 11;

/// How many eigenvalues, lambda_1..lambda_k, a descriptor made with `parameters` stores (and its
/// spectrum stage computes, in one solve): k = max(number_of_eigenfunctions, stored_eigenvalues,
/// and distance_eigenfunctions for a spectral distance), fewer on a mesh of fewer than k vertices.
int eigenvalues_stored(const Descriptor_parameters& parameters);

/// Wall-clock seconds of each extraction stage (not stored in files: they are not reproducible).
/// With TBB the spectrum and the eSIG are computed at the same time, and then the spectrum's
/// multiplicity check beside the critical points and the sampling, so `total` can be less than
/// the sum of the stages.
struct Stage_timings {
  double spectrum = 0;            ///< the Laplace-Beltrami eigenpairs, before their multiplicity check
  double multiplicity_check = 0;  ///< the spectrum's inertia count (beside the critical points and sampling)
  double critical_points = 0;     ///< critical points and the anchors' clustering
  double esig = 0;                ///< the eSIG
  double sampling = 0;            ///< the sample set Q
  double descriptors = 0;         ///< PSSDs, reference distances, FV and sorted features
  double total = 0;               ///< the whole describe_shape(), reading excluded
};

/// The descriptor of one shape.
struct Shape_descriptor {
  std::string name;                        ///< shape name (file stem)
  Descriptor_parameters parameters;        ///< the parameters that produced it
  /// r x (B+4) PSSDs of the reference points, in sampling order: B histogram bins, b_max,
  /// b_max - b_min, mean squared normalized distance to Q, surface variation of the Voronoi cell.
  Descriptor_matrix pssd;
  /// r x r distances among the reference points (geodesic, or the spectral distance that the
  /// parameter `distance` chooses), divided by the largest such distance among Q (g_max for
  /// geodesic ones).
  Eigen::MatrixXd reference_geodesics;
  /// Positions of all samples Q in sampling order; the first `anchors` are the anchors. Read
  /// from a compact `.isod` file: the positions of the r reference points only (float32).
  std::vector<std::array<double, 3>> samples;
  /// |Q|: samples.size(), except in a descriptor read from a compact `.isod` file, which keeps
  /// the positions of the first r samples only
  std::size_t number_of_samples = 0;
  std::size_t anchors = 0;                 ///< how many of the first samples are anchors
  std::size_t critical_points = 0;         ///< extrema of the eigenfunctions before clustering
  /// Largest geodesic distance among Q (mesh units); 0 for a spectral `distance` sampled by fps,
  /// uniform or anchored_fps, which compute no geodesic distances among Q
  /// (Sampling_options::geodesic_fields).
  double g_max = 0;
  double area = 0;                         ///< surface area (mesh units)
  /// lambda_1..lambda_k of the mesh, k = eigenvalues_stored(parameters) (fewer on a mesh with
  /// fewer vertices)
  std::vector<double> eigenvalues;
  /// FV feature, computed once here (read from a compact `.isod` file: without its Fiedler vector)
  Fiedler_feature fiedler;
  /// The feature of Matching_method::sorted: sorted_pssd_feature() of the PSSDs of every sample
  /// of Q (not only of the reference points) at r levels, r x (B+4) values. Empty in a
  /// descriptor read from a `.isod` file of format version 3 or older, which did not store it.
  Eigen::VectorXd sorted_feature;
  Stage_timings timings;                   ///< seconds per stage (not stored in `.isod` files)

  /// r, the rows of the PSSD matrix.
  std::size_t number_of_references() const { return static_cast<std::size_t>(pssd.rows()); }
  /// Whether sorted_feature is there (r x (B+4) values): false for a descriptor read from a
  /// `.isod` file of format version 3 or older.
  bool has_sorted_feature() const { return sorted_feature.size() > 0 && sorted_feature.size() == pssd.size(); }
};

/// What the pipeline computed on the way, for export and for the baselines of the benchmark.
struct Shape_analysis {
  Spectrum spectrum;      ///< the eigenpairs (as many as the descriptor's uses need)
  Esig_graph graph;       ///< the eSIG
  Anchor_points anchors;  ///< the anchors (empty unless the sampling is `ours`)
  Shape_samples samples;  ///< Q, its distance fields and Voronoi diagram
};

/// @{
/// The settings of each stage among the descriptor parameters (members of the same names).
Spectrum_options spectrum_options(const Descriptor_parameters& parameters);
Critical_point_options critical_point_options(const Descriptor_parameters& parameters);
Esig_options esig_options(const Descriptor_parameters& parameters);
Sampling_options sampling_options(const Descriptor_parameters& parameters);
Spectral_distance_options spectral_distance_options(const Descriptor_parameters& parameters);
/// @}

namespace internal {
/// The compiled pipeline: every describe_shape() overload ends here.
Shape_descriptor describe_shape(const Triangle_arrays& mesh, const Descriptor_parameters& parameters,
                                Shape_analysis* analysis = nullptr);
}  // namespace internal

/// PSSDs of the first r samples of Q (paper §4.1) from a sample set on an eSIG and the
/// distances among Q they are made of: `distances` is |Q| x |Q| (at least its first r rows are
/// read), the histograms and the mean squared distance are normalized by `maximum_distance`; the
/// surface variation is that of the samples' geodesic Voronoi cells.
Descriptor_matrix point_statistical_descriptors(const Esig_graph& graph, const Shape_samples& samples,
                                                const Eigen::MatrixXd& distances, double maximum_distance,
                                                std::size_t number_of_reference_points, int histogram_bins);

/// The paper's PSSDs: those of the samples' geodesic distances, normalized by g_max.
inline Descriptor_matrix point_statistical_descriptors(const Esig_graph& graph, const Shape_samples& samples,
                                                       std::size_t number_of_reference_points, int histogram_bins) {
  return point_statistical_descriptors(graph, samples, samples.distances, samples.g_max, number_of_reference_points,
                                       histogram_bins);
}

/**
 * \brief Extracts the shape descriptor of a triangle mesh with a full parameter set: the whole
 * pipeline of the paper (the entry point of the tool, the benchmark and the bindings).
 *
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces (oriented, manifold)
 * \tparam NamedParameters a sequence of named parameters
 * \param mesh the mesh (one connected component: read_mesh() keeps the largest by default)
 * \param parameters every descriptor setting (see Descriptor_parameters)
 * \param np optional `vertex_point_map` and `vertex_index_map`, as usual; descriptor parameters
 *   given here are ignored: they are taken from `parameters`
 * \param analysis if not null, receives the intermediate results (spectrum, eSIG, anchors,
 *   samples)
 * \return the descriptor (name empty: set it)
 * \throws Parameter_error if a parameter is out of its range (validate_descriptor_parameters()),
 *   Invalid_mesh_error and Solver_error as the stages
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Shape_descriptor describe_shape(const TriangleMesh& mesh, const Descriptor_parameters& parameters,
                                const NamedParameters& np = parameters::default_values(),
                                Shape_analysis* analysis = nullptr) {
  return internal::describe_shape(internal::to_triangle_arrays(mesh, np), parameters, analysis);
}

/// The Descriptor_parameters that a named-parameter pack sets, the others at their defaults.
template <typename NamedParameters>
Descriptor_parameters descriptor_parameters(const NamedParameters& np) {
  using parameters::choose_parameter;
  using parameters::get_parameter;
  Descriptor_parameters p;
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  p.name = static_cast<type>(choose_parameter(get_parameter(np, internal_np::name), p.name));
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  return p;
}

/**
 * \brief Extracts the shape descriptor of a triangle mesh: the whole pipeline of the paper.
 *
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces (oriented, manifold)
 * \tparam NamedParameters a sequence of named parameters
 * \param mesh the mesh (one connected component: read_mesh() keeps the largest by default)
 * \param np optional named parameters: every member of Descriptor_parameters under its own name
 *   (e.g. `isomatch::parameters::number_of_reference_points(50).histogram_bins(10)`; the seed is
 *   CGAL's `random_seed`), with the defaults and ranges of internal/descriptor_parameter_list.h,
 *   and `vertex_point_map`, `vertex_index_map` as usual
 * \param analysis if not null, receives the intermediate results
 * \return the descriptor (name empty: set it)
 * \throws as describe_shape(const TriangleMesh&, const Descriptor_parameters&, const NamedParameters&, Shape_analysis*)
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters,
          typename = std::enable_if_t<!std::is_same_v<NamedParameters, Descriptor_parameters>>>
Shape_descriptor describe_shape(const TriangleMesh& mesh, const NamedParameters& np = parameters::default_values(),
                                Shape_analysis* analysis = nullptr) {
  return describe_shape(mesh, descriptor_parameters(np), np, analysis);
}

/// The two layouts write_descriptor() writes (doc/isod_format.md); the value is the `.isod`
/// format version of the file.
enum class Isod_version : std::uint32_t {
  /// Everything describe_shape() returned, exactly (about 149 kB at r = 100, B = 20).
  full = 4,
  /// What matching reads, compactly (about 21 kB at r = 100, B = 20, k = 21): the PSSDs bit for
  /// bit except their last two columns, rounded to multiples of 2^-20 as BGM rounds them, the
  /// sorted feature rounded likewise, the reference distances to 12 bits, the reference points'
  /// positions in float32; not the other samples' positions and not the Fiedler vector. BGM, FV
  /// and ShapeDNA read the same values from it as from a full file, except for these two columns
  /// in FV.
  compact = 5
};

/// "full" or "compact": the name of the layout in the CLI (`--compact`), JSON and Python.
const char* isod_version_name(Isod_version version);

/// Writes a descriptor as a `.isod` file (binary, little-endian, versioned, CRC-32 checked;
/// see doc/isod_format.md), atomically: a reader never sees a partial file.
/// @throws Parameter_error if `version` is Isod_version::full and the descriptor was read from
///         a compact file (it lacks the samples and the Fiedler vector), or if it is
///         Isod_version::compact and the descriptor has more than 65535 reference points;
///         Input_error if the file cannot be written
void write_descriptor(const std::string& path, const Shape_descriptor& descriptor,
                      Isod_version version = Isod_version::full);

/// Reads a `.isod` file of any version up to isod_format_version. Throws Input_error naming
/// the file if it is missing, truncated, corrupted (checksum), of another format version, or
/// holds a parameter out of its range, inconsistent sizes, non-finite values, or PSSD values or
/// normalized reference geodesic distances outside [0, 1].
/// @param path the file
/// @param version if not null, receives the file's `.isod` format version
Shape_descriptor read_descriptor(const std::string& path, std::uint32_t* version = nullptr);

/// The `.isod` format version of a file (its bytes 4 to 7), without reading the rest.
/// @throws Input_error naming the file if it cannot be read or is not a `.isod` file
std::uint32_t read_isod_version(const std::string& path);

/// The newest `.isod` format version; read_descriptor() reads it and every older one.
/// Version 2 added the parameters distance, diffusion_time and distance_eigenfunctions;
/// version 3 is the compact layout of the same content; versions 4 (Isod_version::full) and 5
/// (Isod_version::compact) add the sorted feature of all samples (Shape_descriptor::sorted_feature).
constexpr std::uint32_t isod_format_version = 5;

/// The layout of a file of format `version` (1 to isod_format_version): compact for versions 3
/// and 5, full for 1, 2 and 4.
Isod_version isod_layout(std::uint32_t version);

/// The parameter fields of a version 1 file: the first entries of the parameter list.
constexpr std::size_t isod_version_1_parameters = 14;

}  // namespace isomatch

#endif  // ISOMATCH_DESCRIPTORS_H
