#include <isomatch/spectrum.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/block_lanczos.h>
#include <isomatch/internal/fem_matrices.h>
#include <isomatch/internal/supernodal_factorization.h>

#include <Eigen/Dense>
#include <Spectra/SymEigsSolver.h>
#if defined(ISOMATCH_HAS_TBB)
#include <tbb/task_group.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace isomatch {
namespace internal {
namespace {

using Sparse = Eigen::SparseMatrix<double>;

/// P (S - sigma B) P^T = L L^T with P a fill-reducing order.
struct Shifted_factor {
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p;
  Sparse lower;  ///< L, each column's diagonal first
  /// The analysis of P S P^T's pattern, which the inertia count's P (S - tau B) P^T shares.
  std::unique_ptr<Supernodal_structure> structure;
};

/// Below this size a dense generalized solver is faster and cannot miss multiplicities.
constexpr Eigen::Index dense_solver_size = 600;

/// Shift of the factored matrix S - sigma B on the unit-area mesh. Small against lambda_2 of any
/// unit-area surface (>= about 2 for elongated shapes, 8 pi for the sphere) so that the Lanczos
/// separation is good, large enough that S - sigma B is well conditioned.
constexpr double unit_area_shift = -1e-2;

/// Eigenpairs of the standard symmetric problem A g = nu g with A = L^-1 P B P^T L^-T, where
/// P (S - sigma B) P^T = L L^T. Its largest nu = 1/(lambda - sigma) are the smallest lambda; working
/// with the Cholesky factor makes A symmetric, so Lanczos needs no B-inner products (a third fewer
/// operations than the generalized shift-invert mode).
class Shift_invert_operator {
 public:
  using Scalar = double;

  Shift_invert_operator(const Sparse& lower, const Sparse& permuted_mass)
      : m_lower(lower), m_mass(permuted_mass), m_work(permuted_mass.rows()) {}

  Eigen::Index rows() const { return m_mass.rows(); }
  Eigen::Index cols() const { return m_mass.cols(); }

  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    m_work = x;
    m_lower.transpose().triangularView<Eigen::Upper>().solveInPlace(m_work);
    y.noalias() = m_mass * m_work;
    m_lower.triangularView<Eigen::Lower>().solveInPlace(y);
  }

 private:
  const Sparse& m_lower;
  const Sparse& m_mass;
  mutable Eigen::VectorXd m_work;
};

/// The operator restricted to the orthogonal complement of the columns of `found`.
class Deflated_operator {
 public:
  using Scalar = double;
  Deflated_operator(const Shift_invert_operator& op, const Eigen::MatrixXd& found)
      : m_op(op), m_found(found), m_in(op.rows()), m_out(op.rows()) {}
  Eigen::Index rows() const { return m_op.rows(); }
  Eigen::Index cols() const { return m_op.cols(); }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    m_in = x - m_found * (m_found.transpose() * x);
    m_op.perform_op(m_in.data(), m_out.data());
    Eigen::Map<Eigen::VectorXd>(y_out, rows()) = m_out - m_found * (m_found.transpose() * m_out);
  }

 private:
  const Shift_invert_operator& m_op;
  const Eigen::MatrixXd& m_found;
  mutable Eigen::VectorXd m_in, m_out;
};

Solver_error non_convergence(const Spectrum_options& options) {
  return Solver_error("mesh: the Laplace-Beltrami eigensolver did not converge in " +
                      std::to_string(options.max_iterations) + " restarts (tolerance " +
                      std::to_string(options.tolerance) +
                      "); the mesh may have needle or nearly degenerate triangles");
}

template <typename Operator>
Spectra::SymEigsSolver<Operator> run_lanczos(Operator& op, Eigen::Index nev, Eigen::Index ncv,
                                             const Spectrum_options& options, int* iterations) {
  Spectra::SymEigsSolver<Operator> solver(op, nev, ncv);
  solver.init();
  solver.compute(Spectra::SortRule::LargestAlge, options.max_iterations, options.tolerance);
  *iterations += static_cast<int>(solver.num_iterations());
  if (solver.info() != Spectra::CompInfo::Successful) throw non_convergence(options);
  return solver;
}

