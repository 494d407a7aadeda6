#define BOOST_TEST_MODULE spectrum
#include <boost/test/unit_test.hpp>

#include <isomatch/internal/fem_matrices.h>
#include <isomatch/internal/supernodal_factorization.h>
#include <isomatch/shape_generators.h>
#include <isomatch/spectrum.h>
#include <isomatch/threads.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

using namespace isomatch;

namespace {

Spectrum spectrum_of(const Mesh& mesh, int k, bool lumped = false) {
  return laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(k).lumped_mass(lumped));
}

Mesh transformed(const Mesh& mesh, double scale) {
  // A rotation about an oblique axis, a scaling and a translation.
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Mesh copy = mesh;
  for (auto v : copy.vertices()) {
    const Point_3& p = copy.point(v);
    const Eigen::Vector3d q = scale * rotation * Eigen::Vector3d(p.x(), p.y(), p.z()) + Eigen::Vector3d(5, -3, 2);
    copy.point(v) = Point_3(q.x(), q.y(), q.z());
  }
  return copy;
}

/// Largest relative error of the sphere's eigenvalues l(l+1), l = 1..3, each with multiplicity 2l+1.
double sphere_relative_error(const Spectrum& s) {
  double worst = std::abs(s.eigenvalues[0]);
  std::size_t i = 1;
  for (int l = 1; l <= 3; ++l)
    for (int copy = 0; copy < 2 * l + 1; ++copy, ++i)
      worst = std::max(worst, std::abs(s.eigenvalues[i] - l * (l + 1)) / (l * (l + 1)));
  return worst;
}

/// The assembly through Eigen's triplets that fem_matrices.cpp replaced, kept as its cross-check.
Eigen::SparseMatrix<double> triplet_matrix(const internal::Triangle_arrays& mesh, bool stiffness, bool lumped) {
  using Vec = Eigen::Vector3d;
  auto point = [&](std::uint32_t v) { return Vec(mesh.points[v][0], mesh.points[v][1], mesh.points[v][2]); };
  std::vector<Eigen::Triplet<double>> triplets;
  for (const auto& t : mesh.triangles) {
    const double twice_area = std::sqrt((point(t[1]) - point(t[0])).cross(point(t[2]) - point(t[0])).squaredNorm());
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t i = t[(c + 1) % 3], j = t[(c + 2) % 3];
      if (stiffness) {
        const Vec u = point(i) - point(t[c]), v = point(j) - point(t[c]);
        const double half_cot = 0.5 * u.dot(v) / twice_area;
        triplets.emplace_back(i, j, -half_cot);
        triplets.emplace_back(j, i, -half_cot);
        triplets.emplace_back(i, i, half_cot);
        triplets.emplace_back(j, j, half_cot);
      } else if (lumped) {
        triplets.emplace_back(t[c], t[c], 0.5 * twice_area / 3.0);
      } else {
        triplets.emplace_back(t[c], t[c], 0.5 * twice_area / 6.0);
        triplets.emplace_back(t[c], t[(c + 1) % 3], 0.5 * twice_area / 12.0);
        triplets.emplace_back(t[(c + 1) % 3], t[c], 0.5 * twice_area / 12.0);
      }
    }
  }
  const auto n = static_cast<Eigen::Index>(mesh.number_of_vertices());
  Eigen::SparseMatrix<double> matrix(n, n);
  matrix.setFromTriplets(triplets.begin(), triplets.end());
  return matrix;
}

/// Same pattern, layout and value bits (the sign of zero included).
bool identical(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  if (!a.isCompressed() || !b.isCompressed() || a.rows() != b.rows() || a.nonZeros() != b.nonZeros()) return false;
  const std::size_t nnz = static_cast<std::size_t>(a.nonZeros());
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + nnz, b.innerIndexPtr()) &&
         std::memcmp(a.valuePtr(), b.valuePtr(), nnz * sizeof(double)) == 0;
}

/// Three meshes for the solver's paths: a bumped rectangle (simple eigenvalues, sparse solve),
/// eight copies of a sphere (eight-fold eigenvalues that the first block Krylov space does not
/// hold in full, so that the multiplicity check has to recover copies), and a mesh small enough
/// for the dense solver.
struct Solver_test_meshes {
  Mesh rectangle = make_rectangle(2.0, 1.3, 60, 40), spheres = make_icosphere(3), small = make_icosphere(2);
  Solver_test_meshes() {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> bump(-0.02, 0.02);
    for (auto v : rectangle.vertices()) rectangle.point(v) = rectangle.point(v) + Kernel::Vector_3(0, 0, bump(rng));
    for (int c = 1; c < 8; ++c) {
      Mesh other = make_icosphere(3);
      for (auto v : other.vertices()) other.point(v) = other.point(v) + Kernel::Vector_3(4.0 * c, 0, 0);
      spheres.join(other);
    }
  }
};

}  // namespace

