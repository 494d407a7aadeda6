#define BOOST_TEST_MODULE descriptors
#include <boost/test/unit_test.hpp>

#include <isomatch/descriptor_database.h>
#include <isomatch/descriptors.h>
#include <isomatch/internal/l1_kernels.h>
#include <isomatch/internal/mesh_topology.h>
#include <isomatch/matching.h>
#include <isomatch/sampling.h>
#include <isomatch/shape_generators.h>
#include <isomatch/threads.h>

#include <Eigen/Dense>
#include <boost/crc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <unistd.h>
#include <vector>

#include "test_support.h"

using namespace isomatch;
using namespace isomatch::test_support;
namespace fs = std::filesystem;

namespace {

/// The settings of every test here: the paper's (geodesic distances), with a smaller eSIG to
/// keep the suite fast. test_spectral_distances covers the spectral distances.
auto test_parameters() {
  return parameters::esig_surface_points(1500).distance(Descriptor_distance::geodesic).sampling_strategy(Sampling_strategy::ours);
}

/// x -> scale R x + t, R a rotation about an oblique axis.
Eigen::Matrix3d test_rotation() {
  return Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
}
const Eigen::Vector3d test_translation(5, -3, 2);

Mesh transformed(const Mesh& mesh, double scale, const Eigen::Vector3d& translation) {
  const Eigen::Matrix3d rotation = test_rotation();
  Mesh copy = mesh;
  for (auto v : copy.vertices()) {
    const Point_3& p = copy.point(v);
    const Eigen::Vector3d q = scale * (rotation * Eigen::Vector3d(p.x(), p.y(), p.z())) + translation;
    copy.point(v) = Point_3(q.x(), q.y(), q.z());
  }
  return copy;
}

/// The first shape of the synthetic database at about 3,000 vertices, described once for the
/// whole suite (with its intermediate results).
struct Described_shape {
  Mesh mesh;
  internal::Triangle_arrays arrays;
  Shape_descriptor descriptor;
  Shape_analysis analysis;
};

const Described_shape& synthetic_shape() {
  static const Described_shape shape = [] {
    Synthetic_database_options options;
    options.poses_per_class = 1;
    options.target_vertices = 3000;
    Described_shape s;
    s.mesh = make_synthetic_database(options).front().mesh;
    s.arrays = internal::to_triangle_arrays(s.mesh, parameters::default_values());
    s.descriptor = describe_shape(s.mesh, test_parameters(), &s.analysis);
    s.descriptor.name = "synthetic";
    return s;
  }();
  return shape;
}

double max_abs_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  BOOST_REQUIRE(a.rows() == b.rows());
  BOOST_REQUIRE(a.cols() == b.cols());
  return (a - b).cwiseAbs().maxCoeff();
}

/// What both `.isod` layouts keep exactly: the counts, g_max, area, eigenvalues and Fiedler order.
void require_same_counts_spectrum_and_order(const Shape_descriptor& a, const Shape_descriptor& b) {
  BOOST_TEST(a.anchors == b.anchors);
  BOOST_TEST(a.critical_points == b.critical_points);
  BOOST_TEST(a.g_max == b.g_max);
  BOOST_TEST(a.area == b.area);
  BOOST_TEST(a.eigenvalues == b.eigenvalues, boost::test_tools::per_element());
  BOOST_TEST(a.fiedler.order == b.fiedler.order, boost::test_tools::per_element());
  BOOST_TEST(a.fiedler.block_size == b.fiedler.block_size);
  BOOST_TEST(a.fiedler.algebraic_connectivity == b.fiedler.algebraic_connectivity);
  BOOST_TEST(a.fiedler.fiedler_gap == b.fiedler.fiedler_gap);
}

/// Everything a .isod file holds, compared exactly.
void require_identical(const Shape_descriptor& a, const Shape_descriptor& b) {
  BOOST_TEST(a.name == b.name);
  BOOST_TEST((a.parameters == b.parameters));
  BOOST_TEST(a.parameters.to_string() == b.parameters.to_string());
  BOOST_TEST((a.pssd == b.pssd));
  BOOST_TEST((a.reference_geodesics == b.reference_geodesics));
  BOOST_TEST((a.samples == b.samples));
  require_same_counts_spectrum_and_order(a, b);
  BOOST_TEST((a.fiedler.feature == b.fiedler.feature));
  BOOST_TEST((a.fiedler.fiedler_vector == b.fiedler.fiedler_vector));
  BOOST_TEST((a.sorted_feature == b.sorted_feature));
}

/// What a compact `.isod` file keeps of `a` (doc/isod_format.md): everything matching reads, the
/// histograms exactly, the rest to its stated precision.
void require_matching_content(const Shape_descriptor& a, const Shape_descriptor& b) {
  BOOST_TEST(a.name == b.name);
  BOOST_TEST((a.parameters == b.parameters));
  const Eigen::Index r = a.pssd.rows(), bins = a.parameters.histogram_bins;
  BOOST_REQUIRE(b.pssd.rows() == r);
  BOOST_REQUIRE(b.pssd.cols() == a.pssd.cols());
  BOOST_TEST((a.pssd.leftCols(bins + 2) == b.pssd.leftCols(bins + 2)));  // histograms, b_max, b_max - b_min
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index c = bins + 2; c < bins + 4; ++c)
      BOOST_TEST(std::nearbyint(a.pssd(i, c) / internal::descriptor_quantum) * internal::descriptor_quantum == b.pssd(i, c));
  BOOST_TEST(max_abs_difference(a.reference_geodesics, b.reference_geodesics) <= 0.5 / 4095 + 1e-15);
  BOOST_TEST((b.reference_geodesics.diagonal().array() == 0).all());
  BOOST_TEST((b.reference_geodesics == b.reference_geodesics.transpose()));
  BOOST_REQUIRE(b.samples.size() == static_cast<std::size_t>(r));
  for (Eigen::Index i = 0; i < r; ++i)
    for (int c = 0; c < 3; ++c) BOOST_TEST(b.samples[i][c] == static_cast<double>(static_cast<float>(a.samples[i][c])));
  require_same_counts_spectrum_and_order(a, b);
  BOOST_TEST(b.fiedler.fiedler_vector.size() == 0);
  BOOST_REQUIRE(b.sorted_feature.size() == a.sorted_feature.size());
  for (Eigen::Index i = 0; i < a.sorted_feature.size(); ++i)
    BOOST_TEST(std::nearbyint(a.sorted_feature(i) / internal::descriptor_quantum) * internal::descriptor_quantum ==
               b.sorted_feature(i));
  for (Eigen::Index k = 0; k < r; ++k)
    BOOST_TEST((b.fiedler.feature.segment(k * b.pssd.cols(), b.pssd.cols()).transpose() ==
                b.pssd.row(static_cast<Eigen::Index>(b.fiedler.order[static_cast<std::size_t>(k)]))));
}

/// read_descriptor must throw Input_error naming the file and saying `problem`.
void expect_read_error(const std::string& path, const std::string& problem) {
  try {
    read_descriptor(path);
    BOOST_ERROR(path << ": read_descriptor accepted the file, expected '" << problem << "'");
  } catch (const Input_error& e) {
    const std::string message = e.what();
    BOOST_TEST_MESSAGE(message);
    BOOST_TEST(message.find(path) != std::string::npos, "the message does not name the file: " << message);
    BOOST_TEST(message.find(problem) != std::string::npos, "the message does not say '" << problem << "': " << message);
  }
}

/// The CRC-32 trailer recomputed after a deliberate change, so that the structural checks behind
/// the checksum are reached.
std::string with_valid_checksum(std::string bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size() - 4);
  const std::uint32_t value = crc.checksum();
  for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
  return bytes;
}

std::uint64_t read_u64(const std::string& bytes, std::size_t offset) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  return v;
}

