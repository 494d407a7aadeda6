#define BOOST_TEST_MODULE spectral_distances
#include <boost/test/unit_test.hpp>

#include <isomatch/descriptors.h>
#include <isomatch/matching.h>
#include <isomatch/shape_generators.h>
#include <isomatch/spectral_distances.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

using namespace isomatch;

namespace {

const double pi = 3.14159265358979323846;

double legendre(int l, double x) {
  double previous = 1, current = x;  // P_0, P_1
  if (l == 0) return previous;
  for (int n = 1; n < l; ++n) {
    const double next = ((2 * n + 1) * x * current - n * previous) / (n + 1);
    previous = current;
    current = next;
  }
  return current;
}

/// The spectral distance of two points at angle theta on the unit sphere from the eigenspaces
/// l = 1..max_l (eigenvalue l(l+1), multiplicity 2l+1): by the addition theorem, the sum over one
/// eigenspace of its L2-orthonormal eigenfunctions' products is (2l+1)/(4 pi) P_l(cos theta), so
/// d^2 = sum_l w_l^2 (2l+1)/(4 pi) 2 (1 - P_l(cos theta)).
double sphere_distance(double theta, int max_l, Descriptor_distance distance, double diffusion_time) {
  double squared = 0;
  for (int l = 1; l <= max_l; ++l) {
    const double lambda = l * (l + 1);
    const double w = distance == Descriptor_distance::diffusion ? std::exp(-diffusion_time / 2.0 * lambda) : 1.0 / lambda;
    squared += w * w * (2 * l + 1) / (4 * pi) * 2 * (1 - legendre(l, std::cos(theta)));
  }
  return std::sqrt(squared);
}

double angle(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const Eigen::Vector3d u(a[0], a[1], a[2]), v(b[0], b[1], b[2]);
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

}  // namespace

BOOST_AUTO_TEST_CASE(unit_sphere_distances_match_the_addition_theorem) {
  // 25 eigenpairs = the eigenspaces l = 0..4 in full, so the truncated sum does not depend on the
  // basis the solver picks inside an eigenspace.
  const Mesh mesh = make_icosphere(4);
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  Spectrum_options spectrum_options;
  spectrum_options.number_of_eigenfunctions = 25;
  const Spectrum spectrum = internal::laplace_beltrami_spectrum(arrays, spectrum_options);
  Esig_options esig;
  esig.esig_surface_points = 300;
  const Esig_graph graph = internal::build_esig(arrays, esig);
  std::vector<node_index> nodes;
  for (node_index i = 0; i < graph.number_of_nodes(); i += 7) nodes.push_back(i);

  for (Descriptor_distance kind : {Descriptor_distance::diffusion, Descriptor_distance::biharmonic}) {
    BOOST_TEST_CONTEXT(enumerator_name(kind)) {
      Spectral_distance_options options;
      options.distance = kind;
      options.distance_eigenfunctions = 25;
      const Eigen::MatrixXd d = pairwise_distances(internal::spectral_embedding(arrays, spectrum, graph, nodes, options));
      double worst = 0;
      std::size_t pairs = 0;
      for (std::size_t i = 0; i < nodes.size(); ++i)
        for (std::size_t j = i + 1; j < nodes.size(); ++j) {
          const double theta = angle(graph.positions[nodes[i]], graph.positions[nodes[j]]);
          if (theta < 0.3) continue;  // short distances: the relative error of a small number
          const double expected = sphere_distance(theta, 4, kind, options.diffusion_time);
          worst = std::max(worst, std::abs(d(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) - expected) / expected);
          ++pairs;
        }
      BOOST_TEST_MESSAGE(enumerator_name(kind) << ": largest relative error " << worst << " over " << pairs << " pairs");
      // Measured 0.0039 (diffusion) and 0.0034 (biharmonic) over 892 pairs.
      BOOST_TEST(pairs > 500u);
      BOOST_TEST(worst < 0.01);
    }
  }
}

BOOST_AUTO_TEST_CASE(a_node_at_a_vertex_takes_the_vertex_values) {
  // A vertex node has barycentric weight 1 at its corner: its embedding is the weighted row of
  // the eigenfunctions, and the weights are exp(-t lambda_k), t = diffusion_time / lambda_2.
  const Mesh mesh = make_torus(1.0, 0.4, 30, 12);
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  Spectrum_options spectrum_options;
  spectrum_options.number_of_eigenfunctions = 8;
  const Spectrum spectrum = internal::laplace_beltrami_spectrum(arrays, spectrum_options);
  Esig_options esig;
  esig.esig_surface_points = 50;
  esig.esig_use_mesh_vertices = true;
  const Esig_graph graph = internal::build_esig(arrays, esig);
  const std::vector<node_index> nodes = {graph.vertex_nodes[0], graph.vertex_nodes[100], graph.vertex_nodes[200]};
  Spectral_distance_options options;
  options.distance_eigenfunctions = 8;
  options.diffusion_time = 0.5;
  const Eigen::MatrixXd e = internal::spectral_embedding(arrays, spectrum, graph, nodes, options);
  BOOST_REQUIRE(e.rows() == 3);
  BOOST_REQUIRE(e.cols() == 7);  // the constant eigenfunction is left out
  for (Eigen::Index i = 0; i < 3; ++i)
    for (Eigen::Index k = 0; k < 7; ++k) {
      const double w = std::exp(-0.5 * spectrum.eigenvalues[k + 1] / spectrum.eigenvalues[1]);
      const Eigen::Index vertex = i * 100;
      BOOST_TEST(std::abs(e(i, k) - w * spectrum.eigenfunctions(vertex, k + 1)) < 1e-14);
    }
  // Geodesic has no embedding; a spectrum without a non-zero eigenvalue gives no distance.
  options.distance = Descriptor_distance::geodesic;
  BOOST_CHECK_THROW(internal::spectral_embedding(arrays, spectrum, graph, nodes, options), Parameter_error);
  options.distance = Descriptor_distance::biharmonic;
  Spectrum constant = spectrum;
  constant.eigenvalues = {1e-15, 2e-15};
  BOOST_CHECK_THROW(internal::spectral_embedding(arrays, constant, graph, nodes, options), Invalid_mesh_error);
}

BOOST_AUTO_TEST_CASE(spectral_descriptors_are_invariant_to_scale_and_stay_in_range) {
  // A 2.5 x 1 strip: no symmetry that would make the choice of eigenfunctions within an
  // eigenspace (and so the anchors) depend on round-off; farthest point sampling from the same
  // start, so that both scales have the same samples.
  const Mesh mesh = make_flat_strip(2.5, 1.0, 50, 20);
  Mesh scaled = mesh;
  for (auto v : scaled.vertices()) {
    const Point_3& p = scaled.point(v);
    scaled.point(v) = Point_3(50 * p.x(), 50 * p.y(), 50 * p.z());
  }
  for (Descriptor_distance kind : {Descriptor_distance::diffusion, Descriptor_distance::biharmonic}) {
    BOOST_TEST_CONTEXT(enumerator_name(kind)) {
      const auto np = parameters::esig_surface_points(1000).sampling_strategy(Sampling_strategy::fps).distance(kind);
      const Shape_descriptor a = describe_shape(mesh, np), b = describe_shape(scaled, np);
      BOOST_TEST((a.parameters.distance == kind));
      BOOST_TEST(a.eigenvalues.size() == 21u);  // distance_eigenfunctions, more than stored_eigenvalues
      BOOST_TEST(a.pssd.allFinite());
      BOOST_TEST(a.pssd.minCoeff() >= 0.0);
      BOOST_TEST(a.pssd.maxCoeff() <= 1.0);
      BOOST_TEST(a.reference_geodesics.maxCoeff() <= 1.0);
      BOOST_REQUIRE(a.pssd.rows() == b.pssd.rows());
      const double error = (a.pssd - b.pssd).cwiseAbs().maxCoeff();
      BOOST_TEST_MESSAGE(enumerator_name(kind) << ": PSSD max abs difference at scale 50: " << error);
      // Measured 1.1e-14 for both distances.
      BOOST_TEST(error < 1e-9);
      BOOST_TEST((a.reference_geodesics - b.reference_geodesics).cwiseAbs().maxCoeff() < 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(bending_changes_spectral_descriptors_less_than_shape) {
  // The flat strip 2.5 x 1 and the same triangulation rolled onto a cylinder (an isometry), with
  // farthest point sampling from the same start so that the samples correspond (see
  // test_descriptors' isometric_strips_have_close_descriptors): the diffusion PSSDs of the two
  // strips are much closer than those of either to other shapes.
  const int nx = 50, ny = 20;
  const Mesh flat_mesh = make_flat_strip(2.5, 1.0, nx, ny), rolled_mesh = make_rolled_strip(2.5, 1.0, nx, ny, 0.6);
  const std::vector<Mesh> others = {make_rectangle(5.0, 0.5, 100, 10), make_rectangle(1.58, 1.58, 32, 32),
                                    make_torus(0.5, 0.127, 80, 24)};
  const auto np = parameters::esig_surface_points(1500).sampling_strategy(Sampling_strategy::fps).distance(
      Descriptor_distance::diffusion);
  auto bgm = [](const Shape_descriptor& a, const Shape_descriptor& b) {
    return bipartite_matching_dissimilarity(a.pssd, b.pssd).dissimilarity;
  };
  const Shape_descriptor flat = describe_shape(flat_mesh, np), rolled = describe_shape(rolled_mesh, np);
  double nearest_other = std::numeric_limits<double>::infinity();
  for (const Mesh& other : others) {
    const Shape_descriptor d = describe_shape(other, np);
    nearest_other = std::min({nearest_other, bgm(flat, d), bgm(rolled, d)});
  }
  const double isometric = bgm(flat, rolled);
  BOOST_TEST_MESSAGE("diffusion BGM flat-rolled " << isometric << ", nearest other shape " << nearest_other);
  // Measured 3.0 against 59.6.
  BOOST_TEST(isometric < 0.1 * nearest_other);
}
