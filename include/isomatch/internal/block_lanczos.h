// Block Lanczos for the largest eigenpairs of a symmetric operator, and the multi-vector sparse
// kernels that make a block cheaper per vector than one vector at a time.
//
// Why a block method: the spectrum's cost is the operator A = L^-1 B L^-T, two triangular solves
// with the Cholesky factor L per application. A solve streams all of L from memory whether it
// carries one vector or four, so four vectors side by side (each row's four values contiguous)
// cost 1.6 ms a vector instead of 6.3 ms on michael0 (52,565 vertices, 1.36 M factor entries,
// AVX2). Block Krylov spaces need more vectors than single-vector Lanczos for the same accuracy
// (68 against Spectra's 46 for k = 11 there), which leaves the block method about twice as fast
// in the solves. Eigen's own triangular solve takes a dense right-hand side one column at a time;
// it stays as the kernels' cross-check in the tests.
#ifndef ISOMATCH_INTERNAL_BLOCK_LANCZOS_H
#define ISOMATCH_INTERNAL_BLOCK_LANCZOS_H

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <cstdint>
#include <functional>
#include <limits>

namespace isomatch {
namespace internal {

/// Vectors per block: four doubles are one AVX2 register, and the measured cost per vector of
/// the triangular solves falls from 6.3 ms (one) to 1.6 ms (four) on michael0; larger blocks
/// save little more per vector (1.0 ms at eight) and need more vectors in all (120 at eight).
constexpr int lanczos_block_size = 4;

/// n x lanczos_block_size vectors, row-major: row i holds entry i of every vector of the block,
/// so that a sparse kernel touches the four values with one load.
using Vector_block = Eigen::Matrix<double, Eigen::Dynamic, lanczos_block_size, Eigen::RowMajor>;

/// Throws std::invalid_argument unless `lower` is square, compressed and each of its columns
/// starts with the diagonal entry: the layout of Eigen's SimplicialLLT factor, which the two
/// solves below assume (checked once here, not in every solve).
void require_diagonal_first(const Eigen::SparseMatrix<double>& lower);

/// X <- L^-1 X for a lower triangular L that passes require_diagonal_first().
void solve_lower_block(const Eigen::SparseMatrix<double>& lower, Vector_block& x);

/// X <- L^-T X for the same L.
void solve_lower_transposed_block(const Eigen::SparseMatrix<double>& lower, Vector_block& x);

/// Settings of block_lanczos().
struct Block_lanczos_options {
  int wanted = 1;              ///< largest eigenpairs to converge
  /// Of the `wanted` pairs, the first this many need their vectors; the others only their values,
  /// which converge first: a Ritz value's error is at most |r|^2 / gap (Kato-Temple; gap: to the
  /// nearest other Ritz value), the square of its residual |r| over the gap, against |r| for the
  /// vector. Such a pair is converged when that estimate meets the tolerance (with |r| at most
  /// sqrt(tolerance) |theta| as a guard against a gap not yet resolved), or its residual does.
  int wanted_vectors = std::numeric_limits<int>::max();
  Eigen::Index max_basis = 0;  ///< basis columns before a thick restart (a multiple of the block size)
  double tolerance = 1e-10;    ///< residual |A y - theta y| <= tolerance * |theta| (as Spectra's test)
  int max_restarts = 1000;     ///< std::runtime_error beyond it
  std::uint64_t seed = 0;      ///< of the random start block (and of any breakdown replacement)
  /// Called once, at the first thick restart, with the Ritz values then (descending): lower
  /// bounds of the largest eigenvalues, for work that a caller can start on an estimate.
  std::function<void(const Eigen::VectorXd&)> at_first_restart;
};

/// The converged eigenpairs, largest first.
struct Block_lanczos_result {
  Eigen::VectorXd values;   ///< theta_1 >= ... >= theta_wanted
  Eigen::MatrixXd vectors;  ///< n x min(wanted_vectors, wanted), orthonormal
  int basis_fills = 0;      ///< thick restarts + 1
  int applications = 0;     ///< vectors the operator was applied to
};

/// The `wanted` largest eigenpairs of the symmetric n x n operator that `apply` applies to a
/// block in place. Thick-restarted block Lanczos with full reorthogonalization (after the local
/// step of the recurrence, classical Gram-Schmidt against the whole basis, twice where a column
/// lost half its norm), so the projected matrix is the Rayleigh quotient of the basis itself; at
/// a restart the `max_basis` / 2 best Ritz vectors are kept. A block that loses rank (an
/// invariant subspace) is completed with seeded random vectors. Deterministic: the same inputs
/// give the same bits, whatever the number of threads. Needs n >= max_basis + lanczos_block_size.
Block_lanczos_result block_lanczos(Eigen::Index n, const std::function<void(Vector_block&)>& apply,
                                   const Block_lanczos_options& options);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_BLOCK_LANCZOS_H