void write_u64(std::string& bytes, std::size_t offset, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) bytes[offset + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Histograms (eq. 4) and the chi^2 distance (eq. 1)
// ------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(geodesic_histogram_bins_by_hand) {
  // g_max = 10, B = 5: bins (0,2], (2,4], (4,6], (6,8], (8,10]. Every value and every product
  // d B below is exact in binary (or at most one unit in the last place from an edge), so the
  // expected bins are exact.
  const double above_2 = std::nextafter(2.0, 3.0), below_4 = std::nextafter(4.0, 0.0);
  const std::vector<double> d = {0.0, 1e-9, 2.0, above_2, below_4, 4.0, 6.0, 9.99, 10.0, 12.0, 1e300};
  //                             none  1     1    2        2        2    3    5     5     5 (>g) 5 (>g)
  std::vector<double> h(5);
  geodesic_histogram(d.data(), d.size(), 10.0, 5, h.data());
  const std::vector<double> expected = {2 / 10.0, 3 / 10.0, 1 / 10.0, 0.0, 4 / 10.0};
  for (int k = 0; k < 5; ++k) BOOST_TEST(h[k] == expected[k], "bin " << k + 1);

  // B = 4, g_max = 1: the edges 0.25, 0.5, 0.75 and d B are exact; an edge belongs to the bin below.
  const std::vector<double> edges = {0.25, 0.5, 0.75, 1.0, std::nextafter(0.25, 1.0), std::nextafter(0.75, 0.0)};
  std::vector<double> q(4);
  geodesic_histogram(edges.data(), edges.size(), 1.0, 4, q.data());
  BOOST_TEST(q[0] == 1 / 6.0);
  BOOST_TEST(q[1] == 2 / 6.0);
  BOOST_TEST(q[2] == 2 / 6.0);
  BOOST_TEST(q[3] == 1 / 6.0);

  // Nothing in range, non-finite distances and g_max = 0 give the zero histogram.
  const std::vector<double> nothing = {0.0, 0.0, std::numeric_limits<double>::infinity(), std::nan("")};
  geodesic_histogram(nothing.data(), nothing.size(), 10.0, 5, h.data());
  BOOST_TEST(std::all_of(h.begin(), h.end(), [](double x) { return x == 0.0; }));
  geodesic_histogram(d.data(), d.size(), 0.0, 5, h.data());
  BOOST_TEST(std::all_of(h.begin(), h.end(), [](double x) { return x == 0.0; }));
  // One bin takes every positive distance.
  double one = -1;
  geodesic_histogram(d.data(), d.size(), 10.0, 1, &one);
  BOOST_TEST(one == 1.0);
}

BOOST_AUTO_TEST_CASE(chi2_distance_by_hand) {
  const double a[3] = {0.5, 0.5, 0.0}, b[3] = {0.25, 0.25, 0.5}, zero[3] = {0, 0, 0};
  // 1/2 (0.25^2/0.75 + 0.25^2/0.75 + 0.5^2/0.5) = 1/2 (1/12 + 1/12 + 1/2) = 1/3.
  BOOST_TEST(std::abs(chi2_distance(a, b, 3) - 1.0 / 3.0) < 1e-16);
  BOOST_TEST(chi2_distance(a, b, 3) == chi2_distance(b, a, 3));
  BOOST_TEST(chi2_distance(a, a, 3) == 0.0);
  // Bins empty in both are skipped (no 0/0); disjoint histograms are at the maximum, 1.
  BOOST_TEST(chi2_distance(zero, zero, 3) == 0.0);
  const double left[3] = {1, 0, 0}, right[3] = {0, 0.5, 0.5};
  BOOST_TEST(chi2_distance(left, right, 3) == 1.0);
}

// ------------------------------------------------------------------------------------------
// Sampling (§3.2, §3.3, Table 2)
// ------------------------------------------------------------------------------------------

namespace {

/// Checks shared by every strategy: distinct nodes, distance matrix and Voronoi diagram
/// consistent with the stored distance fields.
void check_sample_set(const Esig_graph& graph, const Shape_samples& s) {
  const std::size_t q = s.number_of_samples(), n = graph.number_of_nodes();
  BOOST_REQUIRE(q >= 1u);
  BOOST_TEST(std::set<node_index>(s.nodes.begin(), s.nodes.end()).size() == q);
  BOOST_TEST(*std::max_element(s.nodes.begin(), s.nodes.end()) < n);
  BOOST_REQUIRE(static_cast<std::size_t>(s.fields.rows()) == q);
  BOOST_REQUIRE(static_cast<std::size_t>(s.fields.cols()) == n);
  BOOST_REQUIRE(static_cast<std::size_t>(s.distances.rows()) == q);
  // Distances among samples: symmetric, zero on the diagonal, the fields at the sample nodes
  // (fields are single precision: relative 1e-6), g_max their largest.
  BOOST_TEST((s.distances == s.distances.transpose()));
  double largest = 0, worst_field = 0;
  std::size_t nonzero_diagonal = 0, zero_off_diagonal = 0;
  for (std::size_t i = 0; i < q; ++i) {
    nonzero_diagonal += s.distances(i, i) != 0.0;
    for (std::size_t j = 0; j < q; ++j) {
      zero_off_diagonal += i != j && !(s.distances(i, j) > 0.0);
      largest = std::max(largest, s.distances(i, j));
      worst_field = std::max(worst_field, std::abs(s.distances(i, j) - double(s.fields(i, s.nodes[j]))));
    }
  }
  BOOST_TEST(nonzero_diagonal == 0u);
  BOOST_TEST(zero_off_diagonal == 0u);
  BOOST_TEST(s.g_max == largest);
  BOOST_TEST(worst_field <= 1e-6 * s.g_max);
  // Voronoi: each node's label is the nearest sample (argmin over the fields), its distance the
  // minimum; the sources are the samples.
  BOOST_TEST(s.voronoi.sources == s.nodes, boost::test_tools::per_element());
  std::size_t wrong_label = 0, wrong_distance = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint32_t label = s.voronoi.label[v];
    if (label >= q) {
      ++wrong_label;
      continue;
    }
    float nearest = s.fields(0, v);
    for (std::size_t i = 1; i < q; ++i) nearest = std::min(nearest, s.fields(i, v));
    if (s.fields(label, v) != nearest) ++wrong_label;
    if (static_cast<float>(s.voronoi.distance[v]) != s.fields(label, v)) ++wrong_distance;
  }
  BOOST_TEST(wrong_label == 0u);
  BOOST_TEST(wrong_distance == 0u);
  std::size_t foreign_sample_cells = 0;
  for (std::size_t i = 0; i < q; ++i) foreign_sample_cells += s.voronoi.label[s.nodes[i]] != i;
  BOOST_TEST(foreign_sample_cells == 0u);
}

Sampling_options sampling_options(Sampling_strategy strategy, std::size_t count, std::uint64_t seed = 20091) {
  Sampling_options options;
  options.sampling_strategy = strategy;
  options.maximum_number_of_samples = count;
  options.random_seed = seed;
  return options;
}

}  // namespace

BOOST_AUTO_TEST_CASE(statistical_sampling_starts_with_the_anchors) {
  const Described_shape& shape = synthetic_shape();
  const Shape_samples& s = shape.analysis.samples;
  const Anchor_points& anchors = shape.analysis.anchors;
  BOOST_TEST_MESSAGE("synthetic shape: " << shape.mesh.number_of_vertices() << " vertices, "
                                         << anchors.critical_points << " critical points, " << anchors.nodes.size()
                                         << " anchors, " << s.number_of_samples() << " samples, "
                                         << s.rejected_candidates << " rejected candidates");
  BOOST_REQUIRE(!anchors.nodes.empty());
  BOOST_TEST(anchors.nodes.size() <= anchors.critical_points);
  BOOST_TEST(anchors.threshold > 0.0);
  BOOST_TEST(s.anchors == anchors.nodes.size());
  BOOST_TEST(std::equal(anchors.nodes.begin(), anchors.nodes.end(), s.nodes.begin()));
  BOOST_TEST(s.number_of_samples() <= shape.descriptor.parameters.maximum_number_of_samples);
  BOOST_TEST(s.number_of_samples() > anchors.nodes.size());
  check_sample_set(shape.analysis.graph, s);

  // A cap below what the chi^2 test accepts (several hundred here) is what stops the sampling.
  const Shape_samples capped = internal::sample_shape(shape.arrays, shape.analysis.graph, anchors,
                                                      sampling_options(Sampling_strategy::ours, 30));
  BOOST_TEST(capped.number_of_samples() == 30u);
  check_sample_set(shape.analysis.graph, capped);
  // Sampling is incremental: the capped run is the beginning of the full one.
  BOOST_TEST(std::equal(capped.nodes.begin(), capped.nodes.end(), s.nodes.begin()));
  // A cap below the number of anchors keeps the first anchors only.
  const Shape_samples few = internal::sample_shape(shape.arrays, shape.analysis.graph, anchors,
                                                   sampling_options(Sampling_strategy::ours, 2));
  BOOST_TEST(few.number_of_samples() == 2u);
  BOOST_TEST(few.anchors == std::min<std::size_t>(2, anchors.nodes.size()));
}

