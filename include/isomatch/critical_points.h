// Critical points of a piecewise-linear scalar field on a triangle mesh (paper §3.1) and their
// simplification (paper §3.2). Any per-vertex function can be classified, not only
// Laplace-Beltrami eigenfunctions. See doc/critical_points.md for the rationale and measurements.
#ifndef ISOMATCH_CRITICAL_POINTS_H
#define ISOMATCH_CRITICAL_POINTS_H

#include <isomatch/descriptor_parameters.h>
#include <isomatch/exceptions.h>
#include <isomatch/internal/mesh_topology.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh.h>
#include <isomatch/parameters.h>

#include <boost/property_map/property_map.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace isomatch {

/// Type of a vertex for a field. The values are those stored by store_critical_types().
enum class Critical_type : std::int8_t { regular = 0, minimum = 1, maximum = 2, saddle = 3 };

/// Options of the compiled core; the named parameters of the face-graph front end map onto them.
struct Critical_point_options {
  /// How critical points are simplified (persistence by default).
  Critical_point_simplification critical_point_simplification = descriptor_defaults::critical_point_simplification;
  /// epsilon = epsilon_ratio * max over edges |f(i) - f(j)| (the paper's 0.2). Non-negative.
  double epsilon_ratio = descriptor_defaults::epsilon_ratio;
};

/// The classification of every vertex of a mesh for one field.
struct Critical_points {
  /// Type of each vertex, indexed like the field.
  std::vector<Critical_type> type;
  /// Multiplicity m of each saddle (its mixed link has 2 + 2m vertices on the surface, or on the
  /// doubled surface for a boundary vertex, see classify_critical_points()); 0 for other types.
  std::vector<int> saddle_multiplicity;
  std::size_t minima = 0;  ///< number of minima
  std::size_t maxima = 0;  ///< number of maxima
  /// Saddles counted with multiplicity, as in the Euler relation.
  std::size_t saddles = 0;
  /// The threshold used (0 for `Critical_point_simplification::none`), in units of the field.
  double epsilon = 0;
  /// The simplification that was applied.
  Critical_point_simplification critical_point_simplification = Critical_point_simplification::persistence;

  /// The number of vertices classified.
  std::size_t number_of_vertices() const { return type.size(); }
  /// Vertices of the given type, increasing.
  std::vector<std::uint32_t> vertices_of_type(Critical_type t) const {
    std::vector<std::uint32_t> result;
    for (std::size_t v = 0; v < type.size(); ++v)
      if (type[v] == t) result.push_back(static_cast<std::uint32_t>(v));
    return result;
  }
  /// Minimum vertices, increasing.
  std::vector<std::uint32_t> minimum_vertices() const { return vertices_of_type(Critical_type::minimum); }
  /// Maximum vertices, increasing.
  std::vector<std::uint32_t> maximum_vertices() const { return vertices_of_type(Critical_type::maximum); }
  /// Saddle vertices, each listed once whatever its multiplicity.
  std::vector<std::uint32_t> saddle_vertices() const { return vertices_of_type(Critical_type::saddle); }
};

