// libFuzzer target for the mesh readers: the input is a mesh file, read through read_mesh()
// (parsing, validation and building the Surface_mesh). One executable per format, compiled
// with ISOMATCH_FUZZ_EXTENSION set to ".off", ".ply", ".obj" or ".stl"; without it the input is
// a compressed OFF file, named .off.xz when it starts with the xz magic byte and .off.gz
// otherwise (the reader checks the magic bytes against the name).
//
// Beyond "no crash, only isomatch::Error", a mesh that read_mesh() accepts must satisfy what
// mesh_io.h promises: a valid halfedge structure of triangles, manifold, no isolated vertex,
// finite coordinates, no zero-area face, connected unless all components are asked for.
#include "fuzz_support.h"

#include <isomatch/mesh_io.h>

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace {

using isomatch::Mesh;
using isomatch::Mesh_report;

/// `mesh` is not const only for the component property map.
void check_mesh(Mesh& mesh, const Mesh_report& report, std::size_t expected_components) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  ISOMATCH_FUZZ_CHECK(mesh.number_of_faces() > 0, "an accepted mesh has faces");
  ISOMATCH_FUZZ_CHECK(CGAL::is_valid_polygon_mesh(mesh), "valid halfedge structure");
  ISOMATCH_FUZZ_CHECK(CGAL::is_triangle_mesh(mesh), "triangles only");
  ISOMATCH_FUZZ_CHECK(mesh.number_of_vertices() <= report.input_vertices + report.split_non_manifold_vertices,
                      "validation adds no vertex but the copies that split non-manifold ones");
  for (Mesh::Vertex_index v : mesh.vertices()) {
    ISOMATCH_FUZZ_CHECK(!mesh.is_isolated(v), "no isolated vertex");
    ISOMATCH_FUZZ_CHECK(!PMP::is_non_manifold_vertex(v, mesh), "manifold vertex");
    const auto& p = mesh.point(v);
    ISOMATCH_FUZZ_CHECK(std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()), "finite coordinates");
  }
  for (Mesh::Face_index f : mesh.faces()) {
    const auto h = mesh.halfedge(f);
    const auto& a = mesh.point(mesh.source(h));
    const auto& b = mesh.point(mesh.target(h));
    const auto& c = mesh.point(mesh.target(mesh.next(h)));
    const double u[3] = {b.x() - a.x(), b.y() - a.y(), b.z() - a.z()};
    const double w[3] = {c.x() - a.x(), c.y() - a.y(), c.z() - a.z()};
    const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    ISOMATCH_FUZZ_CHECK(n[0] != 0 || n[1] != 0 || n[2] != 0, "no zero-area face");
  }
  auto component = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:fuzz_component", 0).first;
  const std::size_t components = PMP::connected_components(mesh, component);
  ISOMATCH_FUZZ_CHECK(components == expected_components,
                      std::to_string(components) + " components, expected " + std::to_string(expected_components));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
#ifdef ISOMATCH_FUZZ_EXTENSION
  const std::string path = isomatch::fuzz::input_path(ISOMATCH_FUZZ_EXTENSION);
#else
  const std::string path = isomatch::fuzz::input_path(size > 0 && data[0] == 0xFD ? ".off.xz" : ".off.gz");
#endif
  isomatch::fuzz::write_input(path, data, size);
  Mesh mesh;
  Mesh_report report;
  if (!isomatch::fuzz::reader_accepts("read_mesh", [&] { mesh = isomatch::read_mesh(path, &report); })) return 0;
  check_mesh(mesh, report, 1);
  // Several components: the other branch of validation keeps them all, and must agree on how
  // many. It may reject the file: a non-manifold vertex in a dropped component only shows then.
  if (report.components > 1) {
    Mesh_report all_report;
    if (isomatch::fuzz::reader_accepts("read_mesh(keep_all_components)", [&] {
          mesh = isomatch::read_mesh(path, &all_report, isomatch::parameters::keep_all_components(true));
        })) {
      ISOMATCH_FUZZ_CHECK(all_report.components == report.components, "same component count");
      check_mesh(mesh, all_report, report.components);
    }
  }
  return 0;
}