BOOST_AUTO_TEST_CASE(farthest_point_sampling_takes_the_farthest_node) {
  const Described_shape& shape = synthetic_shape();
  const Esig_graph& graph = shape.analysis.graph;
  const Shape_samples s = internal::sample_shape(shape.arrays, graph, shape.analysis.anchors,
                                                 sampling_options(Sampling_strategy::fps, 120));
  BOOST_TEST(s.number_of_samples() == 120u);
  BOOST_TEST(s.anchors == 0u);
  check_sample_set(graph, s);
  // Each sample k >= 1 maximizes the distance to samples 0..k-1 over all nodes (single
  // precision fields: tolerance 1e-6 g_max). The first is the node farthest from node 0.
  const std::size_t n = graph.number_of_nodes();
  const std::vector<double> from_0 = geodesic_distances(graph, 0);
  BOOST_TEST(from_0[s.nodes[0]] == *std::max_element(from_0.begin(), from_0.end()));
  std::vector<float> nearest(n, std::numeric_limits<float>::infinity());
  double worst = 0;
  std::vector<double> selection(s.number_of_samples(), 0.0);
  for (std::size_t k = 0; k < s.number_of_samples(); ++k) {
    if (k > 0) {
      const float farthest = *std::max_element(nearest.begin(), nearest.end());
      worst = std::max(worst, double(farthest) - double(nearest[s.nodes[k]]));
      selection[k] = nearest[s.nodes[k]];
    }
    for (std::size_t v = 0; v < n; ++v) nearest[v] = std::min(nearest[v], s.fields(k, v));
  }
  BOOST_TEST(worst <= 1e-6 * s.g_max);
  // Selection distances do not increase (up to the same tolerance).
  for (std::size_t k = 2; k < selection.size(); ++k) BOOST_TEST(selection[k] <= selection[k - 1] + 1e-6 * s.g_max);
}

BOOST_AUTO_TEST_CASE(anchored_fps_is_ours_without_the_chi2_test) {
  const Described_shape& shape = synthetic_shape();
  const Esig_graph& graph = shape.analysis.graph;
  const Anchor_points& anchors = shape.analysis.anchors;
  const Shape_samples& ours = shape.analysis.samples;
  const Shape_samples s = internal::sample_shape(shape.arrays, graph, anchors,
                                                 sampling_options(Sampling_strategy::anchored_fps, 150));
  BOOST_TEST(s.number_of_samples() == 150u);
  BOOST_REQUIRE(s.anchors == anchors.nodes.size());
  BOOST_TEST(std::equal(anchors.nodes.begin(), anchors.nodes.end(), s.nodes.begin()));
  check_sample_set(graph, s);
  // After the anchors, each sample is a node farthest from the samples before it (as fps).
  std::vector<double> nearest(graph.number_of_nodes(), unreached);
  for (std::size_t k = 0; k < s.number_of_samples(); ++k) {
    if (k >= s.anchors) BOOST_TEST(nearest[s.nodes[k]] == *std::max_element(nearest.begin(), nearest.end()));
    const std::vector<double> field = geodesic_distances(graph, s.nodes[k]);
    for (std::size_t v = 0; v < nearest.size(); ++v) nearest[v] = std::min(nearest[v], field[v]);
  }
  // On this shape the paper's chi^2 test accepts the farthest node every time (as on all of the
  // synthetic and TOSCA shapes, doc/results.md), so `ours` is the same sample set.
  BOOST_TEST(ours.rejected_candidates == 0u);
  BOOST_TEST(std::equal(s.nodes.begin(), s.nodes.end(), ours.nodes.begin()));
}

BOOST_AUTO_TEST_CASE(samplings_without_fields_give_the_same_samples) {
  // Without geodesic fields the Voronoi diagram is updated by searches that stop at each new
  // cell: the same samples, and the same diagram to the bit, as from full fields.
  const Described_shape& shape = synthetic_shape();
  const Esig_graph& graph = shape.analysis.graph;
  for (Sampling_strategy strategy : {Sampling_strategy::fps, Sampling_strategy::anchored_fps, Sampling_strategy::uniform}) {
    BOOST_TEST_CONTEXT(enumerator_name(strategy)) {
      Sampling_options options = sampling_options(strategy, 200);
      const Shape_samples with = internal::sample_shape(shape.arrays, graph, shape.analysis.anchors, options);
      options.geodesic_fields = false;
      const Shape_samples without = internal::sample_shape(shape.arrays, graph, shape.analysis.anchors, options);
      BOOST_TEST(without.nodes == with.nodes, boost::test_tools::per_element());
      BOOST_TEST(without.anchors == with.anchors);
      BOOST_TEST(without.voronoi.distance == with.voronoi.distance, boost::test_tools::per_element());
      BOOST_TEST(without.voronoi.label == with.voronoi.label, boost::test_tools::per_element());
      BOOST_TEST(without.voronoi.sources == with.voronoi.sources, boost::test_tools::per_element());
      BOOST_TEST(without.fields.size() == 0);
      BOOST_TEST(without.distances.size() == 0);
      BOOST_TEST(without.g_max == 0.0);
    }
  }
  // `ours` needs the fields for its test: the option does not change it.
  Sampling_options options = sampling_options(Sampling_strategy::ours, 60);
  options.geodesic_fields = false;
  const Shape_samples ours = internal::sample_shape(shape.arrays, graph, shape.analysis.anchors, options);
  BOOST_TEST(std::equal(ours.nodes.begin(), ours.nodes.end(), shape.analysis.samples.nodes.begin()));
  BOOST_TEST(ours.g_max > 0.0);
}

BOOST_AUTO_TEST_CASE(spectral_descriptors_by_default_sampling_equal_those_by_ours) {
  // The default (anchored_fps, diffusion distance, no geodesic fields) against the paper's
  // sampling with the same distance: the same descriptor but for g_max, not computed.
  const Described_shape& shape = synthetic_shape();
  const auto np = parameters::esig_surface_points(1500);
  const Shape_descriptor by_default = describe_shape(shape.mesh, np);
  const Shape_descriptor by_ours = describe_shape(shape.mesh, np.sampling_strategy(Sampling_strategy::ours));
  BOOST_TEST((by_default.parameters.sampling_strategy == Sampling_strategy::anchored_fps));
  BOOST_TEST((by_default.parameters.distance == Descriptor_distance::diffusion));
  BOOST_TEST((by_default.pssd == by_ours.pssd));
  BOOST_TEST((by_default.reference_geodesics == by_ours.reference_geodesics));
  BOOST_TEST((by_default.samples == by_ours.samples));
  BOOST_TEST(by_default.anchors == by_ours.anchors);
  BOOST_TEST(by_default.g_max == 0.0);
  BOOST_TEST(by_ours.g_max > 0.0);
}

BOOST_AUTO_TEST_CASE(a_disconnected_esig_is_an_error_with_or_without_fields) {
  // Two spheres apart: samples on both have no geodesic distance, whichever way Q is kept.
  Mesh mesh = make_icosphere(3);
  Mesh other = make_icosphere(3);
  for (auto v : other.vertices()) other.point(v) = other.point(v) + (Mesh::Point(3, 0, 0) - CGAL::ORIGIN);
  mesh += other;
  for (Sampling_strategy strategy : {Sampling_strategy::anchored_fps, Sampling_strategy::ours})
    for (Descriptor_distance distance : {Descriptor_distance::diffusion, Descriptor_distance::geodesic})
      BOOST_CHECK_EXCEPTION(
          describe_shape(mesh, parameters::esig_surface_points(600).sampling_strategy(strategy).distance(distance)),
          Invalid_mesh_error, [](const Invalid_mesh_error& e) {
            return std::string(e.what()).find("eSIG is disconnected") != std::string::npos;
          });
}

BOOST_AUTO_TEST_CASE(uniform_sampling_depends_on_the_seed_only) {
  const Described_shape& shape = synthetic_shape();
  const Esig_graph& graph = shape.analysis.graph;
  auto run = [&](std::uint64_t seed) {
    return internal::sample_shape(shape.arrays, graph, shape.analysis.anchors,
                                  sampling_options(Sampling_strategy::uniform, 80, seed));
  };
  const Shape_samples a = run(7), b = run(7), c = run(8);
  BOOST_TEST(a.number_of_samples() == 80u);
  BOOST_TEST(a.anchors == 0u);
  check_sample_set(graph, a);
  BOOST_TEST(a.nodes == b.nodes, boost::test_tools::per_element());
  BOOST_TEST((a.distances == b.distances));
  std::size_t shared = 0;
  for (node_index v : c.nodes) shared += std::count(a.nodes.begin(), a.nodes.end(), v);
  BOOST_TEST_MESSAGE("uniform samples shared by seeds 7 and 8: " << shared << " of 80");
  // Two independent draws of 80 of ~1500 nodes share about 80 * 80 / 1500 = 4 nodes.
  BOOST_TEST(shared < 20u);
  for (node_index v : a.nodes) BOOST_TEST(graph.vertices[v] == Esig_graph::invalid);  // surface points
}

