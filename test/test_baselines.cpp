#define BOOST_TEST_MODULE baselines
#include <boost/test/unit_test.hpp>

#include <isomatch/baselines.h>
#include <isomatch/exceptions.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/shape_generators.h>

#include <algorithm>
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

namespace {

/// Geodesic distances among `count` FPS samples of a mesh, on an eSIG of 3000 points.
Eigen::MatrixXd fps_distances(const Mesh& mesh, std::size_t count) {
  Descriptor_parameters p;
  p.esig_surface_points = 3000;
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  Shape_analysis analysis;
  internal::describe_shape(arrays, p, &analysis);
  return internal::sample_geodesic_distances(arrays, analysis, Sampling_strategy::fps, count, p);
}

}  // namespace

BOOST_AUTO_TEST_CASE(geodesic_baselines_see_an_isometric_bending_as_nearly_the_same_shape) {
  // A flat strip and the same strip rolled into a half cylinder are isometric; the monkey saddle
  // is another shape. Each baseline must put the rolled strip nearer to the flat one.
  auto distances = [](const Mesh& mesh) { return fps_distances(mesh, 200); };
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

// ---------------------------------------------------------------------------------------------
// Sun09 HKS and Aubry11 WKS
// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(kernel_signatures_of_a_round_sphere_are_constant_over_the_surface) {
  // On a round sphere sum_m Y_lm(x)^2 = (2l + 1) / 4 pi at every x, so both signatures are
  // constant when whole eigenspaces are summed: 36 eigenpairs are l = 0..5, and both
  // signatures relative to their mean are 1 (log2 = 0, the edge between bins B/2 - 1 and B/2)
  // up to the discretization.
  const Mesh sphere = make_icosphere(4);
  const Spectrum spectrum = laplace_beltrami_spectrum(sphere, parameters::number_of_eigenfunctions(36));
  for (const Kernel_signature signature : {Kernel_signature::heat, Kernel_signature::wave}) {
    const Eigen::MatrixXd h = kernel_signature_histograms(sphere, spectrum, signature);
    BOOST_REQUIRE(h.rows() == 16);
    BOOST_REQUIRE(h.cols() == 16);
    for (Eigen::Index t = 0; t < h.rows(); ++t) {
      BOOST_TEST(std::abs(h.row(t).sum() - 1) < 1e-12);
      BOOST_TEST(h(t, 7) + h(t, 8) > 0.99, "scale " << t << ": " << h.row(t));
    }
  }
}

