// Point-based statistical shape descriptors (paper §4.1) and the whole extraction pipeline:
// mesh -> spectrum -> critical points -> anchors -> eSIG -> sampling -> PSSDs, plus the
// versioned `.isod` descriptor file format (documented in doc/isod_format.md).
#ifndef ISOMATCH_DESCRIPTORS_H
#define ISOMATCH_DESCRIPTORS_H

#include <isomatch/critical_points.h>
#include <isomatch/esig_geodesics.h>
#include <isomatch/matching.h>
#include <isomatch/sampling.h>
#include <isomatch/spectrum.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace isomatch {

/// Every setting that changes a descriptor. Two descriptors are comparable only when their
/// parameters are equal (a database refuses to mix them).
struct Descriptor_parameters {
  int number_of_eigenfunctions = 5;        ///< anchors from eigenfunctions 2..5
  bool lumped_mass = false;
  Critical_point_simplification simplification = Critical_point_simplification::persistence;
  double epsilon_ratio = 0.2;
  std::size_t esig_surface_points = 8000;
  bool esig_use_mesh_vertices = false;
  int esig_neighbors = 5;
  std::uint64_t seed = 20091;
  std::size_t anchor_threshold_samples = 100;
  Sampling_strategy sampling = Sampling_strategy::statistical;
  double chi2_threshold = 1e-5;
  std::size_t maximum_number_of_samples = 400;
  int histogram_bins = 20;                 ///< B
  std::size_t reference_points = 100;      ///< r

  bool operator==(const Descriptor_parameters& other) const;
  bool operator!=(const Descriptor_parameters& other) const { return !(*this == other); }
  /// One line "key=value ..." naming every parameter, for messages and database manifests.
  std::string to_string() const;
};

/// Laplace-Beltrami eigenvalues every descriptor stores, lambda_1..lambda_11, whatever
/// number_of_eigenfunctions (which only chooses the eigenfunctions of the anchors): the 10
/// non-zero ones are ShapeDNA (Reuter et al. 2006), compared by Matching_method::shape_dna and
/// Matching_method::combined, so every database can be searched with them.
constexpr int stored_eigenvalues = 11;

/// Wall-clock seconds of each extraction stage (not stored in files: they are not reproducible).
/// With TBB the spectrum and the eSIG are computed at the same time, so `total` can be less
/// than the sum of the stages.
struct Stage_timings {
  double spectrum = 0, critical_points = 0, esig = 0, sampling = 0, descriptors = 0, total = 0;
};

/// The descriptor of one shape.
struct Shape_descriptor {
  std::string name;                        ///< shape name (file stem)
  Descriptor_parameters parameters;
  /// r x (B+4) PSSDs of the reference points, in sampling order: B histogram bins, b_max,
  /// b_max - b_min, mean squared normalized distance to Q, surface variation of the Voronoi cell.
  Descriptor_matrix pssd;
  /// r x r geodesic distances among the reference points divided by g_max.
  Eigen::MatrixXd reference_geodesics;
  /// Positions of all samples Q in sampling order; the first `anchors` are the anchors.
  std::vector<std::array<double, 3>> samples;
  std::size_t anchors = 0;
  std::size_t critical_points = 0;         ///< extrema of the eigenfunctions before clustering
  double g_max = 0;                        ///< largest geodesic distance among Q (mesh units)
  double area = 0;                         ///< surface area (mesh units)
  /// lambda_1..lambda_k of the mesh, k = max(number_of_eigenfunctions, stored_eigenvalues)
  /// (fewer on a mesh with fewer vertices)
  std::vector<double> eigenvalues;
  Fiedler_feature fiedler;                 ///< FV feature, computed once here
  Stage_timings timings;

  std::size_t number_of_references() const { return static_cast<std::size_t>(pssd.rows()); }
};

/// What the pipeline computed on the way, for export and for the baselines of the benchmark.
struct Shape_analysis {
  Spectrum spectrum;
  Esig_graph graph;
  Anchor_points anchors;
  Shape_samples samples;
};

namespace internal {
/// The sampling settings among the descriptor parameters.
Sampling_options sampling_options(const Descriptor_parameters& parameters);

/// The compiled pipeline. `analysis`, if not null, receives the intermediate results.
Shape_descriptor describe_shape(const Triangle_arrays& mesh, const Descriptor_parameters& parameters,
                                Shape_analysis* analysis = nullptr);
}  // namespace internal

/// PSSDs of the first r samples of Q (paper §4.1) from a sample set on an eSIG.
Descriptor_matrix point_statistical_descriptors(const Esig_graph& graph, const Shape_samples& samples,
                                                std::size_t reference_points, int histogram_bins);