BOOST_AUTO_TEST_CASE(voronoi_labels_on_the_mesh) {
  const Described_shape& shape = synthetic_shape();
  Mesh mesh = shape.mesh;
  const auto labels = store_voronoi_labels(mesh, shape.analysis.graph, shape.analysis.samples);
  std::vector<std::size_t> cell_size(shape.analysis.samples.number_of_samples(), 0);
  for (auto v : mesh.vertices()) {
    BOOST_REQUIRE(labels[v] < cell_size.size());
    ++cell_size[labels[v]];
  }
  // Samples are spread over the surface: most cells hold mesh vertices.
  const std::size_t empty = static_cast<std::size_t>(std::count(cell_size.begin(), cell_size.end(), 0u));
  BOOST_TEST(empty < cell_size.size() / 4);
}

// ------------------------------------------------------------------------------------------
// PSSDs (§4.1)
// ------------------------------------------------------------------------------------------

namespace {

void check_pssd(const Shape_descriptor& d, const Shape_analysis& a) {
  const int bins = d.parameters.histogram_bins;
  const std::size_t r = d.number_of_references(), m = a.samples.number_of_samples();
  BOOST_REQUIRE(r == std::min(d.parameters.number_of_reference_points, m));
  BOOST_REQUIRE(d.pssd.cols() == bins + 4);
  BOOST_TEST(d.anchors == a.samples.anchors);
  BOOST_TEST(d.samples.size() == m);
  for (std::size_t i = 0; i < r; ++i) {
    const auto row = d.pssd.row(static_cast<Eigen::Index>(i));
    const auto histogram = row.head(bins);
    // Each histogram counts the m - 1 other samples (all at positive distance): it sums to 1 and
    // its entries are multiples of 1 / (m - 1).
    BOOST_TEST(std::abs(histogram.sum() - 1.0) < 1e-12);
    for (int k = 0; k < bins; ++k) {
      BOOST_TEST(histogram(k) >= 0.0);
      BOOST_TEST(histogram(k) <= 1.0);
      const double count = histogram(k) * double(m - 1);
      BOOST_TEST(std::abs(count - std::round(count)) < 1e-9);
    }
    BOOST_TEST(row(bins) == histogram.maxCoeff());
    BOOST_TEST(row(bins + 1) == histogram.maxCoeff() - histogram.minCoeff());
    double mean_square = 0;
    for (std::size_t j = 0; j < m; ++j) mean_square += std::pow(a.samples.distances(i, j) / a.samples.g_max, 2);
    BOOST_TEST(std::abs(row(bins + 2) - mean_square / double(m)) < 1e-15);
    BOOST_TEST(row(bins + 2) >= 0.0);
    BOOST_TEST(row(bins + 2) <= 1.0);
    BOOST_TEST(row(bins + 3) >= 0.0);
    BOOST_TEST(row(bins + 3) <= 1.0);
  }
  // The histogram is eq. (4) over the sample distances.
  std::vector<double> row(m), h(static_cast<std::size_t>(bins));
  for (std::size_t i = 0; i < r; ++i) {
    for (std::size_t j = 0; j < m; ++j) row[j] = a.samples.distances(i, j);
    geodesic_histogram(row.data(), m, a.samples.g_max, bins, h.data());
    for (int k = 0; k < bins; ++k) BOOST_TEST(d.pssd(i, k) == h[k]);
  }
  // Reference geodesics: the distances among the first r samples over g_max.
  const Eigen::MatrixXd expected = a.samples.distances.topLeftCorner(r, r) / a.samples.g_max;
  BOOST_TEST(max_abs_difference(d.reference_geodesics, expected) == 0.0);
  BOOST_TEST(d.reference_geodesics.maxCoeff() <= 1.0);
  BOOST_TEST(d.g_max == a.samples.g_max);
}

/// Surface variation 3 l_1 / (l_1 + l_2 + l_3) of the eSIG nodes of Voronoi cell i, computed
/// independently (centred two-pass covariance).
double surface_variation(const Shape_analysis& a, std::size_t i) {
  std::vector<Eigen::Vector3d> points;
  for (std::size_t v = 0; v < a.graph.number_of_nodes(); ++v)
    if (a.samples.voronoi.label[v] == i)
      points.emplace_back(a.graph.positions[v][0], a.graph.positions[v][1], a.graph.positions[v][2]);
  if (points.size() < 3) return 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= double(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= double(points.size());
  const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().cwiseMax(0.0);
  return 3 * l(0) / l.sum();
}

}  // namespace

BOOST_AUTO_TEST_CASE(pssd_entries_of_a_synthetic_shape) {
  const Described_shape& shape = synthetic_shape();
  check_pssd(shape.descriptor, shape.analysis);
  const int bins = shape.descriptor.parameters.histogram_bins;
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < shape.descriptor.number_of_references(); ++i) {
    worst = std::max(worst, std::abs(shape.descriptor.pssd(i, bins + 3) - surface_variation(shape.analysis, i)));
    largest = std::max(largest, shape.descriptor.pssd(i, bins + 3));
  }
  BOOST_TEST_MESSAGE("surface variation: largest " << largest << ", largest error " << worst);
  BOOST_TEST(worst < 1e-9);
  BOOST_TEST(largest > 0.01);  // a curved surface is not flat in every cell
  // point_statistical_descriptors is what the pipeline stored.
  const Descriptor_matrix again = point_statistical_descriptors(shape.analysis.graph, shape.analysis.samples,
                                                                shape.descriptor.parameters.number_of_reference_points, bins);
  BOOST_TEST((again == shape.descriptor.pssd));
  // Fewer reference points than samples: the first rows.
  const Descriptor_matrix ten = point_statistical_descriptors(shape.analysis.graph, shape.analysis.samples, 10, bins);
  BOOST_TEST((ten == shape.descriptor.pssd.topRows(10)));
  // The sorted feature describes every sample of Q, at r levels.
  const std::size_t r = shape.descriptor.number_of_references();
  const Descriptor_matrix every = point_statistical_descriptors(shape.analysis.graph, shape.analysis.samples,
                                                                shape.analysis.samples.number_of_samples(), bins);
  BOOST_REQUIRE(static_cast<std::size_t>(every.rows()) > r);  // the test means something only with |Q| > r
  BOOST_TEST((every.topRows(static_cast<Eigen::Index>(r)) == shape.descriptor.pssd));
  BOOST_TEST((shape.descriptor.sorted_feature == sorted_pssd_feature(every, r)));
}

BOOST_AUTO_TEST_CASE(pssd_of_a_flat_rectangle) {
  const Mesh rectangle = make_rectangle(2.0, 1.0, 40, 20);
  Shape_analysis analysis;
  const Shape_descriptor d = describe_shape(rectangle, test_parameters(), &analysis);
  check_pssd(d, analysis);
  const int bins = d.parameters.histogram_bins;
  // Every cell lies in the plane z = 0: surface variation 0 up to the eigensolver's rounding.
  BOOST_TEST(d.pssd.col(bins + 3).cwiseAbs().maxCoeff() < 1e-12);
  BOOST_TEST(std::abs(d.area - 2.0) < 1e-12);
}

