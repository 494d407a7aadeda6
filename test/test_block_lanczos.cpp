#define BOOST_TEST_MODULE block_lanczos
#include <boost/test/unit_test.hpp>

#include <isomatch/internal/block_lanczos.h>
#include <isomatch/internal/fem_matrices.h>
#include <isomatch/shape_generators.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include <cstdint>
#include <random>
#include <stdexcept>

using namespace isomatch;
using internal::Vector_block;
using Sparse = Eigen::SparseMatrix<double>;

namespace {

Vector_block random_block(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Vector_block x(n, internal::lanczos_block_size);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
  return x;
}

/// A = Q diag(values) Q^T with a seeded random orthogonal Q.
Eigen::MatrixXd rotated_diagonal(const Eigen::VectorXd& values, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd g(values.size(), values.size());
  for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  return q * values.asDiagonal() * q.transpose();
}

internal::Block_lanczos_options lanczos_options(int wanted, Eigen::Index max_basis, std::uint64_t seed = 0) {
  internal::Block_lanczos_options options;
  options.wanted = wanted;
  options.max_basis = max_basis;
  options.seed = seed;
  return options;
}

}  // namespace

BOOST_AUTO_TEST_CASE(block_triangular_solves_equal_eigen_one_column_at_a_time) {
  // The hand-written kernels against Eigen's own triangular solves (the library version they
  // replace), on the factor the spectrum uses: a torus's S + B, AMD-ordered.
  const auto torus = internal::to_triangle_arrays(make_torus(2.0, 0.7, 40, 20), parameters::default_values());
  const Sparse matrix = internal::cotangent_stiffness(torus) + internal::mass_matrix(torus, false);
  const Eigen::SimplicialLLT<Sparse, Eigen::Lower, Eigen::AMDOrdering<int>> cholesky(matrix);
  BOOST_TEST_REQUIRE(cholesky.info() == Eigen::Success);
  const Sparse& lower = cholesky.matrixL().nestedExpression();
  BOOST_CHECK_NO_THROW(internal::require_diagonal_first(lower));
  const Vector_block x = random_block(lower.rows(), 7);

  Vector_block forward = x, backward = x;
  internal::solve_lower_block(lower, forward);
  internal::solve_lower_transposed_block(lower, backward);
  for (int c = 0; c < internal::lanczos_block_size; ++c) {
    Eigen::VectorXd expected = x.col(c);
    cholesky.matrixL().solveInPlace(expected);
    BOOST_TEST((forward.col(c) - expected).norm() <= 1e-12 * expected.norm());
    expected = x.col(c);
    cholesky.matrixU().solveInPlace(expected);
    BOOST_TEST((backward.col(c) - expected).norm() <= 1e-12 * expected.norm());
  }
}

