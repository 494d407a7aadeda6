// Laplace-Beltrami spectrum of a triangle mesh (paper §3.1): the k smallest eigenpairs of the
// generalized problem S f = lambda B f, with S the positive semi-definite cotangent stiffness
// (the paper's L_cot up to sign, so 0 = lambda_1 <= lambda_2 <= ...) and B the consistent
// linear-FEM mass matrix (or its lumped diagonal). Eigenfunctions are B-orthonormal.
#ifndef ISOMATCH_SPECTRUM_H
#define ISOMATCH_SPECTRUM_H

#include <isomatch/descriptor_parameters.h>
#include <isomatch/exceptions.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh.h>
#include <isomatch/parameters.h>

#include <Eigen/Core>

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace isomatch {

/// Eigenpairs of the Laplace-Beltrami operator, ascending.
struct Spectrum {
  /// lambda_1 <= ... <= lambda_m (lambda_1 = 0 up to round-off), m = max(k, number_of_eigenvalues)
  std::vector<double> eigenvalues;
  /// n x k, column i the eigenfunction of eigenvalue i (vertex order of the vertex index map),
  /// B-orthonormal: f_i^T B f_j = delta_ij. Signs are fixed so that each function's entry of
  /// largest magnitude is positive (the solver's sign is arbitrary).
  Eigen::MatrixXd eigenfunctions;
  double area = 0;                  ///< surface area of the mesh
  int solver_iterations = 0;        ///< Lanczos basis fills (restarts + 1), including the multiplicity check
  int recovered_multiplicities = 0; ///< eigenpairs the multiplicity check added
};

/// The sparse eigensolver of laplace_beltrami_spectrum() (meshes above 600 vertices).
enum class Eigensolver {
  block_lanczos,   ///< block Lanczos, four vectors per operator application (the default; faster)
  spectra_lanczos  ///< Spectra's Lanczos, one vector at a time (the cross-check of the tests)
};

/// Settings of laplace_beltrami_spectrum()'s compiled core; the named parameters map onto them.
struct Spectrum_options {
  int number_of_eigenfunctions = descriptor_defaults::number_of_eigenfunctions;  ///< k, including the constant one
  /// Eigenvalues computed: max(k, this), lambda_1 first. Those beyond the k-th come without their
  /// eigenfunctions, which lets the solver stop sooner: an eigenvalue converges in about half the
  /// iterations of its eigenfunction (its error is at most the square of the residual over the
  /// gap to the next eigenvalue; block_lanczos.h), to the same relative tolerance.
  int number_of_eigenvalues = 0;
  bool lumped_mass = descriptor_defaults::lumped_mass;  ///< diagonal (lumped) mass matrix instead of the consistent one
  double tolerance = 1e-10;          ///< relative residual tolerance of the Lanczos iteration
  int max_iterations = 1000;         ///< restart cap; Solver_error beyond it
  /// Block Lanczos where its basis fits (n at least min(3 (k + 2), max(2 (k + 2), k + 26)) + 4 or so); Spectra's
  /// otherwise.
  Eigensolver eigensolver = Eigensolver::block_lanczos;
};

namespace internal {
/// The compiled core: every face-graph overload ends here.
Spectrum laplace_beltrami_spectrum(const Triangle_arrays& mesh, const Spectrum_options& options);

/// The multiplicity check of a spectrum (Sylvester's law of inertia, an LDL^T factorization of
/// S - tau B; see laplace_beltrami_spectrum()), left to a caller that has work to do on the
/// spectrum meanwhile: describe_shape() computes the anchors and the sample set beside it.
class Multiplicity_check {
 public:
  Multiplicity_check();
  ~Multiplicity_check();
  Multiplicity_check(const Multiplicity_check&) = delete;
  Multiplicity_check& operator=(const Multiplicity_check&) = delete;

  /// Whether the spectrum returned with this check missed no eigenvalue: the usual answer, which
  /// frees the matrices the check kept. True at once after a dense solve.
  bool confirms();
  /// The spectrum with the copies of repeated eigenvalues the solve missed, for when confirms()
  /// was false: laplace_beltrami_spectrum(mesh, options), solved again (rare: on the 83 TOSCA
  /// meshes and the synthetic database the count always confirms; exactly symmetric meshes such
  /// as spheres do not).
  Spectrum completed_spectrum();

  struct State;  ///< the solve's matrices and eigenvalues, its mesh and settings (spectrum.cpp)

 private:
  friend Spectrum laplace_beltrami_spectrum(const Triangle_arrays&, const Spectrum_options&, Multiplicity_check&);
  std::unique_ptr<State> m_state;
};

/// laplace_beltrami_spectrum(mesh, options) before its multiplicity check, which `check` then
/// runs: the same spectrum when check.confirms(), otherwise check.completed_spectrum(). `mesh`
/// must outlive the check.
Spectrum laplace_beltrami_spectrum(const Triangle_arrays& mesh, const Spectrum_options& options,
                                   Multiplicity_check& check);
}  // namespace internal

/**
 * \brief Computes the k smallest eigenpairs of the Laplace-Beltrami operator of a triangle mesh.
 *
 * The solver factors S - sigma B once (supernodal sparse Cholesky, AMD ordering) with a small
 * negative shift sigma chosen on the mesh scaled to unit area, so that its behaviour does not
 * depend on the mesh's units, and runs block Lanczos (four vectors at a time, which the triangular solves
 * stream at a quarter of the cost per vector) on the equivalent standard symmetric problem. When
 * Sylvester's law of inertia (an LDL^T factorization of S - tau B) counts more eigenvalues below
 * the k-th than were found, a second, deflated Lanczos search orthogonal to the eigenvectors found
 * recovers the copy of a repeated eigenvalue that the first Krylov subspace missed (a block of four
 * start vectors finds at most four copies of an exactly repeated eigenvalue). Every connected component contributes one zero
 * eigenvalue; a boundary gets natural (Neumann) conditions. Meshes with at most 600 vertices
 * are solved densely.
 *
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces
 * \tparam NamedParameters a sequence of named parameters
 * \param mesh the mesh
 * \param np optional named parameters among:
 *   - `number_of_eigenfunctions` (int, default 5): k, counting the constant eigenfunction
 *     (the paper takes the critical points of eigenfunctions 2..5). At most the number of vertices.
 *   - `number_of_eigenvalues` (int, default 0): eigenvalues computed, max(k, this); those beyond
 *     the k-th come without eigenfunctions, and sooner (Spectrum_options::number_of_eigenvalues).
 *   - `lumped_mass` (bool, default `false`): diagonal (lumped) mass matrix instead of the
 *     consistent one of the paper.
 *   - `eigensolver_tolerance` (double, default 1e-10): relative tolerance of the Ritz pairs.
 *   - `eigensolver_max_iterations` (int, default 1000): Lanczos restart cap.
 *   - `vertex_point_map` (default `get_const_property_map(CGAL::vertex_point, mesh)`).
 *   - `vertex_index_map` (default the mesh's internal vertex index): rows of the eigenfunctions.
 * \return the eigenvalues and eigenfunctions in ascending order of eigenvalue.
 * \throws Parameter_error when k is out of range, Solver_error if the iteration does not
 *         converge, Invalid_mesh_error for non-triangle faces.
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters,
          typename = std::enable_if_t<!std::is_same_v<NamedParameters, Spectrum_options>>>
Spectrum laplace_beltrami_spectrum(const TriangleMesh& mesh,
                                   const NamedParameters& np = parameters::default_values()) {
  using parameters::choose_parameter;
  using parameters::get_parameter;
  Spectrum_options options;
  options.number_of_eigenfunctions =
      choose_parameter(get_parameter(np, internal_np::number_of_eigenfunctions), options.number_of_eigenfunctions);
  options.number_of_eigenvalues =
      choose_parameter(get_parameter(np, internal_np::number_of_eigenvalues), options.number_of_eigenvalues);
  options.lumped_mass = choose_parameter(get_parameter(np, internal_np::lumped_mass), options.lumped_mass);
  options.tolerance = choose_parameter(get_parameter(np, internal_np::eigensolver_tolerance), options.tolerance);
  options.max_iterations =
      choose_parameter(get_parameter(np, internal_np::eigensolver_max_iterations), options.max_iterations);
  return internal::laplace_beltrami_spectrum(internal::to_triangle_arrays(mesh, np), options);
}

/// The same with every setting in one struct (e.g. spectrum_options() of a Descriptor_parameters);
/// `np` gives only `vertex_point_map` and `vertex_index_map`.
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Spectrum laplace_beltrami_spectrum(const TriangleMesh& mesh, const Spectrum_options& options,
                                   const NamedParameters& np = parameters::default_values()) {
  return internal::laplace_beltrami_spectrum(internal::to_triangle_arrays(mesh, np), options);
}

/// Name of the vertex property map of eigenfunction i (1-based, as in the paper) that
/// store_eigenfunctions() creates: "v:isomatch_eigenfunction_<i>".
std::string eigenfunction_map_name(int i);

/**
 * \brief Writes eigenfunction i (1-based, as in the paper: f_1 is the constant) of a spectrum into
 * a vertex property map of the mesh it was computed on, as `put(out, v, f_i(v))`.
 *
 * \tparam TriangleMesh a model of `VertexListGraph`
 * \tparam VertexScalarMap a model of `WritablePropertyMap` with the vertex descriptor as key type
 *         and a floating-point value type
 * \param mesh the mesh the spectrum was computed on
 * \param spectrum the eigenpairs
 * \param i which eigenfunction, 1..k
 * \param out the map written
 * \param np optional `vertex_index_map`: the one the spectrum was computed with (the row of each
 *        vertex; default the mesh's internal vertex index)
 * \throws Parameter_error if i is not in 1..k or the spectrum does not have a row per vertex
 */
template <typename TriangleMesh, typename VertexScalarMap, typename NamedParameters = parameters::Default_named_parameters>
void store_eigenfunction(const TriangleMesh& mesh, const Spectrum& spectrum, int i, VertexScalarMap out,
                         const NamedParameters& np = parameters::default_values()) {
  if (i < 1 || i > spectrum.eigenfunctions.cols())
    throw Parameter_error("store_eigenfunction: eigenfunction " + std::to_string(i) + " asked for, the spectrum has " +
                          std::to_string(spectrum.eigenfunctions.cols()));
  internal::put_per_vertex(
      mesh, static_cast<std::size_t>(spectrum.eigenfunctions.rows()),
      [&](std::size_t row) { return spectrum.eigenfunctions(static_cast<Eigen::Index>(row), i - 1); }, out, np,
      "store_eigenfunction");
}

/// For a Surface_mesh: creates (or overwrites) the double vertex property maps
/// eigenfunction_map_name(i), i = 1..k, fills them with store_eigenfunction() and returns them in
/// that order. \throws Parameter_error as store_eigenfunction()
std::vector<Mesh::Property_map<Mesh::Vertex_index, double>> store_eigenfunctions(Mesh& mesh, const Spectrum& spectrum);

}  // namespace isomatch

#endif  // ISOMATCH_SPECTRUM_H
