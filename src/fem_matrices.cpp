#include <isomatch/internal/fem_matrices.h>

#include <isomatch/internal/supernodal_factorization.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

namespace isomatch {
namespace internal {
namespace {

using Vec3 = std::array<double, 3>;

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

double triangle_area(const Triangle_arrays& mesh, const std::array<std::uint32_t, 3>& t) {
  return 0.5 * norm(cross(sub(mesh.points[t[1]], mesh.points[t[0]]), sub(mesh.points[t[2]], mesh.points[t[0]])));
}

// The matrices are assembled straight into their compressed columns instead of through
// triplets: on michael0 the triplets (1.3 M of them, 20 MB) and Eigen's setFromTriplets, with its
// transposed copy, were a fifth of `isomatch spectrum --k 11`. The values are the same bits: an
// entry is the sum of the same contributions in the same order (face by face, in the order the
// triplets were emitted), each slot starting at -0.0 so that its first addition gives the first
// contribution exactly, as setFromTriplets does (its sign of zero included). test_spectrum
// compares both assemblies entry for entry.

/// The pattern of the linear-FEM matrices: column v holds v and, unless `diagonal_only`, every
/// vertex sharing a triangle with v, rows in increasing order (Eigen's compressed layout); and
/// where each triangle's entries are among the values, found while the columns are built (a
/// binary search in a column per entry, 21 per triangle, had been two thirds of the assembly).
struct Fem_pattern {
  std::vector<int> outer;     ///< n + 1 column starts
  std::vector<int> inner;     ///< row of each entry
  std::vector<int> diagonal;  ///< entry (v, v) of every vertex v
  /// For corner c of triangle f: entry (t[c], t[c+1]) at 6f + 2c, (t[c+1], t[c]) at 6f + 2c + 1
  /// (row, column; corners modulo 3). Empty for a diagonal-only pattern.
  std::vector<int> edges;
};

Fem_pattern fem_pattern(const Triangle_arrays& mesh, bool diagonal_only) {
  const std::size_t n = mesh.number_of_vertices(), m = mesh.triangles.size();
  const int per_corner = diagonal_only ? 1 : 3;
  std::vector<int> start(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) start[t[c] + 1] += per_corner;
  std::partial_sum(start.begin(), start.end(), start.begin());
  // Column v gathers, for each corner at v, the corner's vertex and (unless diagonal_only) the
  // triangle's two others; corners[k] is the corner 3f + c of the k-th such group (kept only
  // for the edge entries, which a diagonal-only pattern has not).
  std::vector<int> rows(static_cast<std::size_t>(start[n]));
  std::vector<std::uint32_t> corners(diagonal_only ? 0 : 3 * m);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < m; ++f) {
    const auto& t = mesh.triangles[f];
    for (int c = 0; c < 3; ++c) {
      if (!diagonal_only) corners[static_cast<std::size_t>(fill[t[c]] / 3)] = static_cast<std::uint32_t>(3 * f + c);
      int* out = rows.data() + fill[t[c]];
      fill[t[c]] += per_corner;
      out[0] = static_cast<int>(t[c]);
      if (!diagonal_only) {
        out[1] = static_cast<int>(t[(c + 1) % 3]);
        out[2] = static_cast<int>(t[(c + 2) % 3]);
      }
    }
  }
  Fem_pattern pattern;
  pattern.outer.assign(n + 1, 0);
  pattern.inner.reserve(rows.size() / 2 + n);
  pattern.diagonal.resize(n);
  if (!diagonal_only) pattern.edges.resize(6 * m);
  std::vector<int> entry_of_row(n);  // scratch: the entry of each row of the current column
  for (std::size_t v = 0; v < n; ++v) {
    const auto first = rows.begin() + start[v], last = rows.begin() + start[v + 1];
    std::sort(first, last);
    const int column_start = static_cast<int>(pattern.inner.size());
    pattern.inner.insert(pattern.inner.end(), first, std::unique(first, last));
    pattern.outer[v + 1] = static_cast<int>(pattern.inner.size());
    for (int k = column_start; k < pattern.outer[v + 1]; ++k) entry_of_row[pattern.inner[k]] = k;
    pattern.diagonal[v] = entry_of_row[v];
    if (diagonal_only) continue;
    // Column v = t[c] holds (t[c+1], t[c]), slot 6f + 2c + 1, and (t[c+2], t[c]), which is
    // (t[c'], t[c'+1]) for corner c' = c + 2, slot 6f + 2c'.
    for (int k = start[v] / 3; k < start[v + 1] / 3; ++k) {
      const std::uint32_t f = corners[k] / 3, c = corners[k] % 3;
      const auto& t = mesh.triangles[f];
      pattern.edges[6 * f + 2 * c + 1] = entry_of_row[t[(c + 1) % 3]];
      pattern.edges[6 * f + 2 * ((c + 2) % 3)] = entry_of_row[t[(c + 2) % 3]];
    }
  }
  return pattern;
}

/// A compressed matrix with the entries of `pattern`, each value -0.0 (see above), for the
/// assembly to add into: no values array beside it to copy in afterwards.
Eigen::SparseMatrix<double> matrix_of_pattern(const Fem_pattern& pattern) {
  const auto n = static_cast<Eigen::Index>(pattern.outer.size() - 1);
  Eigen::SparseMatrix<double> matrix(n, n);
  matrix.resizeNonZeros(static_cast<Eigen::Index>(pattern.inner.size()));
  std::copy(pattern.outer.begin(), pattern.outer.end(), matrix.outerIndexPtr());
  std::copy(pattern.inner.begin(), pattern.inner.end(), matrix.innerIndexPtr());
  std::fill_n(matrix.valuePtr(), pattern.inner.size(), -0.0);
  return matrix;
}

/// `pattern` is fem_pattern(mesh, false).
Eigen::SparseMatrix<double> stiffness_on(const Fem_pattern& pattern, const Triangle_arrays& mesh) {
  Eigen::SparseMatrix<double> matrix = matrix_of_pattern(pattern);
  double* values = matrix.valuePtr();
  const int* edge = pattern.edges.data();
  for (const auto& t : mesh.triangles) {
    // The angle at corner c is opposite the edge (c+1, c+2): cot = (u.v) / |u x v|.
    const double twice_area =
        norm(cross(sub(mesh.points[t[1]], mesh.points[t[0]]), sub(mesh.points[t[2]], mesh.points[t[0]])));
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t i = t[(c + 1) % 3], j = t[(c + 2) % 3];
      const Vec3 u = sub(mesh.points[i], mesh.points[t[c]]);
      const Vec3 v = sub(mesh.points[j], mesh.points[t[c]]);
      const double half_cot = 0.5 * dot(u, v) / twice_area;
      const int ij = 2 * ((c + 1) % 3);  // edge (i, j) is the one from corner c + 1
      values[edge[ij]] += -half_cot;
      values[edge[ij + 1]] += -half_cot;
      values[pattern.diagonal[i]] += half_cot;
      values[pattern.diagonal[j]] += half_cot;
    }
    edge += 6;
  }
  return matrix;
}

/// `pattern` is fem_pattern(mesh, lumped).
Eigen::SparseMatrix<double> mass_on(const Fem_pattern& pattern, const Triangle_arrays& mesh, bool lumped) {
  Eigen::SparseMatrix<double> matrix = matrix_of_pattern(pattern);
  double* values = matrix.valuePtr();
  const int* edge = pattern.edges.data();
  for (const auto& t : mesh.triangles) {
    const double area = triangle_area(mesh, t);
    for (int c = 0; c < 3; ++c) {
      if (lumped) {
        values[pattern.diagonal[t[c]]] += area / 3.0;
      } else {
        values[pattern.diagonal[t[c]]] += area / 6.0;
        values[edge[2 * c]] += area / 12.0;
        values[edge[2 * c + 1]] += area / 12.0;
      }
    }
    if (!lumped) edge += 6;
  }
  return matrix;
}

}  // namespace