BOOST_AUTO_TEST_CASE(block_solves_refuse_a_factor_without_leading_diagonals) {
  Sparse upper(3, 3);
  upper.insert(0, 0) = 2;
  upper.insert(0, 1) = 1;  // column 1 starts above its diagonal
  upper.insert(1, 1) = 2;
  upper.insert(2, 2) = 2;
  upper.makeCompressed();
  BOOST_CHECK_THROW(internal::require_diagonal_first(upper), std::invalid_argument);
  Sparse missing(2, 2);
  missing.insert(0, 0) = 1;
  missing.makeCompressed();
  BOOST_CHECK_THROW(internal::require_diagonal_first(missing), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(block_lanczos_finds_known_eigenpairs_and_their_multiplicities) {
  // Largest eigenvalues 10 (three copies), 9, 8 (two copies), 7.5, then a tail below 7: exact
  // copies up to the block size are found without a multiplicity check. A basis of 16 columns
  // for 7 wanted pairs forces thick restarts.
  const Eigen::Index n = 300;
  Eigen::VectorXd values(n);
  values.head(7) << 10, 10, 10, 9, 8, 8, 7.5;
  for (Eigen::Index i = 7; i < n; ++i) values(i) = 7.0 * (n - i) / n;
  const Eigen::MatrixXd a = rotated_diagonal(values, 3);
  const auto apply = [&](Vector_block& x) { x = a * x; };
  internal::Block_lanczos_options options = lanczos_options(7, 16, 11);
  const internal::Block_lanczos_result result = internal::block_lanczos(n, apply, options);
  BOOST_TEST(result.basis_fills > 1);
  BOOST_TEST(result.applications % internal::lanczos_block_size == 0);
  for (int i = 0; i < 7; ++i) {
    BOOST_TEST(std::abs(result.values(i) - values(i)) < 1e-12 * values(i));
    const Eigen::VectorXd y = result.vectors.col(i);
    BOOST_TEST((a * y - result.values(i) * y).norm() < 1e-9 * values(i));
  }
  const Eigen::MatrixXd gram = result.vectors.transpose() * result.vectors;
  BOOST_TEST((gram - Eigen::MatrixXd::Identity(7, 7)).cwiseAbs().maxCoeff() < 1e-12);

  // The first restart reports its Ritz values once: lower bounds of the largest eigenvalues
  // (interlacing), which the spectrum's early inertia count relies on.
  int reports = 0;
  options.at_first_restart = [&](const Eigen::VectorXd& theta) {
    ++reports;
    BOOST_TEST(theta.size() == 16);
    for (int i = 0; i < 7; ++i) BOOST_TEST(theta(i) <= values(i) * (1 + 1e-14));
  };
  const internal::Block_lanczos_result reported = internal::block_lanczos(n, apply, options);
  BOOST_TEST(reports == 1);
  BOOST_TEST((reported.vectors - result.vectors).cwiseAbs().maxCoeff() == 0.0);
  options.at_first_restart = nullptr;

  // Deterministic: the same seed gives the same bits; another seed the same eigenvalues.
  const internal::Block_lanczos_result again = internal::block_lanczos(n, apply, options);
  BOOST_TEST((again.vectors - result.vectors).cwiseAbs().maxCoeff() == 0.0);
  options.seed = 12;
  const internal::Block_lanczos_result other = internal::block_lanczos(n, apply, options);
  BOOST_TEST((other.values - result.values).cwiseAbs().maxCoeff() < 1e-12 * 10);
}

BOOST_AUTO_TEST_CASE(pairs_wanted_without_their_vectors_stop_sooner_with_the_same_values) {
  // Eight wanted pairs over a slowly decaying spectrum, the vectors of the first two only: the
  // other six stop at a residual whose square over the gap meets the tolerance, so the solver
  // applies the operator fewer times; the values agree with the full run to the tolerance.
  const Eigen::Index n = 400;
  Eigen::VectorXd values(n);
  for (Eigen::Index i = 0; i < n; ++i) values(i) = 1.0 / (1.0 + 0.15 * static_cast<double>(i));
  const Eigen::MatrixXd a = rotated_diagonal(values, 7);
  const auto apply = [&](Vector_block& x) { x = a * x; };
  internal::Block_lanczos_options options = lanczos_options(8, 28, 5);
  const internal::Block_lanczos_result full = internal::block_lanczos(n, apply, options);
  options.wanted_vectors = 2;
  const internal::Block_lanczos_result values_only = internal::block_lanczos(n, apply, options);
  BOOST_TEST_MESSAGE("applications: all vectors " << full.applications << ", two " << values_only.applications);
  BOOST_TEST(values_only.applications < full.applications);
  BOOST_TEST(values_only.vectors.cols() == 2);
  BOOST_TEST(full.vectors.cols() == 8);
  for (int i = 0; i < 8; ++i) BOOST_TEST(std::abs(values_only.values(i) - values(i)) < 1e-10 * values(i));
  for (int i = 0; i < 2; ++i) {
    const Eigen::VectorXd y = values_only.vectors.col(i);
    BOOST_TEST((a * y - values_only.values(i) * y).norm() <= 1e-10 * values(i));
  }
}

BOOST_AUTO_TEST_CASE(block_lanczos_completes_a_block_that_loses_rank) {
  // A rank-2 operator: after one application the block spans at most two new directions, so
  // two columns must be replaced by random ones.
  const Eigen::Index n = 200;
  Eigen::VectorXd values = Eigen::VectorXd::Zero(n);
  values(0) = 3;
  values(1) = 2;
  const Eigen::MatrixXd a = rotated_diagonal(values, 5);
  const internal::Block_lanczos_options options = lanczos_options(2, 12);
  const auto result = internal::block_lanczos(n, [&](Vector_block& x) { x = a * x; }, options);
  BOOST_TEST(std::abs(result.values(0) - 3) < 1e-12);
  BOOST_TEST(std::abs(result.values(1) - 2) < 1e-12);
  BOOST_TEST((result.vectors.transpose() * result.vectors - Eigen::MatrixXd::Identity(2, 2)).cwiseAbs().maxCoeff() <
             1e-12);
  BOOST_TEST((a * result.vectors - result.vectors * result.values.asDiagonal()).norm() < 1e-10);
}

BOOST_AUTO_TEST_CASE(block_lanczos_reports_bad_settings_and_no_convergence) {
  const Eigen::MatrixXd a = rotated_diagonal(Eigen::VectorXd::LinSpaced(100, 1, 100), 9);
  const auto apply = [&](Vector_block& x) { x = a * x; };
  internal::Block_lanczos_options options = lanczos_options(5, 14);  // not a multiple of the block size
  BOOST_CHECK_THROW(internal::block_lanczos(100, apply, options), std::invalid_argument);
  options.max_basis = 100;  // no room for the next block
  BOOST_CHECK_THROW(internal::block_lanczos(100, apply, options), std::invalid_argument);
  options.max_basis = 12;
  options.tolerance = 0;  // never met
  options.max_restarts = 3;
  BOOST_CHECK_THROW(internal::block_lanczos(100, apply, options), std::runtime_error);
}