/**
 * \brief Classifies every vertex of a piecewise-linear field as minimum, maximum, saddle (with
 * multiplicity) or regular, from the values on its ordered link — the compiled core, for callers
 * that classify several fields on one mesh and hold its arrays and links already.
 *
 * <b>Exact rule (§3.1).</b> Every neighbour u of v is above or below v: ties are broken by a
 * symbolic perturbation, f(u) "<" f(v) iff f(u) < f(v) or (f(u) = f(v) and u < v), so every field
 * is "general" and a constant field is classified as the field f(i) = i. Let s be the number of
 * sign changes (above/below) between consecutive vertices of the link cycle. s = 0: minimum (all
 * above) or maximum (all below); s = 2: regular; s = 2 + 2m: saddle of multiplicity m.
 *
 * <b>Boundary rule.</b> The link of a boundary vertex is a path. It is classified as on the
 * doubled surface (the mesh glued to its mirror image along the boundary, the field extended
 * symmetrically), whose link of that vertex is the path followed by its mirror: it has 2s sign
 * changes when the path has s. So, with s counted along the path only: s = 0 minimum or maximum,
 * s = 1 regular, s >= 2 saddle of multiplicity s - 1. The rule is symmetric under f -> -f (so
 * the classification of an eigenfunction does not depend on its arbitrary sign) and makes the
 * Euler relation on the doubled surface checkable on the mesh (see Euler_relation).
 *
 * <b>Simplification</b> with epsilon = epsilon_ratio * max over edges |f(i) - f(j)|:
 * - `none`: the exact rule.
 * - `paper_epsilon`: the literal rule of §3.2. With sign(u) = +1 if f(u) - f(v) > epsilon, -1 if
 *   f(u) - f(v) < -epsilon, 0 otherwise: maximum if no neighbour has +1 (tested first, so a vertex
 *   whose neighbours are all within epsilon is a maximum), else minimum if none has -1, else
 *   saddle of multiplicity m if exactly 2 + 2m consecutive link pairs have signs +1/-1 (the
 *   boundary rule counts the path and doubles), else regular (an odd count, possible only with
 *   neutral neighbours, is not of the form 2 + 2m). At epsilon = 0 it is the exact rule.
 * - `persistence`: the exact rule, then cancellation of extremum-saddle pairs. Pairs are those of
 *   0-dimensional persistence: vertices are swept by increasing (perturbed) value with a
 *   union-find; at a vertex joining several components of the sublevel set, each component but
 *   the one with the oldest minimum dies, pairing its minimum with the vertex (the elder rule);
 *   the sweep of -f pairs maxima likewise. Persistence = |f(saddle) - f(extremum)|. Pairs of
 *   persistence < epsilon are cancelled in increasing order of persistence: the extremum becomes
 *   regular and the saddle loses one multiplicity (regular at 0). On a mesh with boundary a pair
 *   is skipped when one of its vertices is on the boundary and the other is not (cancelling it
 *   would break the relation of Euler_relation, whose boundary vertices count half), or when its
 *   saddle has no multiplicity left (possible only with boundary, where the sweeps of f and -f
 *   can both end pairs at one simple saddle). The result never gains a critical point as epsilon
 *   grows (the cancelled pairs at a larger epsilon include those at a smaller one), equals the
 *   exact rule at epsilon = 0, and keeps Euler_relation::holds(); on a closed mesh a large enough
 *   epsilon leaves one minimum and one maximum per component and 2g saddles.
 *
 * \param mesh the mesh's arrays (only its number of vertices is read)
 * \param links `internal::vertex_links(mesh)`
 * \param f the field, `mesh.number_of_vertices()` finite values indexed like the mesh's vertices
 * \param options simplification and epsilon ratio
 * \return the type of every vertex and the counts
 * \throws Input_error if a value of f is not finite or `links` is not the links of `mesh`;
 *         Parameter_error if `options.epsilon_ratio` is negative or not finite
 */
Critical_points classify_critical_points(const internal::Triangle_arrays& mesh, const internal::Vertex_links& links,
                                         const double* f, const Critical_point_options& options = {});