BOOST_AUTO_TEST_CASE(fem_assembly_equals_the_triplet_assembly_bit_for_bit) {
  // Integer coordinates make every contribution exact up to one correctly rounded sqrt and
  // division, so both assemblies compute the same contributions whatever the compiler contracts,
  // and only the order of the sums can differ. A bumpy grid with random diagonals (valences 4 to
  // 8, boundary edges with one opposite angle), its triangles shuffled, and a small mesh with a
  // right angle (a cotangent of +-0) and a vertex in no triangle (an empty column).
  std::mt19937 rng(5);
  internal::Triangle_arrays grid;
  const int side = 24;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) grid.points.push_back({double(2 * x), double(2 * y), double(rng() % 4)});
  for (int y = 0; y + 1 < side; ++y)
    for (int x = 0; x + 1 < side; ++x) {
      const std::uint32_t a = y * side + x, b = a + 1, c = a + side, d = c + 1;
      if (rng() % 2) {
        grid.triangles.push_back({a, b, d});
        grid.triangles.push_back({a, d, c});
      } else {
        grid.triangles.push_back({a, b, c});
        grid.triangles.push_back({b, d, c});
      }
    }
  std::shuffle(grid.triangles.begin(), grid.triangles.end(), rng);
  internal::Triangle_arrays small;
  small.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {1, 1, 2}, {3, -1, 2}};
  small.triangles = {{4, 2, 1}, {0, 1, 2}, {5, 1, 0}};
  for (const internal::Triangle_arrays* mesh : {&grid, &small}) {
    BOOST_TEST(identical(internal::cotangent_stiffness(*mesh), triplet_matrix(*mesh, true, false)));
    for (bool lumped : {false, true}) {
      BOOST_TEST(identical(internal::mass_matrix(*mesh, lumped), triplet_matrix(*mesh, false, lumped)));
      const internal::Fem_matrices both = internal::fem_matrices(*mesh, lumped);
      BOOST_TEST(identical(both.stiffness, triplet_matrix(*mesh, true, false)));
      BOOST_TEST(identical(both.mass, triplet_matrix(*mesh, false, lumped)));
    }
  }
}

BOOST_AUTO_TEST_CASE(fem_matrices_invariants) {
  const Mesh mesh = make_torus(2.0, 0.7, 40, 20);
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  const Eigen::SparseMatrix<double> stiffness = internal::cotangent_stiffness(arrays);
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(stiffness.rows());
  // S 1 = 0 (constants are harmonic), S symmetric.
  BOOST_TEST((stiffness * ones).cwiseAbs().maxCoeff() < 1e-12);
  BOOST_TEST((Eigen::SparseMatrix<double>(stiffness.transpose()) - stiffness).norm() < 1e-12);
  // Both mass matrices sum to the area.
  const double area = internal::surface_area(arrays);
  for (bool lumped : {false, true})
    BOOST_TEST(std::abs(ones.dot(internal::mass_matrix(arrays, lumped) * ones) - area) < 1e-10 * area);
}

BOOST_AUTO_TEST_CASE(unit_sphere_eigenvalues_and_multiplicities) {
  // 16 = 1 + 3 + 5 + 7 eigenpairs: l = 0..3, so every multiplicity 2l+1 must be found in full.
  const Spectrum coarse = spectrum_of(make_icosphere(3), 16);
  const Spectrum fine = spectrum_of(make_icosphere(4), 16);
  BOOST_TEST_MESSAGE("sphere relative error: 642 vertices " << sphere_relative_error(coarse) << ", 2562 vertices "
                                                            << sphere_relative_error(fine));
  // Linear FEM converges as h^2: the finer sphere (half the edge length) has a quarter the error.
  BOOST_TEST(sphere_relative_error(fine) < 0.006);
  BOOST_TEST(sphere_relative_error(fine) < 0.35 * sphere_relative_error(coarse));
}

BOOST_AUTO_TEST_CASE(sparse_solver_recovers_repeated_eigenvalues) {
  // 10,242 vertices: above the dense-solver size, so Lanczos and its multiplicity check run.
  const Spectrum s = spectrum_of(make_icosphere(5), 16);
  BOOST_TEST_MESSAGE("icosphere(5): recovered " << s.recovered_multiplicities << " copies, error "
                                                << sphere_relative_error(s));
  BOOST_TEST(sphere_relative_error(s) < 0.002);
  // The cluster l = 3 (eigenvalue 12, seven copies) must not leak a copy of l = 4 (20).
  BOOST_TEST(s.eigenvalues[15] < 13.0);
}