// ------------------------------------------------------------------------------------------
// Invariance and isometry
// ------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(descriptors_are_invariant_to_rigid_motion_and_scale) {
  const Described_shape& shape = synthetic_shape();
  const Shape_descriptor& d0 = shape.descriptor;
  const Eigen::Matrix3d rotation = test_rotation();
  for (double scale : {0.01, 100.0}) {
    BOOST_TEST_CONTEXT("scale " << scale) {
      Shape_analysis analysis;
      const Shape_descriptor d = describe_shape(transformed(shape.mesh, scale, test_translation), test_parameters(), &analysis);
      // The eSIG draws the same barycentric samples, so the graphs, the anchors and the samples are
      // the same nodes.
      BOOST_TEST(analysis.samples.nodes == shape.analysis.samples.nodes, boost::test_tools::per_element());
      BOOST_REQUIRE(d.samples.size() == d0.samples.size());
      BOOST_TEST(d.anchors == d0.anchors);
      BOOST_TEST(d.critical_points == d0.critical_points);
      BOOST_REQUIRE(d.number_of_references() == d0.number_of_references());
      const double pssd_error = max_abs_difference(d.pssd, d0.pssd);
      const double geodesic_error = max_abs_difference(d.reference_geodesics, d0.reference_geodesics);
      BOOST_TEST_MESSAGE("scale " << scale << ": PSSD max abs difference " << pssd_error
                                  << ", reference geodesics " << geodesic_error);
      // Measured: 8.6e-13 and 1.0e-13 at scale 0.01, 2.7e-15 and 5.6e-16 at scale 100 (before the
      // surface variation was computed about each cell, 6e-7 at scale 0.01).
      BOOST_TEST(pssd_error < 1e-9);
      BOOST_TEST(geodesic_error < 1e-9);
      BOOST_TEST(std::abs(d.g_max - scale * d0.g_max) < 1e-9 * scale * d0.g_max);
      BOOST_TEST(std::abs(d.area - scale * scale * d0.area) < 1e-9 * scale * scale * d0.area);
      for (std::size_t k = 1; k < d.eigenvalues.size(); ++k)
        BOOST_TEST(std::abs(d.eigenvalues[k] * scale * scale - d0.eigenvalues[k]) < 1e-8 * d0.eigenvalues[k]);
      double position_error = 0;
      for (std::size_t i = 0; i < d.samples.size(); ++i) {
        const auto& p = d0.samples[i];
        const Eigen::Vector3d expected = scale * (rotation * Eigen::Vector3d(p[0], p[1], p[2])) + test_translation;
        position_error = std::max(position_error, (expected - Eigen::Vector3d(d.samples[i][0], d.samples[i][1], d.samples[i][2])).norm());
      }
      BOOST_TEST(position_error < 1e-9 * scale * d0.g_max + 1e-12 * test_translation.norm());
    }
  }
}

BOOST_AUTO_TEST_CASE(surface_variation_far_from_the_origin) {
  // The same shape 10^4 of its sizes away from the origin: the cell covariances must be computed
  // about the cells, not about the origin, or cancellation wipes out their smallest eigenvalue.
  const Described_shape& shape = synthetic_shape();
  Shape_analysis analysis;
  const Shape_descriptor d =
      describe_shape(transformed(shape.mesh, 1.0, Eigen::Vector3d(1e4, -2e4, 3e4)), test_parameters(), &analysis);
  BOOST_REQUIRE(analysis.samples.nodes == shape.analysis.samples.nodes);
  const int bins = d.parameters.histogram_bins;
  const double error = (d.pssd.col(bins + 3) - shape.descriptor.pssd.col(bins + 3)).cwiseAbs().maxCoeff();
  BOOST_TEST_MESSAGE("surface variation 3.7e4 from the origin: max abs difference " << error);
  // Measured 9e-11 (1.7e-3 with moments about the origin).
  BOOST_TEST(error < 1e-8);
}

BOOST_AUTO_TEST_CASE(isometric_strips_have_close_descriptors) {
  // Flat strip 2.5 x 1 and the same triangulation rolled onto a cylinder of radius 0.6 (239
  // degrees of arc). The sides 2.5 : 1 keep the first eigenvalues simple (pi^2 (m^2/6.25 + n^2):
  // 1.58, 6.32, 9.87, 11.45 for (m, n) = (1,0), (2,0), (0,1), (1,1)). Still, eigenfunctions such
  // as cos(pi x / 2.5) have their extrema along whole sides, where the discretization picks the
  // vertex: the anchors move along those sides between the two strips (6 and 7 anchors were
  // measured), so with the paper's sampling the two sample sets differ as much as two samplings
  // of one strip with different seeds do. With farthest point sampling from the same start, the
  // sample sets correspond and only the geodesics differ.
  //
  // Measured BGM dissimilarities (1500 eSIG points, 400 samples, r = 100, B = 20):
  //                      flat-rolled  flat-flat (other seed)  to 5 x 0.5 rectangle  to square  to torus
  //   statistical          11.1          11.6                   34.5                  36.3       62.8
  //   farthest point        1.1          12.1                   35.6                  35.6       62.8
  const int nx = 50, ny = 20;
  const Mesh flat_mesh = make_flat_strip(2.5, 1.0, nx, ny), rolled_mesh = make_rolled_strip(2.5, 1.0, nx, ny, 0.6);
  const std::vector<Mesh> others = {make_rectangle(5.0, 0.5, 100, 10), make_rectangle(1.58, 1.58, 32, 32),
                                    make_torus(0.5, 0.127, 80, 24)};
  auto bgm = [](const Shape_descriptor& a, const Shape_descriptor& b) {
    return bipartite_matching_dissimilarity(a.pssd, b.pssd).dissimilarity;
  };
  for (Sampling_strategy strategy : {Sampling_strategy::ours, Sampling_strategy::fps}) {
    const bool ours = strategy == Sampling_strategy::ours;
    BOOST_TEST_CONTEXT((ours ? "statistical" : "farthest point")) {
      auto np = [&](std::uint64_t seed) { return test_parameters().sampling_strategy(strategy).random_seed(seed); };
      const Shape_descriptor flat = describe_shape(flat_mesh, np(20091)), rolled = describe_shape(rolled_mesh, np(20091));
      const Shape_descriptor reseeded = describe_shape(flat_mesh, np(7));
      double nearest_other = std::numeric_limits<double>::infinity();
      for (const Mesh& other : others) {
        const Shape_descriptor d = describe_shape(other, np(20091));
        nearest_other = std::min({nearest_other, bgm(flat, d), bgm(rolled, d)});
      }
      const double isometric = bgm(flat, rolled), resampled = bgm(flat, reseeded);
      BOOST_TEST_MESSAGE((ours ? "statistical" : "farthest point")
                         << ": BGM flat-rolled " << isometric << ", flat-flat (other seed) " << resampled
                         << ", nearest other shape " << nearest_other);
      BOOST_TEST(std::abs(rolled.area - flat.area) < 1e-3 * flat.area);
      BOOST_TEST(std::abs(rolled.g_max - flat.g_max) < 0.02 * flat.g_max);
      BOOST_TEST(isometric < (ours ? 0.5 : 0.1) * nearest_other);
      // Bending changes the descriptors no more than sampling the same strip again does.
      BOOST_TEST(isometric < (ours ? 1.2 : 0.25) * resampled);
    }
  }
}

// ------------------------------------------------------------------------------------------
// Determinism and the .isod format
// ------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(describing_twice_gives_identical_files) {
  Temporary_folder folder("descriptors");
  const Described_shape& shape = synthetic_shape();
  Shape_descriptor again = describe_shape(shape.mesh, test_parameters());
  again.name = shape.descriptor.name;
  write_descriptor(folder.file("first.isod"), shape.descriptor);
  write_descriptor(folder.file("second.isod"), again);
  BOOST_TEST((read_bytes(folder.file("first.isod")) == read_bytes(folder.file("second.isod"))));
}

BOOST_AUTO_TEST_CASE(describe_uses_the_checked_spectrum) {
  // describe_shape runs the spectrum's multiplicity check beside the sampling. On a sphere the
  // check finds copies of repeated eigenvalues that Lanczos missed: the completed spectrum
  // replaces the one the sampling first saw, and the sampling is done again on it. Either way
  // the analysis holds laplace_beltrami_spectrum()'s spectrum.
  const Mesh sphere = make_icosphere(4), torus = make_torus(2.0, 0.7, 60, 24);
  for (const Mesh* shape : {&sphere, &torus}) {
    const Mesh& mesh = *shape;
    const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
    const Descriptor_parameters p;
    Shape_analysis analysis;
    const Shape_descriptor descriptor = internal::describe_shape(arrays, p, &analysis);
    Spectrum_options options;
    options.number_of_eigenfunctions = std::max(p.number_of_eigenfunctions, p.distance_eigenfunctions);
    options.number_of_eigenvalues = eigenvalues_stored(p);
    const Spectrum checked = internal::laplace_beltrami_spectrum(arrays, options);
    BOOST_TEST(analysis.spectrum.eigenvalues == checked.eigenvalues);
    BOOST_TEST((analysis.spectrum.eigenfunctions == checked.eigenfunctions));
    BOOST_TEST(analysis.spectrum.recovered_multiplicities == checked.recovered_multiplicities);
    BOOST_TEST((checked.recovered_multiplicities > 0) == (shape == &sphere));
    BOOST_TEST(descriptor.eigenvalues == checked.eigenvalues);
  }
}

