#define BOOST_TEST_MODULE baselines
#include <boost/test/unit_test.hpp>

#include <isomatch/baselines.h>
#include <isomatch/exceptions.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/shape_generators.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

using namespace isomatch;

namespace {

constexpr double pi = 3.14159265358979323846;

Mesh scaled(const Mesh& mesh, double scale) {
  Mesh copy = mesh;
  for (const auto v : copy.vertices()) {
    const auto& p = copy.point(v);
    copy.point(v) = Mesh::Point(scale * p.x() + 1, scale * p.y() - 2, scale * p.z() + 3);
  }
  return copy;
}

// Distances of 3 points: two at distance 1, the third at 2 from both.
Eigen::MatrixXd three_points() {
  Eigen::MatrixXd g(3, 3);
  g << 0, 1, 2, 1, 0, 2, 2, 2, 0;
  return g;
}

// The same points in another order: 2, 0, 1.
Eigen::MatrixXd permuted(const Eigen::MatrixXd& g, const std::vector<int>& order) {
  Eigen::MatrixXd p(g.rows(), g.cols());
  for (int i = 0; i < g.rows(); ++i)
    for (int j = 0; j < g.cols(); ++j) p(i, j) = g(order[i], order[j]);
  return p;
}

}  // namespace

BOOST_AUTO_TEST_CASE(shape_dna_of_a_sphere_is_l_l_plus_1_times_area_at_any_scale) {
  const Mesh sphere = make_icosphere(4);
  const Spectrum unit = laplace_beltrami_spectrum(sphere, parameters::number_of_eigenfunctions(11));
  const Spectrum big = laplace_beltrami_spectrum(scaled(sphere, 7.5), parameters::number_of_eigenfunctions(11));
  const Eigen::VectorXd a = shape_dna(unit), b = shape_dna(big);
  BOOST_TEST(a.size() == 10);
  // l = 1 three times, l = 2 five times, l = 3 twice; area 4 pi.
  const int l[10] = {1, 1, 1, 2, 2, 2, 2, 2, 3, 3};
  for (int i = 0; i < 10; ++i) BOOST_TEST(std::abs(a(i) / (l[i] * (l[i] + 1) * 4 * pi) - 1) < 0.01);
  BOOST_TEST(shape_dna_distance(a, b) < 1e-6 * a.norm());
  BOOST_TEST(shape_dna_distance(a, a) == 0.0);
}

BOOST_AUTO_TEST_CASE(shape_dna_needs_enough_eigenvalues) {
  const Spectrum five = laplace_beltrami_spectrum(make_icosphere(2), parameters::number_of_eigenfunctions(5));
  BOOST_CHECK_THROW(shape_dna(five), Parameter_error);
  BOOST_TEST(shape_dna(five, 4).size() == 4);
  BOOST_CHECK_THROW(shape_dna_distance(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(4)), Parameter_error);
}