/// Lanczos accepts a missed eigenvalue only if its nu beats nu_k by this relative margin; the
/// inertia check counts the eigenvalues below the same bound.
constexpr double missed_eigenvalue_margin = 1e-8;

/// The bound of the inertia count for a k-th nu of `nu_k`: lambda_k raised by the search's margin.
double inertia_bound(double nu_k) { return unit_area_shift + 1.0 / (nu_k * (1 + missed_eigenvalue_margin)); }

/// How many of the eigenvalues found (nu descending) lie below tau.
int found_below(const Eigen::VectorXd& nu, double tau) {
  int found = 0;
  for (Eigen::Index i = 0; i < nu.size(); ++i)
    if (1.0 / nu(i) + unit_area_shift < tau) ++found;
  return found;
}

/// An inertia count started during the solve, at a bound tau from the Ritz values of its first
/// restart (count -1: none, or not conclusive).
struct Early_count {
  double tau = 0;
  int count = -1;
};

/// True when Sylvester's law of inertia shows that no eigenvalue below the k-th found one (by
/// the margin of the search) is missing from `nu` (nu = 1 / (lambda - sigma), descending, on the
/// unit-area mesh); false when it shows one is, or cannot tell (the search decides then). An early
/// count answers instead of a new one when its bound is at least this one's and it counts exactly
/// the eigenvalues found below it: then none below it, so none below this bound, is missing.
bool inertia_confirms_found(const Sparse& permuted_stiffness, const Sparse& permuted_mass, const Eigen::VectorXd& nu,
                            int k, const Supernodal_structure* structure, const Early_count& early) {
  const double tau = inertia_bound(nu(k - 1));
  if (early.count >= 0 && early.tau >= tau && early.count == found_below(nu, early.tau)) return true;
  // The shifted factor's order fits S - tau B as well (same pattern).
  return eigenvalues_below(permuted_stiffness, permuted_mass, tau, true, structure) == found_below(nu, tau);
}

void fix_signs(Eigen::MatrixXd& functions) {
  for (Eigen::Index c = 0; c < functions.cols(); ++c) {
    Eigen::Index largest = 0;
    functions.col(c).cwiseAbs().maxCoeff(&largest);
    if (functions(largest, c) < 0) functions.col(c) = -functions.col(c);
  }
}

/// The first m eigenvalues and k eigenfunctions (k <= m).
Spectrum dense_spectrum(const Sparse& stiffness, const Sparse& mass, int m, int k) {
  const Eigen::MatrixXd dense_stiffness(stiffness), dense_mass(mass);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(dense_stiffness, dense_mass);
  if (solver.info() != Eigen::Success) throw Solver_error("mesh: the dense Laplace-Beltrami eigensolver failed");
  Spectrum spectrum;
  spectrum.eigenvalues.assign(solver.eigenvalues().data(), solver.eigenvalues().data() + m);
  spectrum.eigenfunctions = solver.eigenvectors().leftCols(k);  // B-orthonormal by construction
  return spectrum;
}

/// The Ritz pairs of the shift-invert operator, nu = 1 / (lambda - sigma) descending, and the
/// vectors g of the standard problem (f = P^T L^-T g / sqrt(nu)).
struct Ritz_pairs {
  Eigen::VectorXd nu;
  Eigen::MatrixXd g;
};