BOOST_AUTO_TEST_CASE(describe_bits_do_not_depend_on_the_number_of_threads) {
  // describe_shape runs the spectrum beside the eSIG and the multiplicity check beside the
  // sampling; on one thread they run one after the other, with the same bytes.
  Temporary_folder folder("descriptor_threads");
  const Mesh mesh = make_torus(2.0, 0.7, 90, 36);
  set_thread_limit(1);
  write_descriptor(folder.file("one.isod"), describe_shape(mesh, Descriptor_parameters{}));
  set_thread_limit(0);
  write_descriptor(folder.file("all.isod"), describe_shape(mesh, Descriptor_parameters{}));
  BOOST_TEST((read_bytes(folder.file("one.isod")) == read_bytes(folder.file("all.isod"))));
}

BOOST_AUTO_TEST_CASE(isod_round_trip_and_layout) {
  Temporary_folder folder("descriptors");
  const Shape_descriptor& d = synthetic_shape().descriptor;
  const std::string path = folder.file("synthetic.isod");
  write_descriptor(path, d);
  const Shape_descriptor back = read_descriptor(path);
  require_identical(d, back);
  BOOST_TEST(folder.listing() == std::vector<std::string>{"synthetic.isod"}, boost::test_tools::per_element());

  // The layout of doc/isod_format.md: magic, version, then the fields, CRC-32 last.
  const std::string bytes = read_bytes(path);
  const std::size_t r = d.number_of_references(), c = static_cast<std::size_t>(d.pssd.cols());
  const std::size_t s = d.samples.size(), k = d.eigenvalues.size();
  const std::size_t parameters_size = 4 + 1 + 1 + 8 + 8 + 1 + 4 + 8 + 8 + 1 + 8 + 8 + 4 + 8 + 1 + 8 + 4;
  const std::size_t expected_size = 4 + 4 + 4 + d.name.size() + parameters_size + 16 + 8 * r * c + 8 * r * r + 24 +
                                    24 * s + 16 + 8 + 8 * k + 8 * r + 16 + 8 + 8 * (r > 1 ? r : 0) + 8 * r * c +
                                    8 * r * c + 4;
  BOOST_TEST(bytes.size() == expected_size);
  BOOST_TEST(bytes.substr(0, 4) == "ISOD");
  BOOST_TEST(static_cast<unsigned char>(bytes[4]) == static_cast<unsigned>(Isod_version::full));
  BOOST_TEST(read_isod_version(path) == static_cast<std::uint32_t>(Isod_version::full));
  BOOST_TEST((bytes[5] == 0 && bytes[6] == 0 && bytes[7] == 0));
  BOOST_TEST(static_cast<unsigned char>(bytes[8]) == d.name.size());
  BOOST_TEST(bytes.substr(12, d.name.size()) == d.name);
  const std::size_t counts = 12 + d.name.size() + parameters_size;
  BOOST_TEST(read_u64(bytes, counts) == r);
  BOOST_TEST(read_u64(bytes, counts + 8) == c);
  double first_entry;
  const std::uint64_t bits = read_u64(bytes, counts + 16);
  std::memcpy(&first_entry, &bits, 8);
  BOOST_TEST(first_entry == d.pssd(0, 0));
  // The sorted feature, last before the checksum.
  double first_sorted;
  const std::uint64_t sorted_bits = read_u64(bytes, bytes.size() - 4 - 8 * r * c);
  std::memcpy(&first_sorted, &sorted_bits, 8);
  BOOST_TEST(first_sorted == d.sorted_feature(0));
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size() - 4);
  std::uint32_t stored = 0;
  for (int i = 0; i < 4; ++i) stored |= std::uint32_t(static_cast<unsigned char>(bytes[bytes.size() - 4 + i])) << (8 * i);
  BOOST_TEST(stored == crc.checksum());
  // The checksum is the standard CRC-32 (its check value, as the format document states).
  boost::crc_32_type check;
  check.process_bytes("123456789", 9);
  BOOST_TEST(check.checksum() == 0xCBF43926u);
}

/// `d` as a file of version 3 or older read it: everything but the sorted feature, which those
/// versions did not store.
Shape_descriptor without_sorted_feature(Shape_descriptor d) {
  d.sorted_feature.resize(0);
  return d;
}

BOOST_AUTO_TEST_CASE(files_of_versions_1_to_3_are_still_read) {
  // Version 2 is version 4 without the sorted feature, version 3 is version 5 without it.
  Temporary_folder folder("descriptors");
  const Shape_descriptor& d = synthetic_shape().descriptor;
  const std::size_t feature_bytes = 8 * static_cast<std::size_t>(d.sorted_feature.size());
  write_descriptor(folder.file("v4.isod"), d);
  std::string bytes = read_bytes(folder.file("v4.isod"));
  bytes.erase(bytes.size() - 4 - feature_bytes, feature_bytes);
  bytes[4] = 2;
  write_bytes(folder.file("v2.isod"), with_valid_checksum(bytes));
  const Shape_descriptor v2 = read_descriptor(folder.file("v2.isod"));
  require_identical(without_sorted_feature(d), v2);
  write_descriptor(folder.file("v5.isod"), d, Isod_version::compact);
  std::string compact = read_bytes(folder.file("v5.isod"));
  compact.erase(compact.size() - 4 - feature_bytes / 8 * 3, feature_bytes / 8 * 3);
  compact[4] = 3;
  write_bytes(folder.file("v3.isod"), with_valid_checksum(compact));
  require_matching_content(without_sorted_feature(d), read_descriptor(folder.file("v3.isod")));
  // Such a descriptor cannot be written again (its sorted feature would be missing), and the
  // sorted method compares a pair with it as version 3 did, by both shapes' reference points'
  // PSSDs sorted, even when the other one has its feature.
  BOOST_CHECK_THROW(write_descriptor(folder.file("again.isod"), v2), Parameter_error);
  BOOST_TEST(!fs::exists(folder.file("again.isod")));
  Shape_descriptor other = d;
  other.pssd = 0.5 * d.pssd;
  const double old_way = sorted_pssd_dissimilarity(sorted_pssd_feature(d.pssd), sorted_pssd_feature(other.pssd));
  BOOST_TEST(dissimilarity(v2, other, Matching_method::sorted) == old_way);
  BOOST_TEST(dissimilarity(other, v2, Matching_method::sorted) == old_way);
  BOOST_TEST(dissimilarity(d, other, Matching_method::sorted) ==
             sorted_pssd_dissimilarity(d.sorted_feature, other.sorted_feature));
  for (std::uint32_t version : {1u, 2u, 4u}) BOOST_TEST((isod_layout(version) == Isod_version::full));
  for (std::uint32_t version : {3u, 5u}) BOOST_TEST((isod_layout(version) == Isod_version::compact));
  // A version 4 file cut to version 2's size is damaged, not old.
  bytes[4] = 4;
  write_bytes(folder.file("short.isod"), with_valid_checksum(bytes));
  expect_read_error(folder.file("short.isod"), "truncated");

  // Version 1 had the parameter fields up to number_of_reference_points: version 2's bytes
  // without the last three fields (distance u8, diffusion_time f64, distance_eigenfunctions
  // i32) read as the same descriptor, those parameters at their defaults (what version 1
  // computed).
  const std::size_t new_fields = 12 + d.name.size() + 72;
  bytes.erase(new_fields, 1 + 8 + 4);
  bytes[4] = 1;
  write_bytes(folder.file("v1.isod"), with_valid_checksum(bytes));
  require_identical(without_sorted_feature(d), read_descriptor(folder.file("v1.isod")));
  // A version 2 file cut the same way is damaged, not old.
  bytes[4] = 2;
  write_bytes(folder.file("short2.isod"), with_valid_checksum(bytes));
  BOOST_CHECK_THROW(read_descriptor(folder.file("short2.isod")), Input_error);
}