BOOST_AUTO_TEST_CASE(rusa08_histograms_by_hand) {
  // g_max = 2, two bins (0, 1] and (1, 2]: the own distance 0 is in no bin.
  const Descriptor_matrix h = geodesic_distance_histograms(three_points(), 2);
  const double expected[3][2] = {{0.5, 0.5}, {0.5, 0.5}, {0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 2; ++k) BOOST_TEST(h(i, k) == expected[i][k]);
}

BOOST_AUTO_TEST_CASE(rusa08_is_zero_for_a_reordered_sample_set_and_chi2_bipartite_otherwise) {
  const Eigen::MatrixXd g = three_points();
  const Descriptor_matrix a = geodesic_distance_histograms(g, 2);
  const Descriptor_matrix b = geodesic_distance_histograms(permuted(g, {2, 0, 1}), 2);
  BOOST_TEST(rusa08_dissimilarity(a, b) == 0.0);
  Eigen::MatrixXd other(3, 3);
  other << 0, 1, 1, 1, 0, 2, 1, 2, 0;
  const Descriptor_matrix c = geodesic_distance_histograms(other, 2);
  // Rows of c: {1, 0}, {0.5, 0.5}, {0.5, 0.5}; a has {0.5, 0.5} twice and {0, 1}. Matching
  // {1, 0} with {0, 1} costs chi^2 = 1; better is {1, 0} and {0, 1} each with a {0.5, 0.5}:
  // 2 * (0.25 / 1.5 + 0.25 / 0.5) / 2 = 2/3.
  BOOST_TEST(std::abs(rusa08_dissimilarity(a, c) - 2.0 / 3) < 1e-15);
  BOOST_TEST(rusa08_dissimilarity(a, c) ==
             bipartite_matching_dissimilarity(a, c, Descriptor_metric::chi_squared).dissimilarity);
}

BOOST_AUTO_TEST_CASE(g2_distribution_by_hand_and_scale_invariant) {
  // Pairs 1, 2, 2 (mean 5/3) give ratios 0.6, 1.2, 1.2; 4 bins of width 0.75 over [0, 3].
  const Eigen::VectorXd h = geodesic_g2_distribution(three_points(), 4);
  BOOST_TEST(h(0) == 1.0 / 3);
  BOOST_TEST(h(1) == 2.0 / 3);
  BOOST_TEST(h(2) == 0.0);
  BOOST_TEST(h(3) == 0.0);
  BOOST_TEST((geodesic_g2_distribution(3.7 * three_points(), 4) - h).norm() == 0.0);
  BOOST_TEST((geodesic_g2_distribution(permuted(three_points(), {1, 2, 0}), 4) - h).norm() == 0.0);
  // Ratios above 3 are counted in the last bin.
  Eigen::MatrixXd far = Eigen::MatrixXd::Zero(4, 4);
  far(0, 3) = far(3, 0) = 100;
  far(1, 2) = far(2, 1) = 1;
  const Eigen::VectorXd last = geodesic_g2_distribution(far, 4);
  BOOST_TEST(last(3) == 1.0 / 6);  // 100 / mean(101 / 6) = 5.9
  BOOST_TEST(std::abs(last.sum() - 1) < 1e-15);
  BOOST_TEST(shape_distribution_l1(h, h) == 0.0);
  BOOST_TEST(std::abs(shape_distribution_l1(h, last) - (h - last).cwiseAbs().sum()) < 1e-15);
}

BOOST_AUTO_TEST_CASE(hamza03_distribution_by_hand_and_invariant) {
  // Root mean squares: sqrt(5/3) twice and sqrt(8/3), divided by their mean.
  const double a = std::sqrt(5.0 / 3), c = std::sqrt(8.0 / 3), mean = (2 * a + c) / 3;
  const int bins = 8;  // width 0.25 over [0, 2]
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(bins);
  expected(static_cast<int>(a / mean / 2 * bins)) += 2.0 / 3;
  expected(static_cast<int>(c / mean / 2 * bins)) += 1.0 / 3;
  const Eigen::VectorXd h = geodesic_shape_distribution(three_points(), bins);
  BOOST_TEST((h - expected).norm() < 1e-15);
  BOOST_TEST((geodesic_shape_distribution(0.01 * three_points(), bins) - h).norm() < 1e-15);
  BOOST_TEST((geodesic_shape_distribution(permuted(three_points(), {2, 0, 1}), bins) - h).norm() < 1e-15);
}

BOOST_AUTO_TEST_CASE(jensen_shannon_divergence_known_values) {
  Eigen::VectorXd p(2), q(2), r(2);
  p << 1, 0;
  q << 0.5, 0.5;
  r << 0, 1;
  BOOST_TEST(jensen_shannon_divergence(p, p) == 0.0);
  BOOST_TEST(std::abs(jensen_shannon_divergence(p, r) - std::log(2.0)) < 1e-15);
  // m = (3/4, 1/4): (ln(4/3) + (ln(2/3) + ln 2) / 2) / 2.
  const double expected = 0.5 * (std::log(4.0 / 3) + 0.5 * (std::log(2.0 / 3) + std::log(2.0)));
  BOOST_TEST(std::abs(jensen_shannon_divergence(p, q) - expected) < 1e-15);
  BOOST_TEST(jensen_shannon_divergence(p, q) == jensen_shannon_divergence(q, p));
  Eigen::VectorXd negative(2);
  negative << 1.5, -0.5;
  BOOST_CHECK_THROW(jensen_shannon_divergence(p, negative), Parameter_error);
  BOOST_CHECK_THROW(jensen_shannon_divergence(p, Eigen::VectorXd::Ones(3)), Parameter_error);
}

BOOST_AUTO_TEST_CASE(geodesic_baselines_reject_bad_distance_matrices) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd with_nan = three_points();
  with_nan(0, 1) = nan;
  Eigen::MatrixXd negative = three_points();
  negative(2, 1) = -1;
  const Eigen::MatrixXd cases[] = {Eigen::MatrixXd::Zero(3, 2), Eigen::MatrixXd::Zero(1, 1), with_nan, negative};
  for (const Eigen::MatrixXd& g : cases) {
    BOOST_CHECK_THROW(geodesic_distance_histograms(g), Parameter_error);
    BOOST_CHECK_THROW(geodesic_g2_distribution(g), Parameter_error);
    BOOST_CHECK_THROW(geodesic_shape_distribution(g), Parameter_error);
  }
  BOOST_CHECK_THROW(geodesic_g2_distribution(Eigen::MatrixXd::Zero(3, 3)), Parameter_error);
  BOOST_CHECK_THROW(geodesic_shape_distribution(Eigen::MatrixXd::Zero(3, 3)), Parameter_error);
  BOOST_CHECK_THROW(geodesic_distance_histograms(three_points(), 0), Parameter_error);
}