/// The multiplicity check's search, run when the inertia count (inertia_confirms_found) does not
/// confirm the k pairs found, with every one of their vectors in `pairs`: the largest nu
/// orthogonal to everything found must not beat the k-th one; otherwise Lanczos missed a copy of
/// a repeated eigenvalue, which is added before looking again. The count answers "was anything
/// missed?" first, for one factorization instead of a search (measured: michael0, k = 11, the
/// search cost as much as the solve): when it counts exactly the eigenvalues found, the search
/// could only end at once without a change, so it is skipped. The search: a coarse one
/// first (tolerance 1e-4, 10 vectors: half the operator applications): without a missed copy the
/// largest nu left is nu_(k+3) or below, far under nu_k (0.34 nu_k for k = 5 and 0.64 nu_k for
/// k = 11 on michael0), and the check ends there. Only a candidate above half of nu_k is searched
/// again at full accuracy, which gives exactly the eigenpair the full search alone gives.
void recover_missed_copies(const Shift_invert_operator& op, int k, const Spectrum_options& options, Ritz_pairs& pairs,
                           Spectrum& spectrum) {
  Eigen::VectorXd& nu = pairs.nu;
  Eigen::MatrixXd& g = pairs.g;
  const Eigen::Index n = op.rows();
  Spectrum_options screening = options;
  screening.tolerance = std::max(options.tolerance, 1e-4);
  for (int round = 0; round < k; ++round) {
    if (g.cols() + 2 >= n) break;
    Deflated_operator deflated(op, g);
    const Eigen::Index dnev = 1;
    const double coarse =
        run_lanczos(deflated, dnev, std::min<Eigen::Index>(n - g.cols(), 10), screening, &spectrum.solver_iterations)
            .eigenvalues()(0);
    if (!(coarse > 0.5 * nu(k - 1))) break;
    const Eigen::Index dncv = std::min<Eigen::Index>(n - g.cols(), 20);
    auto search = run_lanczos(deflated, dnev, dncv, options, &spectrum.solver_iterations);
    const double candidate = search.eigenvalues()(0);
    if (!(candidate > nu(k - 1) * (1 + missed_eigenvalue_margin))) break;
    Eigen::VectorXd vector = search.eigenvectors().col(0);
    vector -= g * (g.transpose() * vector);
    vector.normalize();
    // Insert in descending order of nu.
    Eigen::Index position = 0;
    while (position < nu.size() && nu(position) >= candidate) ++position;
    Eigen::VectorXd nu_new(nu.size() + 1);
    Eigen::MatrixXd g_new(g.rows(), g.cols() + 1);
    nu_new << nu.head(position), candidate, nu.tail(nu.size() - position);
    g_new << g.leftCols(position), vector, g.rightCols(g.cols() - position);
    nu.swap(nu_new);
    g.swap(g_new);
    ++spectrum.recovered_multiplicities;
  }
}

/// Basis columns of the block solver for k wanted eigenpairs: Spectra's rule (3 (k + 2), at
/// least k + 18) with the room beyond the k + 2 held to max(24, k + 2) columns, rounded up to
/// whole blocks. Measured on michael0 (k = 11 and 21): a basis of 2 (k + 2) needs 6-24% more
/// operator applications, and keeping half the basis at a restart (block_lanczos) up to 8% fewer
/// than keeping only k + 2 + one block. The cap binds from k = 12 on; for describe's 21
/// eigenpairs it gives 48 columns instead of 72, 10 MB less at the solve's memory peak on michael0
/// (the basis is the largest block there), for 16-37% more vector applications on TOSCA meshes
/// in 1-3% more time (the Gram-Schmidt passes are cheaper over a smaller basis). A room of 24
/// alone was too little for many eigenpairs (k = 60 took 2.4 times as long), hence at least k + 2
/// (k = 30..100: within 7% of 3 (k + 2); doc/results.md).
Eigen::Index block_basis(int k) {
  const Eigen::Index wanted = k + 2;
  const Eigen::Index spectra_rule = std::max<Eigen::Index>(3 * wanted, wanted + 16);
  const Eigen::Index columns = std::min<Eigen::Index>(spectra_rule, wanted + std::max<Eigen::Index>(24, wanted));
  return (columns + lanczos_block_size - 1) / lanczos_block_size * lanczos_block_size;
}