BOOST_AUTO_TEST_CASE(eigenfunctions_are_mass_orthonormal_and_first_is_constant) {
  for (bool lumped : {false, true}) {
    const Mesh mesh = make_icosphere(5);
    const Spectrum s = spectrum_of(mesh, 8, lumped);
    const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
    const Eigen::SparseMatrix<double> mass = internal::mass_matrix(arrays, lumped);
    const Eigen::MatrixXd gram = s.eigenfunctions.transpose() * (mass * s.eigenfunctions);
    BOOST_TEST((gram - Eigen::MatrixXd::Identity(8, 8)).cwiseAbs().maxCoeff() < 1e-8);
    const Eigen::VectorXd f1 = s.eigenfunctions.col(0);
    BOOST_TEST((f1.array() - f1.mean()).abs().maxCoeff() < 1e-8 * std::abs(f1.mean()));
    // Residuals S f - lambda B f are small against B f.
    const Eigen::SparseMatrix<double> stiffness = internal::cotangent_stiffness(arrays);
    for (int i = 1; i < 8; ++i) {
      const Eigen::VectorXd f = s.eigenfunctions.col(i);
      const Eigen::VectorXd residual = stiffness * f - s.eigenvalues[i] * (mass * f);
      BOOST_TEST(residual.norm() < 1e-6 * s.eigenvalues[i] * (mass * f).norm());
    }
  }
}

BOOST_AUTO_TEST_CASE(flat_rectangle_neumann_eigenvalues) {
  // Neumann eigenvalues of [0,a]x[0,b]: pi^2 (m^2/a^2 + n^2/b^2).
  const double a = 2.0, b = 1.0;
  const Spectrum s = spectrum_of(make_rectangle(a, b, 80, 40), 6);
  std::vector<double> expected;
  for (int m = 0; m <= 4; ++m)
    for (int n = 0; n <= 2; ++n) expected.push_back(M_PI * M_PI * (m * m / (a * a) + n * n / (b * b)));
  std::sort(expected.begin(), expected.end());
  BOOST_TEST(std::abs(s.eigenvalues[0]) < 1e-8);
  for (int i = 1; i < 6; ++i) {
    BOOST_TEST_MESSAGE("rectangle lambda_" << i + 1 << " " << s.eigenvalues[i] << " expected " << expected[i]);
    BOOST_TEST(std::abs(s.eigenvalues[i] - expected[i]) < 0.005 * expected[i]);
  }
}

BOOST_AUTO_TEST_CASE(torus_spectrum_sparse_equals_dense) {
  // 1,200 vertices take the sparse shift-invert path; a dense generalized solve of the same
  // matrices is the cross-check.
  const Mesh mesh = make_torus(2.0, 0.7, 40, 30);
  const Spectrum sparse = spectrum_of(mesh, 10);
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  const Eigen::MatrixXd stiffness(internal::cotangent_stiffness(arrays));
  const Eigen::MatrixXd mass(internal::mass_matrix(arrays, false));
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense(stiffness, mass);
  for (int i = 1; i < 10; ++i) BOOST_TEST(std::abs(sparse.eigenvalues[i] - dense.eigenvalues()(i)) < 1e-8 * dense.eigenvalues()(i));
}

