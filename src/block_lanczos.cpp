#include <isomatch/internal/block_lanczos.h>

#include <Eigen/Dense>

#if defined(ISOMATCH_HAS_TBB)
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isomatch {
namespace internal {
namespace {
constexpr int b = lanczos_block_size;
}  // namespace

void require_diagonal_first(const Eigen::SparseMatrix<double>& lower) {
  if (!lower.isCompressed() || lower.rows() != lower.cols())
    throw std::invalid_argument("block triangular solve: the factor must be square and compressed");
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  for (Eigen::Index j = 0; j < lower.cols(); ++j)
    if (outer[j] == outer[j + 1] || inner[outer[j]] != j)
      throw std::invalid_argument("block triangular solve: column " + std::to_string(j) +
                                  " of the factor does not start with its diagonal");
}

namespace {

/// Uniform in [-0.5, 0.5) from the top 53 bits, the same on every standard library
/// (std::uniform_real_distribution is not specified bit for bit).
double centred_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53 - 0.5; }

using Basis = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Coefficients = Eigen::Matrix<double, Eigen::Dynamic, b, Eigen::RowMajor>;

// The Gram-Schmidt passes against the basis, row by row: the basis is row-major, so one pass
// reads each row once, and a second pass's projection (when one is needed) is fused with the
// first's subtraction. Through Eigen's GEMM each of these tall, thin products also packed the
// whole basis first: that packing had been a quarter of the spectrum on michael0.

/// One row of a block, or of the coefficients, as a packet (one AVX2 register of four doubles).
using Row = Eigen::Array<double, b, 1>;

/// Rows of the basis taken together: each coefficient row is loaded and stored once for four
/// basis rows, not once per row (the passes were bound by those loads and stores).
constexpr Eigen::Index rows_per_step = 4;

/// c += V^T w over rows first .. first + count (count <= rows_per_step) of the first m columns.
void add_projection_rows(const Basis& basis, Eigen::Index m, const Vector_block& w, Eigen::Index first,
                         Eigen::Index count, Coefficients& c) {
  const Eigen::Index stride = basis.cols();
  const double* v = basis.data() + first * stride;
  if (count == rows_per_step) {
    const Row w0 = Eigen::Map<const Row>(w.data() + first * b), w1 = Eigen::Map<const Row>(w.data() + (first + 1) * b),
              w2 = Eigen::Map<const Row>(w.data() + (first + 2) * b),
              w3 = Eigen::Map<const Row>(w.data() + (first + 3) * b);
    for (Eigen::Index j = 0; j < m; ++j)
      Eigen::Map<Row>(c.data() + j * b) +=
          v[j] * w0 + v[stride + j] * w1 + v[2 * stride + j] * w2 + v[3 * stride + j] * w3;
    return;
  }
  for (Eigen::Index r = 0; r < count; ++r) {
    const Row wr = Eigen::Map<const Row>(w.data() + (first + r) * b);
    for (Eigen::Index j = 0; j < m; ++j) Eigen::Map<Row>(c.data() + j * b) += v[r * stride + j] * wr;
  }
}

/// The passes run over a fixed number of row chunks (in parallel with TBB) and add the chunks'
/// coefficients in chunk order, so that the result is the same bits for any number of threads.
constexpr Eigen::Index row_chunks = 16;

template <typename Body>
void for_each_chunk(const Body& body) {
#if defined(ISOMATCH_HAS_TBB)
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, row_chunks, 1), [&](const tbb::blocked_range<Eigen::Index>& r) {
    for (Eigen::Index chunk = r.begin(); chunk != r.end(); ++chunk) body(chunk);
  });
#else
  for (Eigen::Index chunk = 0; chunk < row_chunks; ++chunk) body(chunk);
#endif
}

/// Rows first .. last of a chunk: whole steps of rows_per_step, the last chunk takes the rest.
std::pair<Eigen::Index, Eigen::Index> chunk_rows(Eigen::Index n, Eigen::Index chunk) {
  const Eigen::Index per_chunk = ((n + row_chunks - 1) / row_chunks + rows_per_step - 1) / rows_per_step * rows_per_step;
  return {std::min(n, chunk * per_chunk), std::min(n, (chunk + 1) * per_chunk)};
}