/// Seed of the block solver's random start: fixed, so that a spectrum is the same bits every run.
constexpr std::uint64_t block_start_seed = 20091;

/// The k largest nu by block Lanczos on A = L^-1 P B P^T L^-T, applied to four vectors at once,
/// with the vectors of the first `vectors` of them.
Ritz_pairs block_ritz_pairs(const Sparse& lower, const Sparse& permuted_mass, int k, int vectors,
                            const Spectrum_options& options, Spectrum& spectrum,
                            std::function<void(const Eigen::VectorXd&)> at_first_restart = {}) {
  Vector_block massed(permuted_mass.rows(), lanczos_block_size);
  const auto apply = [&](Vector_block& x) {
    solve_lower_transposed_block(lower, x);
    massed.noalias() = permuted_mass * x;
    solve_lower_block(lower, massed);
    x.swap(massed);
  };
  Block_lanczos_options block;
  block.wanted = k;
  block.wanted_vectors = vectors;
  block.max_basis = block_basis(k);
  block.tolerance = options.tolerance;
  block.max_restarts = options.max_iterations;
  block.seed = block_start_seed;
  block.at_first_restart = std::move(at_first_restart);
  Block_lanczos_result result;
  try {
    result = block_lanczos(permuted_mass.rows(), apply, block);
  } catch (const std::runtime_error&) {
    throw non_convergence(options);
  }
  spectrum.solver_iterations += result.basis_fills;
  return {std::move(result.values), std::move(result.vectors)};
}

/// The k largest nu by Spectra's implicitly restarted Lanczos, one vector at a time (the
/// solver before the block one, kept as its cross-check and for small meshes).
Ritz_pairs spectra_ritz_pairs(Shift_invert_operator& op, int k, const Spectrum_options& options,
                              Spectrum& spectrum) {
  const Eigen::Index n = op.rows();
  // A guard of extra Ritz pairs steadies convergence at the end of the wanted range. A Krylov
  // space of 3 nev (at least nev + 16) converges in one or two restarts on TOSCA and the
  // synthetic shapes; 2 nev + 1 needed three to four, at more operator applications in all
  // (measured: michael0, k = 11, 46 applications with 29 vectors, 40 with 39).
  const Eigen::Index nev = std::min<Eigen::Index>(k + 2, n - 1);
  const Eigen::Index ncv = std::min<Eigen::Index>(n, std::max<Eigen::Index>(3 * nev, nev + 16));
  auto solver = run_lanczos(op, nev, ncv, options, &spectrum.solver_iterations);
  return {solver.eigenvalues(), solver.eigenvectors()};
}

/// The first k eigenfunctions f = P^T L^-T g / sqrt(nu) (f^T B f = nu for f = L^-T g, so the
/// scaling makes them B-orthonormal), four at a time through the block solve, formed in the
/// storage of g (which they use up): each block of g is copied out before its columns are
/// overwritten, and each row is written straight to its vertex (f_i = (L^-T g)_p(i)), so no other
/// n x k matrix is alive. A permuted copy and its reordering had been two more, 17 MB of describe
/// michael0's peak memory; the same bits.
Eigen::MatrixXd eigenfunctions_of(const Shifted_factor& factor, Ritz_pairs&& pairs, int k) {
  const Sparse& lower = factor.lower;
  const auto& order = factor.p.indices();
  Eigen::MatrixXd f = std::move(pairs.g);
  const Eigen::Index n = f.rows();
  Vector_block block(n, lanczos_block_size);
  for (int first = 0; first < k; first += lanczos_block_size) {
    const int count = std::min(lanczos_block_size, k - first);
    block.setZero();
    block.leftCols(count) = f.middleCols(first, count);
    solve_lower_transposed_block(lower, block);
    for (int c = 0; c < count; ++c) {
      const double norm = std::sqrt(pairs.nu(first + c));
      for (Eigen::Index i = 0; i < n; ++i) f(i, first + c) = block(order(i), c) / norm;
    }
  }
  f.conservativeResize(n, k);  // the pairs' vectors beyond k: columns at the end, freed in place
  return f;
}