/**
 * \brief Extracts the shape descriptor of a triangle mesh: the whole pipeline of the paper.
 *
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces (oriented, manifold)
 * \tparam NamedParameters a sequence of named parameters
 * \param mesh the mesh (one connected component: read_mesh() keeps the largest by default)
 * \param np optional named parameters among (defaults are the paper's where it gives them):
 *   - `number_of_eigenfunctions` (int, default 5): anchors from eigenfunctions 2..5
 *   - `lumped_mass` (bool, default false)
 *   - `critical_point_simplification` (default persistence), `epsilon_ratio` (double, default 0.2)
 *   - `esig_surface_points` (std::size_t, default 8000), `esig_use_mesh_vertices` (bool, default
 *     false), `esig_neighbors` (int, default 5): see build_esig()
 *   - `random_seed` (std::uint64_t, default 20091): eSIG points and uniform sampling
 *   - `anchor_threshold_samples` (std::size_t, default 100): FPS points that set g_t (§3.2)
 *   - `sampling_strategy` (Sampling_strategy, default statistical)
 *   - `chi2_threshold` (double, default 1e-5), `maximum_number_of_samples` (std::size_t, default
 *     400, the paper's average |Q|): the sampling's threshold and cap (for fps/uniform: the number of samples)
 *   - `histogram_bins` (int, default 20): B
 *   - `number_of_reference_points` (std::size_t, default 100): r (fewer if Q is smaller)
 *   - `vertex_point_map`, `vertex_index_map` as usual
 * \return the descriptor (name empty: set it).
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Shape_descriptor describe_shape(const TriangleMesh& mesh, const NamedParameters& np = parameters::default_values(),
                                Shape_analysis* analysis = nullptr) {
  using parameters::choose_parameter;
  using parameters::get_parameter;
  Descriptor_parameters p;
  p.number_of_eigenfunctions = choose_parameter(get_parameter(np, internal_np::number_of_eigenfunctions), p.number_of_eigenfunctions);
  p.lumped_mass = choose_parameter(get_parameter(np, internal_np::lumped_mass), p.lumped_mass);
  p.simplification = choose_parameter(get_parameter(np, internal_np::critical_point_simplification), p.simplification);
  p.epsilon_ratio = choose_parameter(get_parameter(np, internal_np::epsilon_ratio), p.epsilon_ratio);
  p.esig_surface_points = static_cast<std::size_t>(choose_parameter(get_parameter(np, internal_np::esig_surface_points), p.esig_surface_points));
  p.esig_use_mesh_vertices = choose_parameter(get_parameter(np, internal_np::esig_use_mesh_vertices), p.esig_use_mesh_vertices);
  p.esig_neighbors = static_cast<int>(choose_parameter(get_parameter(np, internal_np::esig_neighbors), p.esig_neighbors));
  p.seed = static_cast<std::uint64_t>(choose_parameter(get_parameter(np, CGAL::internal_np::random_seed), p.seed));
  p.anchor_threshold_samples = static_cast<std::size_t>(choose_parameter(get_parameter(np, internal_np::anchor_threshold_samples), p.anchor_threshold_samples));
  p.sampling = choose_parameter(get_parameter(np, internal_np::sampling_strategy), p.sampling);
  p.chi2_threshold = choose_parameter(get_parameter(np, internal_np::chi2_threshold), p.chi2_threshold);
  p.maximum_number_of_samples = static_cast<std::size_t>(choose_parameter(get_parameter(np, internal_np::maximum_number_of_samples), p.maximum_number_of_samples));
  p.histogram_bins = static_cast<int>(choose_parameter(get_parameter(np, internal_np::histogram_bins), p.histogram_bins));
  p.reference_points = static_cast<std::size_t>(choose_parameter(get_parameter(np, internal_np::number_of_reference_points), p.reference_points));
  return internal::describe_shape(internal::to_triangle_arrays(mesh, np), p, analysis);
}

/// Writes a descriptor as a `.isod` file (binary, little-endian, versioned, CRC-32 checked;
/// see doc/isod_format.md), atomically: a reader never sees a partial file.
void write_descriptor(const std::string& path, const Shape_descriptor& descriptor);

/// Reads a `.isod` file. Throws Input_error naming the file if it is missing, truncated,
/// corrupted (checksum), of another format version, or holds inconsistent sizes, non-finite
/// values, or PSSD values or normalized reference geodesic distances outside [0, 1].
Shape_descriptor read_descriptor(const std::string& path);

/// Format version written by write_descriptor() and the only one read_descriptor() accepts.
constexpr std::uint32_t isod_format_version = 1;

}  // namespace isomatch

#endif  // ISOMATCH_DESCRIPTORS_H