/// c = V^T w over the first m basis columns.
void project(const Basis& basis, Eigen::Index m, const Vector_block& w, Coefficients& c) {
  std::vector<Coefficients> partial(row_chunks, Coefficients::Zero(m, b));
  for_each_chunk([&](Eigen::Index chunk) {
    const auto [first, last] = chunk_rows(basis.rows(), chunk);
    for (Eigen::Index i = first; i < last; i += rows_per_step)
      add_projection_rows(basis, m, w, i, std::min(rows_per_step, last - i), partial[chunk]);
  });
  c.setZero(m, b);
  for (const Coefficients& p : partial) c += p;
}

/// w -= V c over rows first .. first + count (count <= rows_per_step).
void subtract_rows(const Basis& basis, Eigen::Index m, const Coefficients& c, Vector_block& w, Eigen::Index first,
                   Eigen::Index count) {
  const Eigen::Index stride = basis.cols();
  const double* v = basis.data() + first * stride;
  if (count == rows_per_step) {
    Row s0 = Row::Zero(), s1 = Row::Zero(), s2 = Row::Zero(), s3 = Row::Zero();
    for (Eigen::Index j = 0; j < m; ++j) {
      const Row cj = Eigen::Map<const Row>(c.data() + j * b);
      s0 += v[j] * cj;
      s1 += v[stride + j] * cj;
      s2 += v[2 * stride + j] * cj;
      s3 += v[3 * stride + j] * cj;
    }
    Eigen::Map<Row>(w.data() + first * b) -= s0;
    Eigen::Map<Row>(w.data() + (first + 1) * b) -= s1;
    Eigen::Map<Row>(w.data() + (first + 2) * b) -= s2;
    Eigen::Map<Row>(w.data() + (first + 3) * b) -= s3;
    return;
  }
  for (Eigen::Index r = 0; r < count; ++r) {
    Row sum = Row::Zero();
    for (Eigen::Index j = 0; j < m; ++j) sum += v[r * stride + j] * Eigen::Map<const Row>(c.data() + j * b);
    Eigen::Map<Row>(w.data() + (first + r) * b) -= sum;
  }
}

/// w -= V c; then, if `next` is given, next = V^T w of the updated w (fused: one read of the basis).
void subtract(const Basis& basis, Eigen::Index m, const Coefficients& c, Vector_block& w, Coefficients* next) {
  std::vector<Coefficients> partial(next ? row_chunks : 0, Coefficients::Zero(m, b));
  for_each_chunk([&](Eigen::Index chunk) {
    const auto [first, last] = chunk_rows(basis.rows(), chunk);
    for (Eigen::Index i = first; i < last; i += rows_per_step) {
      const Eigen::Index count = std::min(rows_per_step, last - i);
      subtract_rows(basis, m, c, w, i, count);
      if (next) add_projection_rows(basis, m, w, i, count, partial[chunk]);
    }
  });
  if (!next) return;
  next->setZero(m, b);
  for (const Coefficients& p : partial) *next += p;
}

