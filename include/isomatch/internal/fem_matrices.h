// Linear finite-element matrices of the Laplace-Beltrami operator (paper §3.1).
#ifndef ISOMATCH_INTERNAL_FEM_MATRICES_H
#define ISOMATCH_INTERNAL_FEM_MATRICES_H

#include <isomatch/internal/triangle_arrays.h>

#include <Eigen/SparseCore>

namespace isomatch {
namespace internal {

class Supernodal_structure;

/// The cotangent stiffness matrix S = -L_cot of the paper: S(i,j) = -(cot a_ij + cot b_ij)/2 for
/// an edge, S(i,i) = -sum_j S(i,j). Symmetric positive semi-definite; S * 1 = 0. A boundary edge
/// has one opposite angle only, which is the natural (Neumann) condition.
Eigen::SparseMatrix<double> cotangent_stiffness(const Triangle_arrays& mesh);

/// The mass matrix B: consistent linear FEM, B(i,j) = (|t_l| + |t_r|)/12 on an edge,
/// B(i,i) = sum of the areas of the triangles at i / 6; or, lumped, the diagonal matrix of a
/// third of those areas. Both sum to the surface area.
Eigen::SparseMatrix<double> mass_matrix(const Triangle_arrays& mesh, bool lumped);

/// Both matrices of the spectrum.
struct Fem_matrices {
  Eigen::SparseMatrix<double> stiffness;  ///< cotangent_stiffness()
  Eigen::SparseMatrix<double> mass;       ///< mass_matrix()
};

/// cotangent_stiffness(mesh) and mass_matrix(mesh, lumped), the same bits, with the sparsity
/// pattern they share (consistent mass) built once.
Fem_matrices fem_matrices(const Triangle_arrays& mesh, bool lumped);

/// Total surface area.
double surface_area(const Triangle_arrays& mesh);

/// P M P^T of a symmetric matrix, with the rows of every column in increasing order (Eigen's
/// twistedBy leaves them in the order of the source, which sparse sums do not accept).
Eigen::SparseMatrix<double> permuted_symmetric(const Eigen::SparseMatrix<double>& matrix,
                                               const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>& p);

/// How many eigenvalues of S f = lambda B f (S symmetric, B symmetric positive definite) lie
/// below tau, by Sylvester's law of inertia: the negative pivots of the LDL^T factorization of
/// S - tau B. -1 when the factorization fails or a pivot is too close to zero (relative 1e-10)
/// for its sign to be sure, i.e. when tau is (nearly) an eigenvalue. `preordered`: S and B are
/// already in a fill-reducing order (permuted_symmetric() by a Cholesky factorization's P) and
/// are factored in that order instead of one computed here; the count does not depend on it.
/// `structure`: the analysis of that order's pattern (S's), if the caller has it.
int eigenvalues_below(const Eigen::SparseMatrix<double>& stiffness, const Eigen::SparseMatrix<double>& mass,
                      double tau, bool preordered = false, const Supernodal_structure* structure = nullptr);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_FEM_MATRICES_H