BOOST_AUTO_TEST_CASE(inertia_counts_eigenvalues_below_a_shift) {
  // The multiplicity check's count: against a dense solve of a torus (simple and double
  // eigenvalues) at every midpoint between distinct eigenvalues, and on the sphere's multiplets
  // (1, 3, 5, 7 copies of l(l+1)).
  const auto torus = internal::to_triangle_arrays(make_torus(2.0, 0.7, 30, 15), parameters::default_values());
  const Eigen::SparseMatrix<double> stiffness = internal::cotangent_stiffness(torus);
  const Eigen::SparseMatrix<double> mass = internal::mass_matrix(torus, false);
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> dense{Eigen::MatrixXd(stiffness), Eigen::MatrixXd(mass)};
  const Eigen::VectorXd lambda = dense.eigenvalues();
  // The count with a given fill-reducing ordering (the spectrum's Cholesky one) is the same.
  const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> cholesky(
      Eigen::SparseMatrix<double>(stiffness + mass));
  const Eigen::SparseMatrix<double> permuted_stiffness = internal::permuted_symmetric(stiffness, cholesky.permutationP());
  const Eigen::SparseMatrix<double> permuted_mass = internal::permuted_symmetric(mass, cholesky.permutationP());
  // P S P^T exactly, every column's rows increasing.
  const Eigen::MatrixXd p = Eigen::MatrixXd(cholesky.permutationP());
  BOOST_TEST((Eigen::MatrixXd(permuted_stiffness) == p * Eigen::MatrixXd(stiffness) * p.transpose()));
  for (Eigen::Index c = 0; c < permuted_stiffness.outerSize(); ++c)
    for (int e = permuted_stiffness.outerIndexPtr()[c] + 1; e < permuted_stiffness.outerIndexPtr()[c + 1]; ++e)
      BOOST_TEST(permuted_stiffness.innerIndexPtr()[e - 1] < permuted_stiffness.innerIndexPtr()[e]);
  int checked = 0;
  for (Eigen::Index i = 0; i + 1 < 40; ++i) {
    if (lambda(i + 1) - lambda(i) < 1e-6 * lambda(i + 1)) continue;  // inside a multiplet
    const double tau = 0.5 * (lambda(i) + lambda(i + 1));
    BOOST_TEST(internal::eigenvalues_below(stiffness, mass, tau) == i + 1);
    BOOST_TEST(internal::eigenvalues_below(permuted_stiffness, permuted_mass, tau, true) == i + 1);
    ++checked;
  }
  BOOST_TEST(checked > 15);
  const auto sphere = internal::to_triangle_arrays(make_icosphere(4), parameters::default_values());
  const Eigen::SparseMatrix<double> s_stiffness = internal::cotangent_stiffness(sphere);
  const Eigen::SparseMatrix<double> s_mass = internal::mass_matrix(sphere, false);
  BOOST_TEST(internal::eigenvalues_below(s_stiffness, s_mass, 1.0) == 1);
  BOOST_TEST(internal::eigenvalues_below(s_stiffness, s_mass, 4.0) == 4);
  BOOST_TEST(internal::eigenvalues_below(s_stiffness, s_mass, 9.0) == 9);
  BOOST_TEST(internal::eigenvalues_below(s_stiffness, s_mass, 15.0) == 16);
}

namespace {

using Sparse = Eigen::SparseMatrix<double>;

/// Matrices whose factors have narrow fronts and wide ones: S + B (positive definite) and
/// S - 30 B (indefinite) of a torus, an icosphere (lumped mass) and a monkey saddle (a
/// boundary), and a dense random SPD matrix (one front of 40 columns).
std::vector<std::pair<Sparse, Sparse>> factorization_test_matrices() {
  std::vector<std::pair<Sparse, Sparse>> pairs;
  const auto add = [&](const Mesh& mesh, bool lumped) {
    const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
    const internal::Fem_matrices fem = internal::fem_matrices(arrays, lumped);
    pairs.emplace_back(fem.stiffness + fem.mass, fem.stiffness - 30 * fem.mass);
  };
  add(make_torus(2.0, 0.7, 40, 20), false);
  add(make_icosphere(3), true);
  add(make_monkey_saddle(21), false);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd g(40, 40);
  for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
  const Eigen::MatrixXd spd = g * g.transpose() + 40 * Eigen::MatrixXd::Identity(40, 40);
  const Eigen::MatrixXd indefinite = spd - 60 * Eigen::MatrixXd::Identity(40, 40);
  pairs.emplace_back(spd.sparseView(), indefinite.sparseView());
  return pairs;
}

}  // namespace