/// Orthonormalizes the columns of `w` = A V_j (V_j: basis columns m - b .. m) against the first
/// `m` basis columns and among themselves: on return w holds Q with A V_j = V C + Q R,
/// `projection` = C (m x b) and `coupling` = R (upper triangular). First the local step of the
/// Lanczos recurrence: the coupling to the earlier columns is known (`known`, rows `known_from`
/// .. m - b: the previous block's R^T, or every kept Ritz vector's after a restart) and V_j's own
/// block is projected out, which leaves only rounding against the rest of the basis. Then a
/// classical Gram-Schmidt pass against the whole basis, and a second one only for a block in
/// which a column lost more than half its norm to the first (Daniel-Gragg-Kaufman-Stewart:
/// twice is enough, and once is when the norm survives): two reads of the basis per block
/// instead of three. Among themselves the columns take modified Gram-Schmidt twice. A column
/// that loses all but 1e-10 of its norm is dependent on what came before (an invariant subspace
/// was found): it is replaced by a random vector orthogonal to everything, with a zero coupling.
void orthonormalize(const Basis& basis, Eigen::Index m, Eigen::Index known_from, const Eigen::MatrixXd& known,
                    Vector_block& w, Eigen::MatrixXd& projection, Eigen::MatrixXd& coupling, std::mt19937_64& rng) {
  const Eigen::Array<double, 1, b> incoming = w.colwise().norm().array();
  projection.setZero(m, b);
  if (m > 0) {
    const Eigen::Index current = m - b;
    if (current > known_from) {
      w.noalias() -= basis.middleCols(known_from, current - known_from) * known;
      projection.middleRows(known_from, current - known_from) = known;
    }
    const Eigen::MatrixXd own = basis.middleCols(current, b).transpose() * w;
    w.noalias() -= basis.middleCols(current, b) * own;
    projection.bottomRows(b) = own;

    Coefficients first, second;
    project(basis, m, w, first);
    bool once_is_enough = true;
    for (int c = 0; c < b; ++c) once_is_enough = once_is_enough && first.col(c).norm() <= 0.5 * w.col(c).norm();
    subtract(basis, m, first, w, once_is_enough ? nullptr : &second);
    projection += first;
    if (!once_is_enough) {
      subtract(basis, m, second, w, nullptr);
      projection += second;
    }
  }
  coupling.setZero(b, b);
  for (int c = 0; c < b; ++c) {
    for (int pass = 0; pass < 2; ++pass)
      for (int d = 0; d < c; ++d) {
        const double h = w.col(d).dot(w.col(c));
        w.col(c) -= h * w.col(d);
        coupling(d, c) += h;
      }
    const double norm = w.col(c).norm();
    if (norm > 1e-10 * incoming(c)) {
      coupling(c, c) = norm;
      w.col(c) /= norm;
      continue;
    }
    for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, c) = centred_uniform(rng);
    for (int pass = 0; pass < 2; ++pass) {
      if (m > 0) w.col(c) -= basis.leftCols(m) * (basis.leftCols(m).transpose() * w.col(c));
      for (int d = 0; d < c; ++d) w.col(c) -= w.col(d).dot(w.col(c)) * w.col(d);
    }
    w.col(c).normalize();
  }
}

/// The first columns of the basis become V S (V: the first `applied` columns, S: applied x kept),
/// in place, a few rows at a time: each row of V S needs only that row of V, and the n x kept
/// product through a temporary had been the solver's peak memory (15 MB more than the basis for
/// describe michael0). 240 rows are whole panels of the GEMM kernel (12 rows with AVX2), so every
/// row comes out as in the product of the whole basis, to the bit.
void keep_ritz_vectors(Basis& basis, Eigen::Index applied, const Eigen::Ref<const Eigen::MatrixXd>& s) {
  constexpr Eigen::Index rows_per_block = 240;
  Eigen::MatrixXd rows;
  for (Eigen::Index first = 0; first < basis.rows(); first += rows_per_block) {
    const Eigen::Index count = std::min(rows_per_block, basis.rows() - first);
    rows.noalias() = basis.block(first, 0, count, applied) * s;
    basis.block(first, 0, count, s.cols()) = rows;
  }
}

/// The converged Ritz vectors V S as the result's n x wanted matrix, without a second n x wanted
/// matrix next to the whole basis (it had been 8.8 MB of describe michael0's peak memory): V S
/// is formed in the basis (keep_ritz_vectors, the same bits as the product), its rows are packed
/// to the front of the storage and the storage shrunk (realloc, in place) before the copy out.
Eigen::MatrixXd ritz_vectors(Basis&& basis, Eigen::Index applied, const Eigen::Ref<const Eigen::MatrixXd>& s) {
  keep_ritz_vectors(basis, applied, s);
  const Eigen::Index n = basis.rows(), stride = basis.cols(), wanted = s.cols();
  double* data = basis.data();
  // Row i moves from i * stride to i * wanted: backwards in memory, so a forward copy is safe.
  for (Eigen::Index i = 1; i < n; ++i) std::copy_n(data + i * stride, wanted, data + i * wanted);
  basis.conservativeResize((n * wanted + stride - 1) / stride, stride);
  Eigen::MatrixXd vectors =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(basis.data(), n, wanted);
  basis.resize(0, 0);
  return vectors;
}

}  // namespace