BOOST_AUTO_TEST_CASE(isod_round_trip_with_one_and_two_reference_points) {
  // r <= 2: the Fiedler gap is +infinity (stored as -1), and for r = 1 the Fiedler vector is empty.
  Temporary_folder folder("descriptors");
  const Mesh rectangle = make_rectangle(2.0, 1.0, 10, 5);
  for (std::size_t r : {1u, 2u}) {
    BOOST_TEST_CONTEXT("r = " << r) {
      Shape_descriptor d = describe_shape(rectangle, test_parameters().number_of_reference_points(r));
      d.name = "r" + std::to_string(r);
      BOOST_REQUIRE(d.number_of_references() == r);
      BOOST_TEST(std::isinf(d.fiedler.fiedler_gap));
      const std::string path = folder.file(d.name + ".isod");
      write_descriptor(path, d);
      const Shape_descriptor back = read_descriptor(path);
      require_identical(d, back);
      BOOST_TEST(static_cast<std::size_t>(back.fiedler.fiedler_vector.size()) == (r > 1 ? r : 0u));
      write_descriptor(path, d, Isod_version::compact);
      require_matching_content(d, read_descriptor(path));
      // More anchors than reference points (the fuzzer's finding): rewriting keeps |Q| and the bytes.
      BOOST_TEST_MESSAGE(d.anchors << " anchors, " << d.samples.size() << " samples");
      write_descriptor(folder.file("again.isod"), read_descriptor(path), Isod_version::compact);
      BOOST_TEST(read_bytes(folder.file("again.isod")) == read_bytes(path));
    }
  }
}

BOOST_AUTO_TEST_CASE(compact_isod_files_are_small_and_keep_what_matching_reads) {
  Temporary_folder folder("descriptors");
  const Shape_descriptor& d = synthetic_shape().descriptor;
  const std::string path = folder.file("synthetic.isod");
  write_descriptor(path, d, Isod_version::compact);
  const std::string bytes = read_bytes(path);
  BOOST_TEST(static_cast<unsigned char>(bytes[4]) == 5);
  BOOST_TEST(read_isod_version(path) == 5u);
  const std::size_t r = d.number_of_references(), bins = static_cast<std::size_t>(d.parameters.histogram_bins);
  const std::size_t k = d.eigenvalues.size(), pairs = r * (r - 1) / 2;
  // The size of doc/isod_format.md, compact layout (histograms stored as counts).
  const std::size_t header = 4 + 4 + 4 + d.name.size() + 85;
  const std::size_t expected_size =
      header + 8 + 1 + r * (2 + 2 * bins + 6) + 3 * ((pairs + 1) / 2) + 12 + 12 * r + 16 + 4 + 8 * k + 2 * r + 16 +
      3 * r * (bins + 4) + 4;
  BOOST_TEST(bytes.size() == expected_size);
  write_descriptor(folder.file("full.isod"), d);
  BOOST_TEST_MESSAGE("compact: " << bytes.size() << " bytes for r = " << r << ", full: "
                                 << read_bytes(folder.file("full.isod")).size());
  const Shape_descriptor back = read_descriptor(path);
  require_matching_content(d, back);
  // Matching reads the same values: BGM bit for bit.
  Descriptor_matrix other(d.pssd.rows(), d.pssd.cols());
  for (Eigen::Index i = 0; i < other.rows(); ++i) other.row(i) = 0.9 * d.pssd.row((i + 1) % other.rows());
  BOOST_TEST(bipartite_matching_dissimilarity(d.pssd, other).dissimilarity ==
             bipartite_matching_dissimilarity(back.pssd, other).dissimilarity);
  // Writing what was read keeps everything matching reads; a full file cannot be made from it.
  write_descriptor(folder.file("again.isod"), back, Isod_version::compact);
  const Shape_descriptor again = read_descriptor(folder.file("again.isod"));
  BOOST_TEST((again.pssd == back.pssd));
  BOOST_TEST((again.reference_geodesics == back.reference_geodesics));
  BOOST_TEST((again.samples == back.samples));
  BOOST_TEST((again.fiedler.feature == back.fiedler.feature));
  BOOST_TEST((again.sorted_feature == back.sorted_feature));
  BOOST_TEST(back.number_of_samples == d.samples.size());
  BOOST_TEST(read_bytes(folder.file("again.isod")) == bytes);  // the sample count is kept
  BOOST_CHECK_THROW(write_descriptor(folder.file("full_again.isod"), back), Parameter_error);
  BOOST_TEST(!fs::exists(folder.file("full_again.isod")));

  // A PSSD that is not made of histogram counts is stored in full (f64), exactly.
  Shape_descriptor odd = d;
  odd.pssd(0, 0) = std::nextafter(odd.pssd(0, 0), 1.0);
  odd.pssd(0, bins) = odd.pssd.row(0).head(bins).maxCoeff();
  odd.pssd(0, bins + 1) = odd.pssd(0, bins) - odd.pssd.row(0).head(bins).minCoeff();
  write_descriptor(path, odd, Isod_version::compact);
  BOOST_TEST((read_descriptor(path).pssd == odd.pssd));
  BOOST_TEST(read_bytes(path).size() == expected_size - r * (2 + 2 * bins + 6) + 8 * r * (bins + 4));

  // Damage behind a valid checksum is still found.
  const std::size_t pssd_offset = header + 8;
  std::string encoding = bytes;
  encoding[pssd_offset] = 7;
  write_bytes(folder.file("encoding.isod"), with_valid_checksum(encoding));
  expect_read_error(folder.file("encoding.isod"), "unknown descriptor encoding");
  std::string total = bytes;
  total[pssd_offset + 1] = static_cast<char>(total[pssd_offset + 1] + 1);
  write_bytes(folder.file("total.isod"), with_valid_checksum(total));
  expect_read_error(folder.file("total.isod"), "histogram counts do not add up to their total");
  std::string refs = bytes;
  refs[header] = 0;
  refs[header + 1] = 0;
  write_bytes(folder.file("refs.isod"), with_valid_checksum(refs));
  expect_read_error(folder.file("refs.isod"), "descriptor size does not match its parameters");
  std::string unsorted = bytes;  // the sorted feature's first value above its second
  const std::size_t feature_offset = bytes.size() - 4 - 3 * r * (bins + 4);
  unsorted[feature_offset] = unsorted[feature_offset + 1] = unsorted[feature_offset + 2] = static_cast<char>(0xFF);
  unsorted[feature_offset + 2] = 0x0F;  // 2^20 - 1: just under 1
  write_bytes(folder.file("unsorted.isod"), with_valid_checksum(unsorted));
  expect_read_error(folder.file("unsorted.isod"), "the sorted feature is not sorted");
  write_bytes(folder.file("cut.isod"), with_valid_checksum(bytes.substr(0, bytes.size() - 4 - 20)));
  expect_read_error(folder.file("cut.isod"), "truncated");
  BOOST_CHECK_THROW(write_descriptor(path, d, static_cast<Isod_version>(1)), Parameter_error);
}