BOOST_AUTO_TEST_CASE(supernodal_cholesky_equals_eigen_simplicial_cholesky) {
  // The hand-written factorization against the library one it replaces: the same fill-reducing
  // order, the same factor pattern, values to rounding, and L L^T = P A P^T.
  for (const auto& [matrix, indefinite] : factorization_test_matrices()) {
    const Eigen::SimplicialLLT<Sparse, Eigen::Lower, Eigen::AMDOrdering<int>> reference(matrix);
    BOOST_TEST_REQUIRE(reference.info() == Eigen::Success);
    const auto p = internal::fill_reducing_ordering(matrix);
    BOOST_TEST((p.indices() == reference.permutationP().indices()));
    const Sparse permuted = internal::permuted_symmetric(matrix, p);
    const internal::Supernodal_structure structure(permuted);
    Sparse lower;
    BOOST_TEST_REQUIRE(internal::supernodal_cholesky(permuted, structure, lower));
    const Sparse& expected = reference.matrixL().nestedExpression();
    BOOST_TEST_REQUIRE(lower.nonZeros() == expected.nonZeros());
    BOOST_TEST(structure.factor_nonzeros() == expected.nonZeros());
    BOOST_TEST(std::equal(expected.outerIndexPtr(), expected.outerIndexPtr() + expected.cols() + 1,
                          lower.outerIndexPtr()));
    BOOST_TEST(std::equal(expected.innerIndexPtr(), expected.innerIndexPtr() + expected.nonZeros(),
                          lower.innerIndexPtr()));
    const double scale = Eigen::Map<const Eigen::VectorXd>(expected.valuePtr(), expected.nonZeros()).cwiseAbs().maxCoeff();
    double difference = 0;
    for (Eigen::Index e = 0; e < expected.nonZeros(); ++e)
      difference = std::max(difference, std::abs(lower.valuePtr()[e] - expected.valuePtr()[e]));
    BOOST_TEST(difference <= 1e-12 * scale);
    const Eigen::MatrixXd product = Eigen::MatrixXd(lower) * Eigen::MatrixXd(lower).transpose();
    BOOST_TEST((product - Eigen::MatrixXd(permuted)).cwiseAbs().maxCoeff() <= 1e-12 * Eigen::MatrixXd(permuted).cwiseAbs().maxCoeff());
    // An indefinite matrix has no Cholesky factor.
    const Sparse permuted_indefinite = internal::permuted_symmetric(indefinite, p);
    BOOST_TEST(!internal::supernodal_cholesky(permuted_indefinite, structure, lower));
  }
}

BOOST_AUTO_TEST_CASE(supernodal_ldlt_pivots_equal_eigen_simplicial_ldlt) {
  for (const auto& [matrix, indefinite] : factorization_test_matrices()) {
    const auto p = internal::fill_reducing_ordering(matrix);
    const internal::Supernodal_structure structure(internal::permuted_symmetric(matrix, p));
    for (const Sparse* source : {&matrix, &indefinite}) {
      const Sparse permuted = internal::permuted_symmetric(*source, p);
      const Eigen::SimplicialLDLT<Sparse, Eigen::Lower, Eigen::NaturalOrdering<int>> reference(permuted);
      BOOST_TEST_REQUIRE(reference.info() == Eigen::Success);
      Eigen::VectorXd pivots;
      BOOST_TEST_REQUIRE(internal::supernodal_ldlt_pivots(permuted, structure, pivots));
      const Eigen::VectorXd expected = reference.vectorD();
      BOOST_TEST(((pivots - expected).cwiseAbs().array() <= 1e-9 * expected.cwiseAbs().array()).all());
      BOOST_TEST((pivots.array() < 0).count() == (expected.array() < 0).count());
    }
    // The indefinite matrices have negative pivots (the count is not trivially zero).
    Eigen::VectorXd pivots;
    BOOST_TEST_REQUIRE(internal::supernodal_ldlt_pivots(internal::permuted_symmetric(indefinite, p), structure, pivots));
    BOOST_TEST((pivots.array() < 0).count() > 0);
  }
  // A zero pivot without pivoting: reported, not divided by.
  Eigen::MatrixXd swap(2, 2);
  swap << 0, 1, 1, 0;
  const Sparse sparse_swap = swap.sparseView();
  Eigen::VectorXd pivots;
  BOOST_TEST(!internal::supernodal_ldlt_pivots(sparse_swap, internal::Supernodal_structure(sparse_swap), pivots));
}

BOOST_AUTO_TEST_CASE(supernodal_factorization_refuses_matrices_it_cannot_read) {
  Sparse rectangular(3, 2);
  rectangular.insert(0, 0) = 1;
  rectangular.makeCompressed();
  BOOST_CHECK_THROW(internal::Supernodal_structure{rectangular}, std::invalid_argument);
  Sparse identity(3, 3);
  identity.setIdentity();
  identity.makeCompressed();
  const internal::Supernodal_structure structure(identity);
  Sparse larger(4, 4);
  larger.setIdentity();
  larger.makeCompressed();
  Sparse lower;
  BOOST_CHECK_THROW(internal::supernodal_cholesky(larger, structure, lower), std::invalid_argument);
  BOOST_TEST(internal::supernodal_cholesky(identity, structure, lower));
  BOOST_TEST((Eigen::MatrixXd(lower) == Eigen::MatrixXd::Identity(3, 3)));
}