void solve_lower_block(const Eigen::SparseMatrix<double>& lower, Vector_block& x) {
  // A block row as one fixed-size Eigen array, so that each update is one vector operation: with
  // plain loops over the four columns, -O3 unrolled them into four scalar updates before the
  // vectorizer saw them (GCC 12), and the solve took 1.8 instead of 1.0 ms on michael0. Fused
  // multiply-subtract either way, so the same bits.
  using Block_row = Eigen::Array<double, 1, b>;
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  const double* value = lower.valuePtr();
  double* data = x.data();
  for (Eigen::Index j = 0; j < lower.cols(); ++j) {
    Eigen::Map<Block_row> xj(data + j * b);
    xj *= 1.0 / value[outer[j]];
    const Block_row solved = xj;
    for (int p = outer[j] + 1; p < outer[j + 1]; ++p)
      Eigen::Map<Block_row>(data + static_cast<std::size_t>(inner[p]) * b) -= value[p] * solved;
  }
}

void solve_lower_transposed_block(const Eigen::SparseMatrix<double>& lower, Vector_block& x) {
  // Each column's sum runs in two interleaved halves: one accumulator made the column a chain of
  // dependent fused multiply-adds (its four lanes are one register), and the solve, latency-bound,
  // took 1.66 ms on michael0 against the forward solve's 1.09 ms; with two, 1.14 ms.
  using Block_row = Eigen::Array<double, 1, b>;
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  const double* value = lower.valuePtr();
  double* data = x.data();
  const auto row = [&](int p) { return Eigen::Map<const Block_row>(data + static_cast<std::size_t>(inner[p]) * b); };
  for (Eigen::Index j = lower.cols() - 1; j >= 0; --j) {
    Eigen::Map<Block_row> xj(data + j * b);
    Block_row even = xj, odd = Block_row::Zero();
    const int end = outer[j + 1];
    int p = outer[j] + 1;
    for (; p + 1 < end; p += 2) {
      even -= value[p] * row(p);
      odd -= value[p + 1] * row(p + 1);
    }
    if (p < end) even -= value[p] * row(p);
    xj = (even + odd) * (1.0 / value[outer[j]]);
  }
}