/// Back to the mesh's own scale (lambda / area, f / sqrt(area)) and the eigenfunctions' signs.
void to_mesh_scale(Spectrum& spectrum, double area) {
  for (double& lambda : spectrum.eigenvalues) lambda /= area;
  spectrum.eigenfunctions /= std::sqrt(area);
  fix_signs(spectrum.eigenfunctions);
  spectrum.area = area;
}

}  // namespace

/// A sparse solve: the unit-area matrices permuted by the Cholesky factorization's ordering, the
/// factor, the Ritz pairs; what its multiplicity check needs of it, and its mesh and settings.
struct Multiplicity_check::State {
  Fem_matrices unit;  ///< P S P^T and P B P^T, B / area; no S while a deferred check waits
  std::unique_ptr<Shifted_factor> factor;
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;  ///< P, for a deferred check
  Ritz_pairs pairs;
  int m = 0, k = 0;   ///< eigenvalues, eigenfunctions
  Spectrum_options options;
  const Triangle_arrays* mesh = nullptr;  ///< solved again if the check does not confirm
  double area = 0;
  Spectrum tally;     ///< the solver's counters (no eigenpairs)
  Early_count early;

  /// The spectrum of `pairs` at the mesh's scale; uses up the pairs' vectors.
  Spectrum take_spectrum() {
    Spectrum spectrum = tally;
    spectrum.eigenvalues.resize(m);
    for (int i = 0; i < m; ++i) spectrum.eigenvalues[i] = 1.0 / pairs.nu(i) + unit_area_shift;
    spectrum.eigenfunctions = eigenfunctions_of(*factor, std::move(pairs), k);
    to_mesh_scale(spectrum, area);
    return spectrum;
  }
  bool confirms() const {
    if (unit.stiffness.rows() == 0) {  // a deferred check: S again, the same bits
      const Sparse stiffness = permuted_symmetric(cotangent_stiffness(*mesh), order);
      return inertia_confirms_found(stiffness, unit.mass, pairs.nu, m, nullptr, early);
    }
    return inertia_confirms_found(unit.stiffness, unit.mass, pairs.nu, m, factor ? factor->structure.get() : nullptr,
                                  early);
  }
  /// Adds the copies of repeated eigenvalues that the solve missed (the count did not confirm).
  void recover() {
    // The search deflates every eigenvector found: solved again with all of them (rare: the
    // count disagrees only for repeated eigenvalues the first Krylov space missed).
    if (pairs.g.cols() < m) pairs = block_ritz_pairs(factor->lower, unit.mass, m, m, options, tally);
    const Shift_invert_operator op(factor->lower, unit.mass);
    recover_missed_copies(op, m, options, pairs, tally);
  }
};