BOOST_AUTO_TEST_CASE(damaged_isod_files_are_rejected) {
  Temporary_folder folder("descriptors");
  const Shape_descriptor& d = synthetic_shape().descriptor;
  const std::string good = folder.file("good.isod");
  write_descriptor(good, d);
  const std::string bytes = read_bytes(good);

  write_bytes(folder.file("truncated.isod"), bytes.substr(0, bytes.size() / 2));
  expect_read_error(folder.file("truncated.isod"), "corrupted descriptor file");
  write_bytes(folder.file("no_checksum.isod"), bytes.substr(0, bytes.size() - 4));
  expect_read_error(folder.file("no_checksum.isod"), "checksum mismatch");
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);
  write_bytes(folder.file("flipped.isod"), flipped);
  expect_read_error(folder.file("flipped.isod"), "checksum mismatch");
  // The version is checked before the checksum: an old reader names the version, not damage.
  std::string version = bytes;
  version[4] = 6;
  write_bytes(folder.file("version.isod"), version);
  expect_read_error(folder.file("version.isod"), "descriptor format version 6, this isomatch reads versions 1 to 5");
  version[4] = 0;
  write_bytes(folder.file("version0.isod"), version);
  expect_read_error(folder.file("version0.isod"), "descriptor format version 0, this isomatch reads versions 1 to 5");
  write_bytes(folder.file("text.isod"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expect_read_error(folder.file("text.isod"), "not an isomatch descriptor file");
  write_bytes(folder.file("magic_only.isod"), "ISOD");
  expect_read_error(folder.file("magic_only.isod"), "not an isomatch descriptor file");
  write_bytes(folder.file("empty.isod"), "");
  expect_read_error(folder.file("empty.isod"), "not an isomatch descriptor file");
  expect_read_error(folder.file("missing.isod"), "cannot open");

  // Behind a valid checksum: sizes and values are still checked, and the offset named is the
  // file's.
  const std::size_t counts = 12 + d.name.size() + 85;
  std::string huge = bytes;
  write_u64(huge, counts, std::uint64_t(1) << 60);
  write_bytes(folder.file("huge_count.isod"), with_valid_checksum(huge));
  expect_read_error(folder.file("huge_count.isod"), "impossible reference point count at byte " + std::to_string(counts + 8));
  std::string columns = bytes;
  write_u64(columns, counts + 8, d.pssd.cols() + 1);
  write_bytes(folder.file("columns.isod"), with_valid_checksum(columns));
  expect_read_error(folder.file("columns.isod"), "descriptor size does not match its parameters");
  std::string nan = bytes;
  write_u64(nan, counts + 16, 0x7FF8000000000000ull);
  write_bytes(folder.file("nan.isod"), with_valid_checksum(nan));
  expect_read_error(folder.file("nan.isod"), "non-finite value at byte " + std::to_string(counts + 24));
  std::string longer = bytes;
  longer.insert(longer.size() - 4, 8, '\0');
  write_bytes(folder.file("longer.isod"), with_valid_checksum(longer));
  expect_read_error(folder.file("longer.isod"), "unexpected data after the descriptor");
  std::string entry = bytes;  // a PSSD entry that no longer matches the Fiedler feature
  write_u64(entry, counts + 16, 0x3FF0000000000000ull);  // 1.0
  write_bytes(folder.file("feature.isod"), with_valid_checksum(entry));
  expect_read_error(folder.file("feature.isod"), "the Fiedler feature does not match the descriptors");
  const std::size_t sorted_offset = bytes.size() - 4 - 8 * static_cast<std::size_t>(d.sorted_feature.size());
  std::string above = bytes;  // a sorted feature value above 1
  write_u64(above, sorted_offset, 0x4000000000000000ull);  // 2.0
  write_bytes(folder.file("above.isod"), with_valid_checksum(above));
  expect_read_error(folder.file("above.isod"), "a sorted feature value outside [0, 1] at byte " + std::to_string(sorted_offset + 8));
  std::string unsorted = bytes;  // its first value above its second
  write_u64(unsorted, sorted_offset, 0x3FF0000000000000ull);  // 1.0
  write_bytes(folder.file("unsorted.isod"), with_valid_checksum(unsorted));
  expect_read_error(folder.file("unsorted.isod"), "the sorted feature is not sorted");
}

BOOST_AUTO_TEST_CASE(isod_writing_is_atomic) {
  Temporary_folder folder("descriptors");
  const Shape_descriptor& d = synthetic_shape().descriptor;
  // Into a missing folder: an error naming the file, and nothing created.
  const std::string missing = folder.file("no/such/folder/x.isod");
  try {
    write_descriptor(missing, d);
    BOOST_ERROR("wrote into a missing folder");
  } catch (const Input_error& e) {
    BOOST_TEST(std::string(e.what()).find(missing) != std::string::npos, e.what());
  }
  BOOST_TEST(!fs::exists(folder.file("no")));
  BOOST_TEST(folder.listing().empty());
  // Over an existing file: replaced by the new content, no temporary left behind.
  const std::string path = folder.file("shape.isod");
  write_bytes(path, "an older file");
  Shape_descriptor renamed = d;
  renamed.name = "renamed";
  write_descriptor(path, renamed);
  BOOST_TEST(read_descriptor(path).name == "renamed");
  write_descriptor(path, d);
  require_identical(read_descriptor(path), d);
  BOOST_TEST(folder.listing() == std::vector<std::string>{"shape.isod"}, boost::test_tools::per_element());
  // A path that is a folder cannot be replaced by a file: the folder stays as it was.
  fs::create_directories(folder.file("taken.isod"));
  BOOST_CHECK_THROW(write_descriptor(folder.file("taken.isod"), d), Input_error);
  BOOST_TEST(fs::is_directory(folder.file("taken.isod")));
  BOOST_TEST(folder.listing() == (std::vector<std::string>{"shape.isod", "taken.isod"}), boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(parameters_are_validated) {
  const Mesh rectangle = make_rectangle(2.0, 1.0, 10, 5);
  BOOST_CHECK_THROW(describe_shape(rectangle, test_parameters().histogram_bins(0)), Parameter_error);
  BOOST_CHECK_THROW(describe_shape(rectangle, test_parameters().number_of_reference_points(0)), Parameter_error);
  BOOST_CHECK_THROW(describe_shape(rectangle, test_parameters().number_of_eigenfunctions(1)), Parameter_error);
  try {
    describe_shape(rectangle, test_parameters().maximum_number_of_samples(1));
    BOOST_ERROR("accepted a single sample");
  } catch (const Parameter_error& e) {
    BOOST_TEST(std::string(e.what()).find("maximum_number_of_samples must be at least 2") != std::string::npos, e.what());
  }
  Descriptor_parameters a, b;
  BOOST_TEST((a == b));
  b.chi2_threshold = 2e-5;
  BOOST_TEST((a != b));
  BOOST_TEST(a.to_string() != b.to_string());
}

BOOST_AUTO_TEST_CASE(the_struct_entry_point_equals_the_named_parameters) {
  const Described_shape& shape = synthetic_shape();
  Descriptor_parameters p;
  p.esig_surface_points = 1500;  // test_parameters()
  p.distance = Descriptor_distance::geodesic;
  p.sampling_strategy = Sampling_strategy::ours;
  BOOST_TEST((descriptor_parameters(test_parameters()) == p));
  const Shape_descriptor by_struct = [&] {
    Shape_descriptor d = describe_shape(shape.mesh, p);
    d.name = "synthetic";
    return d;
  }();
  require_identical(by_struct, shape.descriptor);
}

BOOST_AUTO_TEST_CASE(every_parameter_has_one_name_in_the_pack_the_text_and_the_file) {
  // Each parameter set to a value other than its default, through its named parameter: the pack,
  // the text form and the .isod fields all carry it (a parameter left out of one of them would
  // come back at its default).
  Descriptor_parameters p = non_default_descriptor_parameters();
  const auto np = parameters::number_of_eigenfunctions(7)
                      .lumped_mass(true)
                      .critical_point_simplification(Critical_point_simplification::paper_epsilon)
                      .epsilon_ratio(0.1 + 0.2)
                      .esig_surface_points(1234)
                      .esig_use_mesh_vertices(true)
                      .esig_neighbors(11)
                      .random_seed(18446744073709551615ull)
                      .anchor_threshold_samples(77)
                      .sampling_strategy(Sampling_strategy::uniform)
                      .chi2_threshold(3e-7)
                      .maximum_number_of_samples(321)
                      .histogram_bins(9)
                      .number_of_reference_points(33)
                      .distance(Descriptor_distance::biharmonic)
                      .diffusion_time(0.25)
                      .distance_eigenfunctions(13);
  BOOST_TEST((descriptor_parameters(np) == p));
  const Descriptor_parameters defaults;
  BOOST_TEST(p.to_string() != defaults.to_string());
  // Every member differs from its default, so each alone makes the text and == differ.
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin) \
  {                                                                                                    \
    Descriptor_parameters one;                                                                          \
    one.name = p.name;                                                                                  \
    BOOST_TEST_CONTEXT(#name) {                                                                         \
      BOOST_TEST((one != defaults));                                                                    \
      BOOST_TEST(one.to_string().find(#name "=") != std::string::npos);                                  \
      BOOST_TEST((parse_descriptor_parameters(one.to_string(), "test") == one));                         \
    }                                                                                                   \
  }
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter

  // Through a file: a descriptor carrying p reads back with p.
  Shape_descriptor d = synthetic_shape().descriptor;
  d.parameters = p;
  d.parameters.histogram_bins = synthetic_shape().descriptor.parameters.histogram_bins;  // must match the PSSD width
  Temporary_folder folder("parameters");
  write_descriptor(folder.file("p.isod"), d);
  BOOST_TEST((read_descriptor(folder.file("p.isod")).parameters == d.parameters));
  BOOST_CHECK_THROW(set_descriptor_parameter(p, "refs", "10"), Parameter_error);  // one name: no alias
}

BOOST_AUTO_TEST_CASE(parameter_ranges_come_from_the_list) {
  Descriptor_parameters p;
  validate_descriptor_parameters(p);
  p.esig_neighbors = 0;
  BOOST_CHECK_THROW(validate_descriptor_parameters(p), Parameter_error);
  p = Descriptor_parameters();
  p.epsilon_ratio = -0.5;
  BOOST_CHECK_THROW(validate_descriptor_parameters(p), Parameter_error);
  p = Descriptor_parameters();
  p.histogram_bins = 100001;
  BOOST_CHECK_THROW(validate_descriptor_parameters(p), Parameter_error);
}