/**
 * \brief Classifies the critical points of a per-vertex field on a triangle mesh (§3.1, §3.2).
 *
 * Converts the mesh to arrays, builds its vertex links and calls the compiled core
 * classify_critical_points(const internal::Triangle_arrays&, const internal::Vertex_links&,
 * const double*, const Critical_point_options&), whose documentation gives the rules (tie
 * breaking, boundary, simplification).
 *
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces, oriented and manifold
 * \tparam NamedParameters a sequence of named parameters
 * \param mesh the mesh
 * \param f the field, one finite value per vertex, indexed by the vertex index map
 * \param np optional named parameters among:
 *   - `critical_point_simplification` (Critical_point_simplification, default
 *     `Critical_point_simplification::persistence`)
 *   - `epsilon_ratio` (double, default 0.2): epsilon = ratio * max over edges |f(i) - f(j)|,
 *     the paper's choice; at least 0
 *   - `vertex_point_map` (default `get_const_property_map(CGAL::vertex_point, mesh)`)
 *   - `vertex_index_map` (default the mesh's internal vertex index): the index of f of each vertex
 * \return the type of every vertex and the counts
 * \throws Input_error if f does not have one finite value per vertex; Invalid_mesh_error for a
 *         non-triangle face or a non-manifold or inconsistently oriented mesh; Parameter_error for
 *         a negative epsilon ratio
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters,
          typename = std::enable_if_t<!std::is_same_v<NamedParameters, Critical_point_options>>>
Critical_points classify_critical_points(const TriangleMesh& mesh, const std::vector<double>& f,
                                         const NamedParameters& np = parameters::default_values()) {
  using parameters::choose_parameter;
  using parameters::get_parameter;
  Critical_point_options options;
  options.critical_point_simplification =
      choose_parameter(get_parameter(np, internal_np::critical_point_simplification), options.critical_point_simplification);
  options.epsilon_ratio = choose_parameter(get_parameter(np, internal_np::epsilon_ratio), options.epsilon_ratio);
  return classify_critical_points(mesh, f, options, np);
}

/// The same with the settings in one struct (e.g. critical_point_options() of a
/// Descriptor_parameters); `np` gives only `vertex_point_map` and `vertex_index_map`.
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Critical_points classify_critical_points(const TriangleMesh& mesh, const std::vector<double>& f,
                                         const Critical_point_options& options,
                                         const NamedParameters& np = parameters::default_values()) {
  const internal::Triangle_arrays arrays = internal::to_triangle_arrays(mesh, np);
  if (f.size() != arrays.number_of_vertices())
    throw Input_error("critical points: the field has " + std::to_string(f.size()) + " values but the mesh has " +
                      std::to_string(arrays.number_of_vertices()) + " vertices");
  const internal::Vertex_links links = internal::vertex_links(arrays);
  return classify_critical_points(arrays, links, f.data(), options);
}

namespace internal {
/// A readable vertex property map read into a vector indexed by the vertex index map (the field
/// argument of classify_critical_points()), so that both forms run the same code.
template <typename TriangleMesh, typename VertexScalarMap, typename NamedParameters>
std::vector<double> field_of_map(const TriangleMesh& mesh, const VertexScalarMap& field, const NamedParameters& np) {
  std::vector<double> f(num_vertices(mesh), std::numeric_limits<double>::quiet_NaN());
  const auto vim = CGAL::get_initialized_vertex_index_map(mesh, np);
  for (auto v : vertices(mesh)) {
    const std::size_t i = static_cast<std::size_t>(get(vim, v));
    if (i >= f.size())
      throw Parameter_error("critical points: vertex index " + std::to_string(i) + " out of range (the mesh has " +
                            "removed vertices, or the vertex index map is not 0..n-1)");
    f[i] = static_cast<double>(get(field, v));
  }
  return f;
}

/// Whether a (mesh, field) pair is a face graph and a vertex property map, not a vector of values
/// or the compiled core's (arrays, links).
template <typename TriangleMesh, typename Field>
constexpr bool is_field_map = !std::is_convertible_v<Field, const std::vector<double>&> &&
                              !std::is_same_v<TriangleMesh, Triangle_arrays>;
}  // namespace internal

/// The same with the field as a readable vertex property map of double (or any arithmetic value),
/// e.g. the map `eigenfunction_map_name(3)` that store_eigenfunctions() created, read through the
/// vertex index map of `np`; `np` as for the vector form.
template <typename TriangleMesh, typename VertexScalarMap, typename NamedParameters = parameters::Default_named_parameters,
          typename = std::enable_if_t<internal::is_field_map<TriangleMesh, VertexScalarMap> &&
                                      !std::is_same_v<NamedParameters, Critical_point_options>>>
Critical_points classify_critical_points(const TriangleMesh& mesh, const VertexScalarMap& field,
                                         const NamedParameters& np = parameters::default_values()) {
  return classify_critical_points(mesh, internal::field_of_map(mesh, field, np), np);
}

/// The field as a readable vertex property map, the settings in one struct.
template <typename TriangleMesh, typename VertexScalarMap, typename NamedParameters = parameters::Default_named_parameters,
          typename = std::enable_if_t<internal::is_field_map<TriangleMesh, VertexScalarMap>>>
Critical_points classify_critical_points(const TriangleMesh& mesh, const VertexScalarMap& field,
                                         const Critical_point_options& options,
                                         const NamedParameters& np = parameters::default_values()) {
  return classify_critical_points(mesh, internal::field_of_map(mesh, field, np), options, np);
}

/// Both sides of the Euler relation (3) of the paper for one classification.
///
/// On a closed surface, minima - saddles + maxima = chi = 2 - 2g (saddles with multiplicity).
/// With the boundary rule of classify_critical_points() the relation holds on the doubled
/// surface, whose Euler characteristic is 2 chi and on which every interior vertex appears twice
/// and every boundary vertex once: 2 * interior_sum + boundary_sum = 2 chi. On a closed mesh this
/// is the paper's relation; on a disk (chi = 1) with no interior critical point it reads
/// boundary_sum = 2.
struct Euler_relation {
  long interior_sum = 0;          ///< minima - saddles + maxima over the interior vertices
  long boundary_sum = 0;          ///< minima - saddles + maxima over the boundary vertices
  long euler_characteristic = 0;  ///< chi = V - E + F of the mesh (2 - 2g - b per component)
  /// The paper's left-hand side, minima - saddles + maxima over all vertices.
  long critical_sum() const { return interior_sum + boundary_sum; }
  /// Whether the relation holds (on the doubled surface when there is a boundary).
  bool holds() const { return 2 * interior_sum + boundary_sum == 2 * euler_characteristic; }
};

/// \brief Evaluates the Euler relation of a classification on the mesh it was computed on.
/// \param mesh, links the arrays and links passed to classify_critical_points()
/// \param critical the classification
/// \throws Input_error if `critical` or `links` does not match the mesh's number of vertices
Euler_relation euler_relation(const internal::Triangle_arrays& mesh, const internal::Vertex_links& links,
                              const Critical_points& critical);

/**
 * \brief Evaluates the Euler relation of a classification on a face graph.
 * \tparam TriangleMesh a model of `FaceListGraph` with triangle faces, oriented and manifold
 * \param mesh the mesh the classification was computed on
 * \param critical the classification
 * \param np optional `vertex_index_map` (default the mesh's internal vertex index), as passed to
 *        classify_critical_points()
 */
