#include <isomatch/internal/fem_matrices.h>

#include <Eigen/SparseCholesky>

#include <cmath>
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

}  // namespace

Eigen::SparseMatrix<double> cotangent_stiffness(const Triangle_arrays& mesh) {
  const Eigen::Index n = static_cast<Eigen::Index>(mesh.number_of_vertices());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(mesh.number_of_faces() * 9);
  for (const auto& t : mesh.triangles) {
    // The angle at corner c is opposite the edge (c+1, c+2): cot = (u.v) / |u x v|.
    const double twice_area =
        norm(cross(sub(mesh.points[t[1]], mesh.points[t[0]]), sub(mesh.points[t[2]], mesh.points[t[0]])));
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t i = t[(c + 1) % 3], j = t[(c + 2) % 3];
      const Vec3 u = sub(mesh.points[i], mesh.points[t[c]]);
      const Vec3 v = sub(mesh.points[j], mesh.points[t[c]]);
      const double half_cot = 0.5 * dot(u, v) / twice_area;
      triplets.emplace_back(i, j, -half_cot);
      triplets.emplace_back(j, i, -half_cot);
      triplets.emplace_back(i, i, half_cot);
      triplets.emplace_back(j, j, half_cot);
    }
  }
  Eigen::SparseMatrix<double> stiffness(n, n);
  stiffness.setFromTriplets(triplets.begin(), triplets.end());
  return stiffness;
}

Eigen::SparseMatrix<double> mass_matrix(const Triangle_arrays& mesh, bool lumped) {
  const Eigen::Index n = static_cast<Eigen::Index>(mesh.number_of_vertices());
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(mesh.number_of_faces() * (lumped ? 3 : 9));
  for (const auto& t : mesh.triangles) {
    const double area = triangle_area(mesh, t);
    for (int c = 0; c < 3; ++c) {
      if (lumped) {
        triplets.emplace_back(t[c], t[c], area / 3.0);
      } else {
        triplets.emplace_back(t[c], t[c], area / 6.0);
        triplets.emplace_back(t[c], t[(c + 1) % 3], area / 12.0);
        triplets.emplace_back(t[(c + 1) % 3], t[c], area / 12.0);
      }
    }
  }
  Eigen::SparseMatrix<double> mass(n, n);
  mass.setFromTriplets(triplets.begin(), triplets.end());
  return mass;
}

double surface_area(const Triangle_arrays& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) area += triangle_area(mesh, t);
  return area;
}

int eigenvalues_below(const Eigen::SparseMatrix<double>& stiffness, const Eigen::SparseMatrix<double>& mass,
                      double tau, const Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int>* ordering) {
  using Sparse = Eigen::SparseMatrix<double>;
  Eigen::VectorXd pivots;
  if (ordering) {
    Sparse permuted;
    permuted = Sparse(stiffness - tau * mass).twistedBy(*ordering);
    const Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt(permuted);
    if (ldlt.info() != Eigen::Success) return -1;
    pivots = ldlt.vectorD();
  } else {
    const Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt(stiffness - tau * mass);
    if (ldlt.info() != Eigen::Success) return -1;
    pivots = ldlt.vectorD();
  }
  if (!(pivots.cwiseAbs().minCoeff() > 1e-10 * pivots.cwiseAbs().maxCoeff())) return -1;
  return static_cast<int>((pivots.array() < 0).count());
}

}  // namespace internal
}  // namespace isomatch