BOOST_AUTO_TEST_CASE(scaling_divides_eigenvalues_by_square_and_rigid_motion_changes_nothing) {
  const Mesh mesh = make_torus(2.0, 0.7, 48, 24);
  const Spectrum reference = spectrum_of(mesh, 8);
  for (double scale : {1.0, 1e-4, 37.0, 1e4}) {
    const Spectrum moved = spectrum_of(transformed(mesh, scale), 8);
    for (int i = 1; i < 8; ++i)
      BOOST_TEST(std::abs(moved.eigenvalues[i] * scale * scale - reference.eigenvalues[i]) <
                 1e-7 * reference.eigenvalues[i]);
  }
}

BOOST_AUTO_TEST_CASE(each_component_adds_a_zero_eigenvalue) {
  // Two disjoint spheres in one mesh: two zero eigenvalues, then the sphere's l = 1 triple twice.
  Mesh mesh = make_icosphere(4);
  Mesh second = make_icosphere(4);
  for (auto v : second.vertices()) second.point(v) = second.point(v) + Kernel::Vector_3(5, 0, 0);
  mesh.join(second);
  const Spectrum s = spectrum_of(mesh, 8);
  BOOST_TEST(std::abs(s.eigenvalues[0]) < 1e-8);
  BOOST_TEST(std::abs(s.eigenvalues[1]) < 1e-8);
  for (int i = 2; i < 8; ++i) BOOST_TEST(std::abs(s.eigenvalues[i] - 2.0) < 0.02);
}

BOOST_AUTO_TEST_CASE(eigenfunctions_stored_in_property_maps) {
  Mesh mesh = make_icosphere(3);
  const Spectrum s = spectrum_of(mesh, 5);
  const auto maps = store_eigenfunctions(mesh, s);
  BOOST_TEST_REQUIRE(maps.size() == 5u);
  BOOST_TEST(eigenfunction_map_name(3) == "v:isomatch_eigenfunction_3");
  for (int i = 1; i <= 5; ++i) {
    auto map = mesh.property_map<Mesh::Vertex_index, double>("v:isomatch_eigenfunction_" + std::to_string(i));
    BOOST_REQUIRE(map.second);
    for (auto v : mesh.vertices()) {
      BOOST_TEST(map.first[v] == s.eigenfunctions(static_cast<Eigen::Index>(v), i - 1));
      BOOST_TEST(maps[static_cast<std::size_t>(i - 1)][v] == map.first[v]);
    }
  }
  // Another mesh's spectrum, or an eigenfunction the spectrum does not have: refused.
  Mesh other = make_icosphere(2);
  BOOST_CHECK_THROW(store_eigenfunctions(other, s), Parameter_error);
  auto map = mesh.add_property_map<Mesh::Vertex_index, double>("v:test", 0.0).first;
  BOOST_CHECK_THROW(store_eigenfunction(mesh, s, 6, map), Parameter_error);
  BOOST_CHECK_THROW(store_eigenfunction(mesh, s, 0, map), Parameter_error);
}

BOOST_AUTO_TEST_CASE(bad_parameters_are_rejected) {
  const Mesh mesh = make_icosphere(1);  // 42 vertices
  BOOST_CHECK_THROW(spectrum_of(mesh, 0), Parameter_error);
  BOOST_CHECK_THROW(spectrum_of(mesh, 43), Parameter_error);
  BOOST_CHECK_NO_THROW(spectrum_of(mesh, 42));
}