Eigen::SparseMatrix<double> cotangent_stiffness(const Triangle_arrays& mesh) {
  return stiffness_on(fem_pattern(mesh, false), mesh);
}

Eigen::SparseMatrix<double> mass_matrix(const Triangle_arrays& mesh, bool lumped) {
  return mass_on(fem_pattern(mesh, lumped), mesh, lumped);
}

Fem_matrices fem_matrices(const Triangle_arrays& mesh, bool lumped) {
  // The consistent mass matrix has the stiffness matrix's pattern (every vertex and its
  // triangles' other vertices): it is computed once for both.
  // Initialized from the temporaries, not assigned: Eigen 3.4's SparseMatrix has no move
  // assignment, and an assignment copied each matrix once more.
  const Fem_pattern pattern = fem_pattern(mesh, false);
  return {stiffness_on(pattern, mesh), lumped ? mass_matrix(mesh, true) : mass_on(pattern, mesh, false)};
}

double surface_area(const Triangle_arrays& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) area += triangle_area(mesh, t);
  return area;
}

Eigen::SparseMatrix<double> permuted_symmetric(const Eigen::SparseMatrix<double>& matrix,
                                               const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>& p) {
  Eigen::SparseMatrix<double> permuted;
  permuted = matrix.twistedBy(p);
  // The transpose of a symmetric matrix is itself; Eigen assigns it column by column of the
  // source's rows, which leaves every column's rows in increasing order.
  return permuted.transpose();
}

int eigenvalues_below(const Eigen::SparseMatrix<double>& stiffness, const Eigen::SparseMatrix<double>& mass,
                      double tau, bool preordered, const Supernodal_structure* structure) {
  using Sparse = Eigen::SparseMatrix<double>;
  Sparse shifted = stiffness - tau * mass;
  if (!preordered) {
    Sparse permuted = permuted_symmetric(shifted, fill_reducing_ordering(shifted));
    shifted.swap(permuted);
  }
  Eigen::VectorXd pivots;
  const bool factored = preordered && structure ? supernodal_ldlt_pivots(shifted, *structure, pivots)
                                                : supernodal_ldlt_pivots(shifted, Supernodal_structure(shifted), pivots);
  if (!factored) return -1;
  if (!(pivots.cwiseAbs().minCoeff() > 1e-10 * pivots.cwiseAbs().maxCoeff())) return -1;
  return static_cast<int>((pivots.array() < 0).count());
}

}  // namespace internal
}  // namespace isomatch