BOOST_AUTO_TEST_CASE(every_sampling_of_n_points_is_a_prefix_of_a_larger_one) {
  // The benchmark takes RuSa08's 100 and 256 points from one sampling of 1024: that is only
  // right if a sampling of n points is the first n of a sampling of more.
  const Mesh torus = make_torus(1.0, 0.35, 48, 16);
  const auto arrays = internal::to_triangle_arrays(torus, parameters::default_values());
  Descriptor_parameters p;
  p.esig_surface_points = 2000;
  Shape_analysis analysis;
  internal::describe_shape(arrays, p, &analysis);
  for (Sampling_strategy s : {Sampling_strategy::ours, Sampling_strategy::fps, Sampling_strategy::uniform}) {
    const Eigen::MatrixXd small = internal::sample_geodesic_distances(arrays, analysis, s, 30, p);
    const Eigen::MatrixXd large = internal::sample_geodesic_distances(arrays, analysis, s, 80, p);
    BOOST_REQUIRE(small.rows() == 30);
    BOOST_REQUIRE(large.rows() == 80);
    BOOST_TEST((large.topLeftCorner(30, 30) - small).norm() == 0.0);
    BOOST_TEST((large - large.transpose()).norm() == 0.0);
  }
}

BOOST_AUTO_TEST_CASE(geodesic_baselines_see_an_isometric_bending_as_nearly_the_same_shape) {
  // A flat strip and the same strip rolled into a half cylinder are isometric; the monkey saddle
  // is another shape. Each baseline must put the rolled strip nearer to the flat one.
  Descriptor_parameters p;
  p.esig_surface_points = 3000;
  auto distances = [&](const Mesh& mesh) {
    const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
    Shape_analysis analysis;
    internal::describe_shape(arrays, p, &analysis);
    return internal::sample_geodesic_distances(arrays, analysis, Sampling_strategy::fps, 200, p);
  };
  const Eigen::MatrixXd flat = distances(make_flat_strip(4.0, 1.0, 80, 20));
  const Eigen::MatrixXd rolled = distances(make_rolled_strip(4.0, 1.0, 80, 20, 0.9));
  const Eigen::MatrixXd saddle = distances(make_monkey_saddle(41));
  auto g2 = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return shape_distribution_l1(geodesic_g2_distribution(a), geodesic_g2_distribution(b));
  };
  auto hamza = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return jensen_shannon_divergence(geodesic_shape_distribution(a), geodesic_shape_distribution(b));
  };
  auto rusa = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    return rusa08_dissimilarity(geodesic_distance_histograms(a.topLeftCorner(100, 100)),
                                geodesic_distance_histograms(b.topLeftCorner(100, 100)));
  };
  BOOST_TEST_MESSAGE("G2 " << g2(flat, rolled) << " vs " << g2(flat, saddle) << ", Hamza03 " << hamza(flat, rolled)
                           << " vs " << hamza(flat, saddle) << ", RuSa08 " << rusa(flat, rolled) << " vs "
                           << rusa(flat, saddle));
  BOOST_TEST(g2(flat, rolled) < g2(flat, saddle));
  BOOST_TEST(hamza(flat, rolled) < hamza(flat, saddle));
  BOOST_TEST(rusa(flat, rolled) < rusa(flat, saddle));
}