BOOST_AUTO_TEST_CASE(ill_conditioned_mesh_converges_or_fails_with_a_message_never_garbage) {
  // A 40 x 40 grid whose middle column of cells is squeezed to a width of 1e-7: a band of
  // needle triangles with cotangent weights around 1e7 next to ordinary ones.
  Mesh mesh = make_rectangle(1.0, 1.0, 40, 40);
  const double x_min = std::min_element(mesh.points().begin(), mesh.points().end(),
                                        [](const Point_3& a, const Point_3& b) { return a.x() < b.x(); })->x();
  for (auto v : mesh.vertices()) {
    const Point_3 p = mesh.point(v);
    const long column = std::lround((p.x() - x_min) * 40);  // 0..40
    const double x = column <= 20 ? column / 40.0 : 0.5 + 1e-7 + (column - 21) * (0.5 - 1e-7) / 19;
    mesh.point(v) = Point_3(x, p.y(), p.z());
  }
  const auto arrays = internal::to_triangle_arrays(mesh, parameters::default_values());
  const Eigen::SparseMatrix<double> stiffness = internal::cotangent_stiffness(arrays);
  const Eigen::SparseMatrix<double> mass = internal::mass_matrix(arrays, false);
  BOOST_TEST(stiffness.coeffs().cwiseAbs().maxCoeff() > 1e5);  // really ill-conditioned

  // Defaults: whatever the solver returns must be eigenpairs (residual, B-orthonormality).
  Spectrum_options options;
  options.number_of_eigenfunctions = 8;
  try {
    const Spectrum s = internal::laplace_beltrami_spectrum(arrays, options);
    for (int i = 0; i < 8; ++i) {
      const Eigen::VectorXd f = s.eigenfunctions.col(i);
      const double residual = (stiffness * f - s.eigenvalues[i] * (mass * f)).norm();
      // Backward error: the residual relative to the size of the matrices applied to f.
      const double scale = stiffness.norm() * f.norm() + std::abs(s.eigenvalues[i]) * mass.norm() * f.norm();
      BOOST_TEST(std::isfinite(s.eigenvalues[i]));
      BOOST_TEST(residual <= 1e-9 * scale);
    }
    BOOST_TEST_MESSAGE("ill-conditioned grid: converged, lambda_2 = " << s.eigenvalues[1]);
    const Eigen::MatrixXd gram = s.eigenfunctions.transpose() * mass * s.eigenfunctions;
    BOOST_TEST((gram - Eigen::MatrixXd::Identity(8, 8)).cwiseAbs().maxCoeff() < 1e-6);
  } catch (const Solver_error& e) {
    BOOST_TEST_MESSAGE("ill-conditioned grid: " << e.what());
    BOOST_TEST(std::string(e.what()).find("did not converge") != std::string::npos);
  }

  // An iteration cap the solver cannot meet is an error with a message, not a hang or a result.
  options.max_iterations = 1;
  options.tolerance = 1e-15;
  options.number_of_eigenfunctions = 30;
  try {
    internal::laplace_beltrami_spectrum(arrays, options);
    BOOST_FAIL("one Lanczos restart at tolerance 1e-15 cannot converge on this mesh");
  } catch (const Solver_error& e) {
    BOOST_TEST(std::string(e.what()).find("did not converge in 1 restarts") != std::string::npos);
  }
}

