// Anchor points (paper §3.2) and statistically controlled farthest point sampling (§3.3) on the
// eSIG, the plain farthest-point and uniform samplings of the paper's Table 2, and the default,
// the anchors followed by plain farthest points (design.md §3.17).
//
// All samples are eSIG nodes. The sampling keeps, for every sample, its full geodesic distance
// field over the graph: the histograms of eq. (4) need the distances between every pair of
// samples and from every sample to each candidate, and geodesic descriptors (§4.1) need them
// again. The other samplings for a spectral descriptor need neither: they keep only the Voronoi
// diagram (Sampling_options::geodesic_fields).
#ifndef ISOMATCH_SAMPLING_H
#define ISOMATCH_SAMPLING_H

#include <isomatch/critical_points.h>
#include <isomatch/esig_geodesics.h>
#include <isomatch/spectrum.h>

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace isomatch {

/// The sampling's settings: the Descriptor_parameters of the same names (see there).
struct Sampling_options {
  Sampling_strategy sampling_strategy = descriptor_defaults::sampling_strategy;  ///< ours, fps, uniform or anchored_fps
  /// Eigenfunctions 2..number_of_eigenfunctions give the anchors (their maxima and minima).
  int number_of_eigenfunctions = descriptor_defaults::number_of_eigenfunctions;
  /// g_t = the smallest geodesic distance among this many plain FPS points (§3.2).
  std::size_t anchor_threshold_samples = descriptor_defaults::anchor_threshold_samples;
  int histogram_bins = descriptor_defaults::histogram_bins;      ///< B of eq. (4)
  double chi2_threshold = descriptor_defaults::chi2_threshold;   ///< d^t_chi2 of step 8
  /// Hard cap on |Q| for `ours`; the number of samples for `fps`, `uniform` and `anchored_fps`.
  std::size_t maximum_number_of_samples = descriptor_defaults::maximum_number_of_samples;
  std::uint64_t random_seed = descriptor_defaults::random_seed;  ///< seed of the uniform strategy
  /// Whether Q's geodesic distances (Shape_samples::fields, distances, g_max) are computed. When
  /// false, `fps`, `uniform` and `anchored_fps` keep only the Voronoi diagram, each new sample's
  /// search stopping where it no longer improves the distance to Q (same samples, same diagram);
  /// `ours` computes the fields anyway (its chi^2 test reads them). describe_shape() sets it for
  /// the geodesic `distance` only.
  bool geodesic_fields = true;
};

/// Whether the strategy starts from the anchors of §3.2 (ours and anchored_fps).
inline bool starts_from_anchors(Sampling_strategy strategy) {
  return strategy == Sampling_strategy::ours || strategy == Sampling_strategy::anchored_fps;
}

/// The anchors of §3.2 after geodesic simplification.
struct Anchor_points {
  std::vector<node_index> nodes;      ///< the kept anchors (geodesic medians of their clusters)
  std::size_t critical_points = 0;    ///< maxima and minima found before clustering
  double threshold = 0;               ///< g_t
};

/// A sample set Q with everything the descriptors need.
struct Shape_samples {
  std::vector<node_index> nodes;      ///< Q in sampling order (anchors first)
  std::size_t anchors = 0;            ///< how many of the first nodes are anchors
  /// fields(i, v): geodesic distance from sample i to node v (single precision is ample for
  /// histograms and halves the memory of hundreds of fields). Empty, as `distances`, and g_max 0,
  /// when the sampling was asked for no geodesic fields (Sampling_options::geodesic_fields).
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> fields;
  Eigen::MatrixXd distances;          ///< |Q| x |Q| geodesic distances among the samples
  double g_max = 0;                   ///< the largest of them
  Geodesic_voronoi voronoi;           ///< the geodesic Voronoi diagram of Q on the eSIG
  std::size_t rejected_candidates = 0;///< Voronoi vertices that failed the chi^2 test
  std::size_t number_of_samples() const { return nodes.size(); }  ///< |Q|
};

/// Histogram H(p, Q) of eq. (4): the distances from p to the samples, in B bins over (0, g_max],
/// normalized to sum 1. A distance of 0 (p itself) falls in no bin; a distance above g_max (a
/// candidate outside the current diameter) is counted in the last bin. All-zero if no distance
/// is in range.
void geodesic_histogram(const double* distances, std::size_t count, double g_max, int bins, double* out);

/// The chi^2 distance of eq. (1), bins where both histograms are 0 skipped.
double chi2_distance(const double* a, const double* b, int bins);

/// Name of the vertex property map that store_voronoi_labels() creates: "v:isomatch_voronoi_label".
std::string voronoi_label_map_name();

/**
 * \brief Writes the geodesic Voronoi label of every mesh vertex (the label of its nearest eSIG
 * node, i.e. the index in sampling order of its nearest sample) into a vertex property map of
 * the mesh the graph was built on, as `put(out, v, label)`.
 *
 * \tparam TriangleMesh a model of `VertexListGraph`
 * \tparam VertexLabelMap a model of `WritablePropertyMap` with the vertex descriptor as key type
 *         and an unsigned integer value type
 * \param mesh the mesh the graph was built on
 * \param graph the eSIG
 * \param samples the sample set Q (its Voronoi diagram)
 * \param out the map written
 * \param np optional `vertex_index_map`: the one the graph was built with
 * \throws Parameter_error if the graph was not built on a mesh of this many vertices
 */
template <typename TriangleMesh, typename VertexLabelMap, typename NamedParameters = parameters::Default_named_parameters>
void store_voronoi_labels(const TriangleMesh& mesh, const Esig_graph& graph, const Shape_samples& samples,
                          VertexLabelMap out, const NamedParameters& np = parameters::default_values()) {
  internal::put_per_vertex(
      mesh, graph.number_of_mesh_vertices(),
      [&](std::size_t v) { return samples.voronoi.label[graph.link_nodes[graph.link_offsets[v]]]; }, out, np,
      "store_voronoi_labels");
}

/// For a Surface_mesh: creates (or overwrites) the std::uint32_t vertex property map
/// voronoi_label_map_name(), fills it with store_voronoi_labels() and returns it.
/// \throws Parameter_error if the mesh has removed vertices or the graph was built on another mesh
Mesh::Property_map<Mesh::Vertex_index, std::uint32_t> store_voronoi_labels(Mesh& mesh, const Esig_graph& graph,
                                                                          const Shape_samples& samples);

namespace internal {

/// Maxima and minima of eigenfunctions 2..k mapped to their nearest eSIG nodes, clustered with
/// complete linkage so that every cluster's geodesic diameter is below g_t, each cluster kept as
/// its geodesic median. Anchors come ordered by eigenfunction, maxima before minima.
Anchor_points select_anchors(const Triangle_arrays& mesh, const Vertex_links& links, const Spectrum& spectrum,
                             const Esig_graph& graph, const Sampling_options& options,
                             const Critical_point_options& critical_options);

/// Q by the chosen strategy: from the anchors for `ours` and `anchored_fps`; `fps` and `uniform`
/// ignore them (Shape_samples::anchors is then 0).
Shape_samples sample_shape(const Triangle_arrays& mesh, const Esig_graph& graph, const Anchor_points& anchors,
                           const Sampling_options& options);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_SAMPLING_H