namespace {

/// The m smallest eigenvalues of S f = lambda B f on the unit-area mesh by shift-invert Lanczos,
/// and the first k <= m eigenfunctions: the Ritz pairs in `state`, before their multiplicity
/// check. `state.unit` holds S and B and is left permuted by the factor's fill-reducing order.
/// `check_follows`: the check runs in this call, with the factor's structure.
void sparse_ritz_pairs(Multiplicity_check::State& state, bool check_follows) {
  Fem_matrices& unit = state.unit;
  const Eigen::Index n = unit.stiffness.rows();
  Shifted_factor& factor = *state.factor;
  // S's pattern is that of S - sigma B (the FEM matrices share theirs; a lumped B is diagonal).
  factor.p = fill_reducing_ordering(unit.stiffness);
  // From here on only P S P^T and P B P^T are used (the operator; the inertia count, which
  // factors them in that order), so they replace S and B, and P (S - sigma B) P^T is formed from
  // them: the same entries, each the same difference, and one permutation fewer than permuting
  // it as well (1.3 ms on cat7). A deferred check, which runs beside other work, assembles
  // P S P^T and analyses the pattern again (8 and 8.5 ms on michael0) rather than holding them
  // (4.4 and 3.5 MB) through the solve's peak.
  {
    Sparse mass = permuted_symmetric(unit.mass, factor.p);
    unit.mass.swap(mass);  // Eigen 3.4's SparseMatrix has no move assignment
    Sparse stiffness = permuted_symmetric(unit.stiffness, factor.p);
    unit.stiffness.swap(stiffness);
  }
  Sparse shifted = unit.stiffness - unit_area_shift * unit.mass;
  if (!check_follows) Sparse().swap(unit.stiffness);
  factor.structure = std::make_unique<Supernodal_structure>(shifted);
  const bool factored = supernodal_cholesky(shifted, *factor.structure, factor.lower);
  Sparse().swap(shifted);  // the factor is all that is kept of it
  if (!check_follows) factor.structure.reset();
  if (!factored)
    throw Solver_error("mesh: the Cholesky factorization of the shifted stiffness matrix failed "
                       "(the mesh may have badly shaped triangles)");
  // Once for both uses of the block triangular solves (the block solver, the eigenfunctions).
  require_diagonal_first(factor.lower);

  const int m = state.m;
  const bool block =
      state.options.eigensolver == Eigensolver::block_lanczos && block_basis(m) + lanczos_block_size <= n;
  if (block) {
    // With the check to follow, its count starts on the other core at the first restart, on
    // the bound from the m-th Ritz value then (a lower bound of nu_m, so at or above the final
    // bound): the solve's remaining blocks hide it. It is conclusive unless lambda_(m+1) lies
    // below that bound too; the count at the final bound then runs after the solve, as before.
    Early_count early;
#if defined(ISOMATCH_HAS_TBB)
    tbb::task_group counting;  // after `early`: waits, also on an exception, before `early` goes
    std::function<void(const Eigen::VectorXd&)> start_count;
    if (check_follows)
      start_count = [&](const Eigen::VectorXd& theta) {
        if (theta.size() < m || !(theta(m - 1) > 0)) return;
        early.tau = inertia_bound(theta(m - 1));
        counting.run([&] { early.count = eigenvalues_below(unit.stiffness, unit.mass, early.tau, true,
                                                            factor.structure.get()); });
      };
    state.pairs = block_ritz_pairs(factor.lower, unit.mass, m, state.k, state.options, state.tally, start_count);
    counting.wait();
#else
    state.pairs = block_ritz_pairs(factor.lower, unit.mass, m, state.k, state.options, state.tally);
#endif
    state.early = early;
  } else {
    Shift_invert_operator op(factor.lower, unit.mass);
    state.pairs = spectra_ritz_pairs(op, m, state.options, state.tally);
  }
}

/// laplace_beltrami_spectrum(); with `unchecked`, a sparse solve's multiplicity check is left to
/// the caller: its state is put there (and stays null for a dense solve, which needs no check).
Spectrum solve_spectrum(const Triangle_arrays& mesh, const Spectrum_options& options,
                        std::unique_ptr<Multiplicity_check::State>* unchecked) {
  const Eigen::Index n = static_cast<Eigen::Index>(mesh.number_of_vertices());
  const int k = options.number_of_eigenfunctions;
  const int m = std::max(k, options.number_of_eigenvalues);
  if (k < 1) throw Parameter_error("number_of_eigenfunctions must be at least 1 (got " + std::to_string(k) + ")");
  if (m > n)
    throw Parameter_error(std::to_string(m) + (m > k ? " eigenvalues" : " eigenfunctions") +
                          " asked for, but the mesh has only " + std::to_string(n) + " vertices");
  if (mesh.number_of_faces() == 0) throw Invalid_mesh_error("the mesh has no faces");

  const double area = surface_area(mesh);
  if (!(area > 0) || !std::isfinite(area)) throw Invalid_mesh_error("mesh: zero or non-finite surface area");
  // Working on the unit-area mesh: S (scale-invariant), B/area, eigenvalues area * lambda.
  // The matrices initialize the state's member directly: assigned, Eigen 3.4's SparseMatrix
  // (no move assignment) would be copied.
  std::unique_ptr<Multiplicity_check::State> state(new Multiplicity_check::State{
      fem_matrices(mesh, options.lumped_mass), std::make_unique<Shifted_factor>(), {}, Ritz_pairs{}, m, k, options,
      &mesh, area, Spectrum{}, Early_count{}});
  Fem_matrices& unit = state->unit;
  unit.mass /= area;
  for (Eigen::Index i = 0; i < unit.stiffness.outerSize(); ++i)
    for (Sparse::InnerIterator it(unit.stiffness, i); it; ++it)
      if (!std::isfinite(it.value()))
        throw Invalid_mesh_error("mesh: non-finite cotangent weight at vertex " + std::to_string(it.row()) +
                                 " (degenerate triangle)");

  if (n <= dense_solver_size) {  // cannot miss a multiplicity: nothing left to check
    Spectrum spectrum = dense_spectrum(unit.stiffness, unit.mass, m, k);
    to_mesh_scale(spectrum, area);
    return spectrum;
  }
  sparse_ritz_pairs(*state, !unchecked);
  if (unchecked) {
    // The check needs only the matrices and the eigenvalues: the factor and the Lanczos vectors
    // (16 and 9 MB for describe michael0) are freed before it. In the rare case that it does not
    // confirm, the mesh is solved again, checked at once (completed_spectrum).
    Spectrum spectrum = state->take_spectrum();
    state->order = state->factor->p;
    state->factor.reset();
    *unchecked = std::move(state);
    return spectrum;
  }
  // Checked before the eigenfunctions are formed: the inertia count's factor is not alive next to them.
  if (!state->confirms()) state->recover();
  return state->take_spectrum();
}

}  // namespace