BOOST_AUTO_TEST_CASE(block_lanczos_equals_spectra_lanczos) {
  // The block solver against the single-vector one it replaced (Spectra's), on a rectangle
  // with seeded bumps (2,501 vertices, no symmetry: simple eigenvalues, eigenfunctions unique up
  // to the fixed sign) and the sphere (multiplets of 3, 5 and 7: the block finds up to four
  // copies, the multiplicity check the rest).
  Mesh rectangle = make_rectangle(2.0, 1.3, 60, 40);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> bump(-0.02, 0.02);
  for (auto v : rectangle.vertices()) rectangle.point(v) = rectangle.point(v) + Kernel::Vector_3(0, 0, bump(rng));
  const Mesh sphere = make_icosphere(5);
  for (const Mesh* mesh : {static_cast<const Mesh*>(&rectangle), &sphere}) {
    const auto arrays = internal::to_triangle_arrays(*mesh, parameters::default_values());
    Spectrum_options options;
    options.number_of_eigenfunctions = 16;
    const Spectrum block = internal::laplace_beltrami_spectrum(arrays, options);
    options.eigensolver = Eigensolver::spectra_lanczos;
    const Spectrum spectra = internal::laplace_beltrami_spectrum(arrays, options);
    for (int i = 1; i < 16; ++i)
      BOOST_TEST(std::abs(block.eigenvalues[i] - spectra.eigenvalues[i]) < 1e-10 * spectra.eigenvalues[i]);
    if (mesh == &rectangle) {
      const Eigen::SparseMatrix<double> mass = internal::mass_matrix(arrays, false);
      for (int i = 1; i < 16; ++i) {
        const Eigen::VectorXd difference = block.eigenfunctions.col(i) - spectra.eigenfunctions.col(i);
        BOOST_TEST(std::sqrt(difference.dot(mass * difference)) < 1e-6);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(eigenvalues_without_their_eigenfunctions_equal_the_full_solve) {
  // number_of_eigenvalues beyond the eigenfunctions: the same eigenvalues (to the tolerance),
  // only the eigenfunctions asked for, equal to the full solve's. On the bumped rectangle (simple
  // eigenvalues); on eight copies of a sphere, whose eight-fold eigenvalues the first block
  // Krylov space does not hold in full (the multiplicity check needs every eigenvector found,
  // so the solve is repeated with them); and on a mesh small enough for the dense solver.
  const Solver_test_meshes meshes;
  const Mesh &rectangle = meshes.rectangle, &spheres = meshes.spheres, &small = meshes.small;
  for (const Mesh* mesh : {static_cast<const Mesh*>(&rectangle), static_cast<const Mesh*>(&spheres), &small}) {
    const auto arrays = internal::to_triangle_arrays(*mesh, parameters::default_values());
    Spectrum_options options;
    options.number_of_eigenfunctions = 18;
    const Spectrum full = internal::laplace_beltrami_spectrum(arrays, options);
    const Spectrum values_only =
        laplace_beltrami_spectrum(*mesh, parameters::number_of_eigenfunctions(3).number_of_eigenvalues(18));
    BOOST_TEST(values_only.eigenvalues.size() == 18u);
    BOOST_TEST(values_only.eigenfunctions.cols() == 3);
    BOOST_TEST(values_only.recovered_multiplicities == full.recovered_multiplicities);
    if (mesh == &spheres) BOOST_TEST(full.recovered_multiplicities > 0);
    for (int i = 0; i < 18; ++i)
      BOOST_TEST(std::abs(values_only.eigenvalues[i] - full.eigenvalues[i]) <= 1e-10 * std::max(full.eigenvalues[i], 1e-6));
    if (mesh == &rectangle) {
      const Eigen::SparseMatrix<double> mass = internal::mass_matrix(arrays, false);
      for (int i = 0; i < 3; ++i) {
        const Eigen::VectorXd difference = values_only.eigenfunctions.col(i) - full.eigenfunctions.col(i);
        BOOST_TEST(std::sqrt(difference.dot(mass * difference)) < 1e-6);
      }
    }
  }
  Spectrum_options too_many;
  too_many.number_of_eigenvalues = static_cast<int>(small.number_of_vertices()) + 1;
  BOOST_CHECK_THROW(
      internal::laplace_beltrami_spectrum(internal::to_triangle_arrays(small, parameters::default_values()), too_many),
      Parameter_error);
}

BOOST_AUTO_TEST_CASE(a_deferred_multiplicity_check_gives_the_checked_spectrum) {
  // The check left to the caller (describe_shape's Multiplicity_check): where the inertia count
  // confirms (a bumped rectangle), the spectrum returned before it is the checked spectrum bit for
  // bit; where it does not (eight spheres, eight-fold eigenvalues that the first Krylov space
  // misses), completed_spectrum() is; a dense solve needs no check.
  const Solver_test_meshes meshes;
  const Mesh &rectangle = meshes.rectangle, &spheres = meshes.spheres, &small = meshes.small;
  auto same_bits = [](const Spectrum& a, const Spectrum& b) {
    return a.eigenvalues == b.eigenvalues && a.eigenfunctions.rows() == b.eigenfunctions.rows() &&
           a.eigenfunctions.cols() == b.eigenfunctions.cols() && a.eigenfunctions == b.eigenfunctions &&
           a.recovered_multiplicities == b.recovered_multiplicities;
  };
  for (const Mesh* mesh : {static_cast<const Mesh*>(&rectangle), static_cast<const Mesh*>(&spheres), &small}) {
    const auto arrays = internal::to_triangle_arrays(*mesh, parameters::default_values());
    Spectrum_options options;
    options.number_of_eigenfunctions = 6;
    options.number_of_eigenvalues = 18;
    const Spectrum checked = internal::laplace_beltrami_spectrum(arrays, options);
    internal::Multiplicity_check check;
    const Spectrum unchecked = internal::laplace_beltrami_spectrum(arrays, options, check);
    const bool confirmed = check.confirms();
    BOOST_TEST(confirmed == (mesh != &spheres));
    if (confirmed) {
      BOOST_TEST(same_bits(unchecked, checked));
      BOOST_CHECK_THROW(check.completed_spectrum(), std::logic_error);
    } else {
      BOOST_TEST(checked.recovered_multiplicities > 0);
      BOOST_TEST(unchecked.recovered_multiplicities == 0);
      BOOST_TEST(same_bits(check.completed_spectrum(), checked));
    }
  }
}

BOOST_AUTO_TEST_CASE(spectrum_bits_do_not_depend_on_the_number_of_threads) {
  // The block solver's Gram-Schmidt passes run over fixed row chunks in parallel, summed in
  // chunk order: one thread and every core give the same bits.
  const Mesh mesh = make_torus(2.0, 0.7, 120, 60);
  set_thread_limit(1);
  const Spectrum one = spectrum_of(mesh, 11);
  set_thread_limit(0);
  const Spectrum all = spectrum_of(mesh, 11);
  BOOST_TEST(one.eigenvalues == all.eigenvalues);
  BOOST_TEST((one.eigenfunctions - all.eigenfunctions).cwiseAbs().maxCoeff() == 0.0);
}
