// Supernodal (multifrontal) LL^T and LDL^T factorizations of sparse symmetric matrices, for the
// spectrum's shifted factor and its inertia count.
//
// Why not Eigen's SimplicialLLT / SimplicialLDLT: they eliminate one column at a time through
// sparse scatter and gather, 34 ms for each of the spectrum's two factorizations on michael0
// (a factor of 1.36 M entries). Here the columns of a supernode (a chain of columns with nested
// structure) are eliminated together on a dense frontal matrix, the wide fronts with Eigen's
// blocked dense kernels: 12 ms, the same factor pattern. CHOLMOD's supernodal factorization
// would do the same but depends on a BLAS, and with Debian's reference BLAS it took 130-170 ms
// there. Eigen's simplicial factorizations stay as the cross-check in the tests.
#ifndef ISOMATCH_INTERNAL_SUPERNODAL_FACTORIZATION_H
#define ISOMATCH_INTERNAL_SUPERNODAL_FACTORIZATION_H

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <cstddef>
#include <vector>

namespace isomatch {
namespace internal {

/// P for the fill-reducing order P A P^T of a symmetric matrix: Eigen's approximate minimum
/// degree ordering, computed as Eigen's SimplicialLLT computes it (the same permutation).
Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> fill_reducing_ordering(
    const Eigen::SparseMatrix<double>& symmetric);

/// The symbolic analysis of a symmetric sparsity pattern, in its own order: the elimination tree,
/// its supernodes (maximal chains of columns j, j + 1 where j's parent is j + 1 and column j of
/// the factor has one entry more than column j + 1, so their structures are nested) and each
/// supernode's row structure. Every matrix with this pattern can be factored with it.
class Supernodal_structure {
 public:
  /// `symmetric`: square, compressed, both triangles stored with the rows of every column in
  /// increasing order (as the FEM matrices and permuted_symmetric() give them).
  explicit Supernodal_structure(const Eigen::SparseMatrix<double>& symmetric);

  Eigen::Index size() const { return m_size; }
  Eigen::Index factor_nonzeros() const { return m_column_start.back(); }

 private:
  friend bool supernodal_cholesky(const Eigen::SparseMatrix<double>&, const Supernodal_structure&,
                                  Eigen::SparseMatrix<double>&);
  friend bool supernodal_ldlt_pivots(const Eigen::SparseMatrix<double>&, const Supernodal_structure&,
                                     Eigen::VectorXd&);
  /// The multifrontal elimination: LL^T into `lower`, or LDL^T with its pivots into `pivots`.
  template <bool cholesky>
  bool factor(const Eigen::SparseMatrix<double>& symmetric, Eigen::SparseMatrix<double>* lower,
              Eigen::VectorXd* pivots) const;

  int m_size = 0;
  std::vector<int> m_first_column;  ///< supernode s: columns [m_first_column[s], m_first_column[s + 1])
  std::vector<int> m_parent;        ///< supernode of the parent of s's last column; -1 for a root
  std::vector<int> m_child_start, m_children;  ///< the children of s, ascending
  std::vector<int> m_row_start, m_rows;        ///< s's rows, ascending (its own columns first)
  std::vector<int> m_column_start;  ///< the factor's column pointers
  std::vector<int> m_order;         ///< the supernodes in elimination order (a postorder)
  std::size_t m_largest_front = 0;  ///< rows of the largest front
  std::size_t m_largest_stack = 0;  ///< doubles of waiting updates at most
};

/// L with A = L L^T, A in the structure's order (already permuted; its lower triangle is read,
/// its pattern must be the analysed one or part of it). False when A is not
/// numerically positive definite. L is compressed, each column's rows ascending with the diagonal
/// first: the layout of Eigen's SimplicialLLT factor (the same pattern for the same order).
bool supernodal_cholesky(const Eigen::SparseMatrix<double>& symmetric, const Supernodal_structure& structure,
                         Eigen::SparseMatrix<double>& lower);

/// The pivots D of A = L D L^T without pivoting (as Eigen's SimplicialLDLT), A in the structure's
/// order; L itself is not kept, only the fronts that are still to be assembled. False when a
/// pivot is exactly zero.
bool supernodal_ldlt_pivots(const Eigen::SparseMatrix<double>& symmetric, const Supernodal_structure& structure,
                            Eigen::VectorXd& pivots);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_SUPERNODAL_FACTORIZATION_H