Multiplicity_check::Multiplicity_check() = default;
Multiplicity_check::~Multiplicity_check() = default;

bool Multiplicity_check::confirms() {
  if (!m_state) return true;
  if (!m_state->confirms()) return false;
  m_state.reset();  // its matrices are not needed any more
  return true;
}

Spectrum Multiplicity_check::completed_spectrum() {
  if (!m_state) throw std::logic_error("Multiplicity_check::completed_spectrum: no unconfirmed spectrum");
  const std::unique_ptr<State> state = std::move(m_state);
  return solve_spectrum(*state->mesh, state->options, nullptr);
}

Spectrum laplace_beltrami_spectrum(const Triangle_arrays& mesh, const Spectrum_options& options) {
  return solve_spectrum(mesh, options, nullptr);
}

Spectrum laplace_beltrami_spectrum(const Triangle_arrays& mesh, const Spectrum_options& options,
                                   Multiplicity_check& check) {
  check.m_state.reset();
  return solve_spectrum(mesh, options, &check.m_state);
}

}  // namespace internal

std::string eigenfunction_map_name(int i) { return "v:isomatch_eigenfunction_" + std::to_string(i); }

std::vector<Mesh::Property_map<Mesh::Vertex_index, double>> store_eigenfunctions(Mesh& mesh, const Spectrum& spectrum) {
  if (mesh.has_garbage() || static_cast<Eigen::Index>(mesh.number_of_vertices()) != spectrum.eigenfunctions.rows())
    throw Parameter_error("store_eigenfunctions: the spectrum does not belong to this mesh (vertex count differs, "
                          "or the mesh has removed vertices)");
  std::vector<Mesh::Property_map<Mesh::Vertex_index, double>> maps;
  for (int i = 1; i <= spectrum.eigenfunctions.cols(); ++i) {
    maps.push_back(mesh.add_property_map<Mesh::Vertex_index, double>(eigenfunction_map_name(i), 0.0).first);
    store_eigenfunction(mesh, spectrum, i, maps.back());
  }
  return maps;
}

}  // namespace isomatch