Block_lanczos_result block_lanczos(Eigen::Index n, const std::function<void(Vector_block&)>& apply,
                                   const Block_lanczos_options& options) {
  const Eigen::Index max_basis = options.max_basis;
  const int wanted = options.wanted;
  if (wanted < 1 || max_basis % b != 0 || max_basis < wanted + b || n < max_basis + b)
    throw std::invalid_argument("block_lanczos: " + std::to_string(wanted) + " wanted eigenpairs, a basis of " +
                                std::to_string(max_basis) + " and n = " + std::to_string(n) + " do not fit");
  const Eigen::Index kept_at_restart = std::max<Eigen::Index>(wanted, max_basis / 2);
  std::mt19937_64 rng(options.seed);
  Basis basis(n, max_basis);
  Eigen::MatrixXd projected = Eigen::MatrixXd::Zero(max_basis, max_basis);  // V^T A V
  Vector_block w(n, b);
  Eigen::MatrixXd projection, coupling;
  for (Eigen::Index i = 0; i < n; ++i)
    for (int c = 0; c < b; ++c) w(i, c) = centred_uniform(rng);
  orthonormalize(basis, 0, 0, Eigen::MatrixXd(), w, projection, coupling, rng);
  basis.leftCols(b) = w;

  // Invariant: the first `applied` columns have their images A v in span(basis, next block);
  // the block after them (columns applied .. applied + b) is the next one to apply A to.
  Eigen::Index applied = 0;
  // Rows coupled_from .. applied of the next block's column of V^T A V are known: the previous
  // block's (or, after a restart, every kept vector's) coupling to it; the rows above are zero.
  Eigen::Index coupled_from = 0;
  Block_lanczos_result result;
  result.basis_fills = 1;
  Vector_block block(n, b);
  const double smallest_scale = std::pow(std::numeric_limits<double>::epsilon(), 2.0 / 3.0);
  while (true) {
    block = basis.middleCols(applied, b);
    apply(block);
    result.applications += b;
    w.swap(block);
    const Eigen::Index m = applied + b;
    orthonormalize(basis, m, coupled_from, projected.block(coupled_from, applied, applied - coupled_from, b), w,
                   projection, coupling, rng);
    projected.block(0, applied, m, b) = projection;
    projected.block(applied, 0, b, m) = projection.transpose();
    projected.block(applied, applied, b, b) =
        0.5 * (projection.bottomRows(b) + projection.bottomRows(b).transpose());
    applied = m;

    // Rayleigh-Ritz; the residual of Ritz pair (theta, V s) is |R s_last|, s_last the entries
    // of s on the last applied block.
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(projected.topLeftCorner(applied, applied));
    const Eigen::VectorXd theta = ritz.eigenvalues().reverse();
    const Eigen::MatrixXd s = ritz.eigenvectors().rowwise().reverse();
    const auto is_converged = [&](int i) {
      const double scale = std::max(smallest_scale, std::abs(theta(i)));
      const double residual = (coupling * s.block(applied - b, i, b, 1)).norm();
      if (residual <= options.tolerance * scale) return true;
      if (i < options.wanted_vectors || residual > std::sqrt(options.tolerance) * scale) return false;
      double gap = std::numeric_limits<double>::infinity();
      if (i > 0) gap = theta(i - 1) - theta(i);
      if (i + 1 < applied) gap = std::min(gap, theta(i) - theta(i + 1));
      return residual * residual <= options.tolerance * scale * gap;
    };
    // Fewer Ritz pairs than wanted in the first steps: a pair beyond them is not there to test.
    int converged = 0;
    while (converged < std::min<Eigen::Index>(wanted, applied) && is_converged(converged)) ++converged;
    if (converged == wanted) {
      result.values = theta.head(wanted);
      result.vectors =
          ritz_vectors(std::move(basis), applied, s.leftCols(std::min(wanted, options.wanted_vectors)));
      return result;
    }
    if (applied + b <= max_basis) {
      basis.middleCols(applied, b) = w;
      projected.block(applied, applied - b, b, b) = coupling;
      projected.block(applied - b, applied, b, b) = coupling.transpose();
      coupled_from = applied - b;
      continue;
    }
    // Thick restart: keep the best Ritz vectors (their Rayleigh quotient is diagonal) and go on
    // from the residual block, coupled to kept vector i by R s_last(i).
    if (result.basis_fills > options.max_restarts)
      throw std::runtime_error("block_lanczos: no convergence in " + std::to_string(options.max_restarts) +
                               " restarts");
    if (result.basis_fills == 1 && options.at_first_restart) options.at_first_restart(theta);
    ++result.basis_fills;
    keep_ritz_vectors(basis, applied, s.leftCols(kept_at_restart));
    basis.middleCols(kept_at_restart, b) = w;
    const Eigen::MatrixXd kept_coupling = coupling * s.block(applied - b, 0, b, kept_at_restart);
    projected.setZero();
    projected.topLeftCorner(kept_at_restart, kept_at_restart).diagonal() = theta.head(kept_at_restart);
    projected.block(kept_at_restart, 0, b, kept_at_restart) = kept_coupling;
    projected.block(0, kept_at_restart, kept_at_restart, b) = kept_coupling.transpose();
    applied = kept_at_restart;
    coupled_from = 0;
  }
}

}  // namespace internal
}  // namespace isomatch