BOOST_AUTO_TEST_CASE(kernel_signatures_are_invariant_to_scale_and_see_bending_as_the_same_shape) {
  // A flat strip and the same strip rolled into a half cylinder are isometric (same spectrum,
  // same eigenfunctions up to the discretization); a torus is another shape.
  const Mesh flat = make_flat_strip(4.0, 1.0, 80, 20), rolled = make_rolled_strip(4.0, 1.0, 80, 20, 0.9);
  const Mesh torus = make_torus(1.0, 0.4, 60, 24);
  auto descriptor = [](const Mesh& mesh, Kernel_signature signature) {
    return kernel_signature_histograms(mesh, laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(40)),
                                       signature);
  };
  for (const Kernel_signature signature : {Kernel_signature::heat, Kernel_signature::wave}) {
    BOOST_TEST_CONTEXT((signature == Kernel_signature::heat ? "HKS" : "WKS")) {
      const Eigen::MatrixXd a = descriptor(flat, signature), b = descriptor(rolled, signature);
      const Eigen::MatrixXd c = descriptor(torus, signature), big = descriptor(scaled(flat, 7.5), signature);
      BOOST_TEST(kernel_signature_distance(a, a) == 0.0);
      // Equal up to rounding, which moves the odd vertex at a bin edge to the next bin.
      BOOST_TEST(kernel_signature_distance(a, big) < 1e-2);
      BOOST_TEST_MESSAGE("flat-rolled " << kernel_signature_distance(a, b) << ", flat-torus "
                                        << kernel_signature_distance(a, c));
      BOOST_TEST(kernel_signature_distance(a, b) < 0.2 * kernel_signature_distance(a, c));
      BOOST_TEST(kernel_signature_distance(a, c) <= 2.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(kernel_signatures_reject_what_they_cannot_use) {
  const Mesh sphere = make_icosphere(2);
  const Spectrum two = laplace_beltrami_spectrum(sphere, parameters::number_of_eigenfunctions(2));
  BOOST_CHECK_THROW(kernel_signature_histograms(sphere, two, Kernel_signature::heat), Parameter_error);
  const Spectrum spectrum = laplace_beltrami_spectrum(sphere, parameters::number_of_eigenfunctions(10));
  BOOST_CHECK_THROW(kernel_signature_histograms(make_icosphere(1), spectrum, Kernel_signature::wave), Parameter_error);
  Kernel_signature_options none;
  none.bins = 0;
  BOOST_CHECK_THROW(kernel_signature_histograms(sphere, spectrum, Kernel_signature::heat, none), Parameter_error);
  BOOST_CHECK_THROW(kernel_signature_distance(Eigen::MatrixXd::Zero(16, 16), Eigen::MatrixXd::Zero(16, 8)),
                    Parameter_error);
}

// ---------------------------------------------------------------------------------------------
// Memoli05: Gromov-Wasserstein
// ---------------------------------------------------------------------------------------------

namespace {

Eigen::MatrixXd euclidean_distances(const Eigen::MatrixXd& points) {
  Eigen::MatrixXd d(points.rows(), points.rows());
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    for (Eigen::Index j = 0; j < points.rows(); ++j) d(i, j) = (points.row(i) - points.row(j)).norm();
  return d;
}

/// Mémoli 2007's first lower bound: GW_2 >= 1/2 W_2 of the eccentricities
/// s(x) = (mean_k d(x, k)^2)^(1/2), with uniform weights the L2 distance of their sorted values.
double first_lower_bound(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  auto eccentricities = [](const Eigen::MatrixXd& d) {
    std::vector<double> s;
    for (Eigen::Index i = 0; i < d.rows(); ++i) s.push_back(std::sqrt(d.row(i).squaredNorm() / d.cols()));
    std::sort(s.begin(), s.end());
    return s;
  };
  const std::vector<double> sa = eccentricities(a), sb = eccentricities(b);
  double sum = 0;
  for (std::size_t i = 0; i < sa.size(); ++i) sum += (sa[i] - sb[i]) * (sa[i] - sb[i]);
  return 0.5 * std::sqrt(sum / static_cast<double>(sa.size()));
}

}  // namespace

BOOST_AUTO_TEST_CASE(gromov_wasserstein_of_two_point_spaces_is_known) {
  // X = two points at distance s, Y at t: the couplings are [[u, 1/2 - u], [1/2 - u, u]], the
  // best of them a matching, GW = |s - t| / (2 sqrt 2), below GH = |s - t| / 2.
  for (const auto& [s, t] : std::vector<std::pair<double, double>>{{1.0, 3.0}, {2.0, 0.5}, {1.0, 1.0}}) {
    Eigen::MatrixXd a(2, 2), b(2, 2);
    a << 0, s, s, 0;
    b << 0, t, t, 0;
    const Gromov_wasserstein gw = gromov_wasserstein_distance(a, b);
    BOOST_TEST(std::abs(gw.distance - std::abs(s - t) / (2 * std::sqrt(2.0))) < 1e-12);
    BOOST_TEST(gw.distance <= std::abs(s - t) / 2 + 1e-15);
    BOOST_TEST(std::abs(gw.coupling.sum() - 1) < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(gromov_wasserstein_is_zero_for_an_isometric_copy_and_scales) {
  // 40 random points of the plane against the same points shuffled, rotated and moved.
  Eigen::MatrixXd points = Eigen::MatrixXd::Zero(40, 2);
  unsigned state = 12345;
  for (Eigen::Index i = 0; i < points.size(); ++i) {
    state = state * 1103515245u + 12345u;
    points.data()[i] = static_cast<double>(state >> 8) / static_cast<double>(1u << 24);
  }
  Eigen::MatrixXd moved(points.rows(), 2);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Index k = (7 * i + 3) % points.rows();  // a permutation (7 is prime to 40)
    moved(i, 0) = 0.6 * points(k, 0) - 0.8 * points(k, 1) + 5;
    moved(i, 1) = 0.8 * points(k, 0) + 0.6 * points(k, 1) - 2;
  }
  const Eigen::MatrixXd a = euclidean_distances(points), b = euclidean_distances(moved);
  BOOST_TEST(gromov_wasserstein_distance(a, b).distance < 1e-6);
  // Another point set: positive, at least the first lower bound, and homogeneous of degree 1.
  Eigen::MatrixXd other = points;
  other.col(0) *= 3;
  const Eigen::MatrixXd c = euclidean_distances(other);
  const double gw = gromov_wasserstein_distance(a, c).distance;
  BOOST_TEST_MESSAGE("GW " << gw << ", first lower bound " << first_lower_bound(a, c));
  BOOST_TEST(gw > 0.01);
  BOOST_TEST(gw >= first_lower_bound(a, c) - 1e-12);
  BOOST_TEST(std::abs(gromov_wasserstein_distance(2.5 * a, 2.5 * c).distance - 2.5 * gw) < 1e-9 * gw);
  BOOST_TEST(std::abs(gromov_wasserstein_distance(c, a).distance - gw) < 1e-3 * gw);
}

BOOST_AUTO_TEST_CASE(gromov_wasserstein_sees_an_isometric_bending_as_nearly_the_same_shape) {
  // As the other geodesic baselines: a rolled strip nearer to the flat one than a saddle.
  auto distances = [](const Mesh& mesh) {
    const Eigen::MatrixXd g = fps_distances(mesh, 60);
    return Eigen::MatrixXd(g / g.maxCoeff());
  };
  const Eigen::MatrixXd flat = distances(make_flat_strip(4.0, 1.0, 80, 20));
  const Eigen::MatrixXd rolled = distances(make_rolled_strip(4.0, 1.0, 80, 20, 0.9));
  const Eigen::MatrixXd saddle = distances(make_monkey_saddle(41));
  const double near = gromov_wasserstein_distance(flat, rolled).distance;
  const double far = gromov_wasserstein_distance(flat, saddle).distance;
  BOOST_TEST_MESSAGE("Memoli05 flat-rolled " << near << ", flat-saddle " << far);
  BOOST_TEST(near < far);
}

BOOST_AUTO_TEST_CASE(gromov_wasserstein_rejects_bad_matrices) {
  const Eigen::MatrixXd two = Eigen::MatrixXd::Ones(2, 2) - Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd three = Eigen::MatrixXd::Ones(3, 3) - Eigen::MatrixXd::Identity(3, 3);
  BOOST_CHECK_THROW(gromov_wasserstein_distance(two, three), Parameter_error);
  BOOST_CHECK_THROW(gromov_wasserstein_distance(Eigen::MatrixXd(2, 3), Eigen::MatrixXd(2, 3)), Parameter_error);
  Eigen::MatrixXd nan = two;
  nan(0, 1) = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(gromov_wasserstein_distance(nan, two), Parameter_error);
  BOOST_CHECK_THROW(gromov_wasserstein_distance(-two, two), Parameter_error);
}