template <typename TriangleMesh, typename NamedParameters = parameters::Default_named_parameters>
Euler_relation euler_relation(const TriangleMesh& mesh, const Critical_points& critical,
                              const NamedParameters& np = parameters::default_values()) {
  const internal::Triangle_arrays arrays = internal::to_triangle_arrays(mesh, np);
  return euler_relation(arrays, internal::vertex_links(arrays), critical);
}

/// Name of the vertex property map that store_critical_types() writes: "v:isomatch_critical_type"
/// for a single field (`field_index` < 0) and "v:isomatch_critical_type_<k>" for field k >= 0.
/// The pipeline passes the paper's 1-based eigenfunction index k (f_1 is the constant), the
/// numbering of "v:isomatch_eigenfunction_<k>" written by store_eigenfunctions().
std::string critical_type_map_name(int field_index = -1);

/**
 * \brief Writes the type of every vertex of a classification into a vertex property map of the
 * mesh it was computed on, as `put(out, v, t)` with t the Critical_type value (0 regular,
 * 1 minimum, 2 maximum, 3 saddle) converted to the map's value type.
 *
 * \tparam TriangleMesh a model of `VertexListGraph`
 * \tparam VertexTypeMap a model of `WritablePropertyMap` with the vertex descriptor as key type and
 *         an integer (or Critical_type) value type
 * \param mesh the mesh the classification was computed on
 * \param critical the classification
 * \param out the map written
 * \param np optional `vertex_index_map`: the one the classification was computed with
 * \throws Parameter_error if the classification does not have a type per vertex
 */
template <typename TriangleMesh, typename VertexTypeMap, typename NamedParameters = parameters::Default_named_parameters>
void store_critical_types(const TriangleMesh& mesh, const Critical_points& critical, VertexTypeMap out,
                          const NamedParameters& np = parameters::default_values()) {
  using Value = typename boost::property_traits<VertexTypeMap>::value_type;
  internal::put_per_vertex(
      mesh, critical.number_of_vertices(), [&](std::size_t i) { return static_cast<Value>(critical.type[i]); }, out,
      np, "store_critical_types");
}

/// For a Surface_mesh: creates (or overwrites) the std::int8_t vertex property map
/// critical_type_map_name(field_index), fills it with store_critical_types() and returns it.
/// \throws Parameter_error if the mesh has removed vertices or a different number of vertices
Mesh::Property_map<Mesh::Vertex_index, std::int8_t> store_critical_types(Mesh& mesh, const Critical_points& critical,
                                                                         int field_index = -1);

}  // namespace isomatch

#endif  // ISOMATCH_CRITICAL_POINTS_H
