// The plain-array view of a triangle mesh that every compiled stage works on.
//
// Public functions are templates over any CGAL face graph (so they accept Surface_mesh,
// Polyhedron_3, OpenMesh, ...) but only copy the mesh into these arrays and call a compiled,
// non-template core in src/. That keeps the heavy algorithms compiled once and keeps CGAL's
// heavy headers out of the public ones.
#ifndef ISOMATCH_INTERNAL_TRIANGLE_ARRAYS_H
#define ISOMATCH_INTERNAL_TRIANGLE_ARRAYS_H

#include <isomatch/exceptions.h>
#include <isomatch/parameters.h>

#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <boost/graph/graph_traits.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace isomatch {
namespace internal {

struct Triangle_arrays {
  /// Vertex positions, indexed 0..n-1 in the order of the mesh's vertex index map.
  std::vector<std::array<double, 3>> points;
  /// Triangles as vertex indices, consistently oriented.
  std::vector<std::array<std::uint32_t, 3>> triangles;

  std::size_t number_of_vertices() const { return points.size(); }
  std::size_t number_of_faces() const { return triangles.size(); }
};

/// Copies a triangulated face graph into arrays, vertex i being the vertex whose index is i in
/// the vertex index map (the `vertex_index_map` named parameter, the mesh's internal one
/// otherwise). Points come from `vertex_point_map`. Throws Invalid_mesh_error on a non-triangle face.
template <typename TriangleMesh, typename NamedParameters>
Triangle_arrays to_triangle_arrays(const TriangleMesh& mesh, const NamedParameters& np) {
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  using vertex_descriptor = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  using halfedge_descriptor = typename boost::graph_traits<TriangleMesh>::halfedge_descriptor;

  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                    get_const_property_map(CGAL::vertex_point, mesh));
  const auto vim = CGAL::get_initialized_vertex_index_map(mesh, np);

  Triangle_arrays arrays;
  arrays.points.resize(num_vertices(mesh));
  for (vertex_descriptor v : vertices(mesh)) {
    const auto& p = get(vpm, v);
    arrays.points[get(vim, v)] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
  }
  arrays.triangles.reserve(num_faces(mesh));
  for (auto f : faces(mesh)) {
    const halfedge_descriptor h = halfedge(f, mesh);
    if (next(next(next(h, mesh), mesh), mesh) != h)
      throw Invalid_mesh_error("mesh: face " + std::to_string(arrays.triangles.size()) +
                               " is not a triangle (triangulate the mesh first)");
    arrays.triangles.push_back({static_cast<std::uint32_t>(get(vim, source(h, mesh))),
                                static_cast<std::uint32_t>(get(vim, target(h, mesh))),
                                static_cast<std::uint32_t>(get(vim, target(next(h, mesh), mesh)))});
  }
  return arrays;
}

/// The writing side of to_triangle_arrays(): put(out, v, value(i)) for every vertex v of `mesh`,
/// i its index in the same vertex index map (`vertex_index_map`, the mesh's internal one
/// otherwise), for results computed on the arrays with `count` rows. Every store_*() function
/// writes through it. Throws Parameter_error naming `what` when the mesh does not have `count`
/// vertices or an index is out of range (results of another mesh, a mesh with removed vertices).
template <typename FaceGraph, typename VertexMap, typename Value_of_index, typename NamedParameters>
void put_per_vertex(const FaceGraph& mesh, std::size_t count, const Value_of_index& value, VertexMap out,
                    const NamedParameters& np, const char* what) {
  if (num_vertices(mesh) != count)
    throw Parameter_error(std::string(what) + ": the mesh has " + std::to_string(num_vertices(mesh)) +
                          " vertices, the results " + std::to_string(count) + " (not computed on this mesh?)");
  const auto vim = CGAL::get_initialized_vertex_index_map(mesh, np);
  for (auto v : vertices(mesh)) {
    const std::size_t i = static_cast<std::size_t>(get(vim, v));
    if (i >= count)
      throw Parameter_error(std::string(what) + ": vertex index " + std::to_string(i) + " out of range (the mesh " +
                            "has removed vertices, or the vertex index map is not 0..n-1)");
    put(out, v, value(i));
  }
}

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_TRIANGLE_ARRAYS_H
