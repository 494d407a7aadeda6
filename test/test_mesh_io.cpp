#define BOOST_TEST_MODULE mesh_io
#include <boost/test/unit_test.hpp>

#include <isomatch/internal/mesh_readers.h>
#include <isomatch/internal/mesh_topology.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh_io.h>
#include <isomatch/shape_generators.h>
#include <isomatch/threads.h>

#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/boost/graph/helpers.h>

#include <boost/iostreams/filter/gzip.hpp>
#include <boost/iostreams/filter/lzma.hpp>
#include <boost/iostreams/filtering_stream.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <unistd.h>
#include <vector>

#include "test_support.h"

using namespace isomatch;
using namespace isomatch::test_support;
namespace fs = std::filesystem;

namespace {

enum class Codec { xz, gzip };

std::string compress(const std::string& content, Codec codec) {
  std::ostringstream out(std::ios::binary);
  {
    boost::iostreams::filtering_ostream filter;
    if (codec == Codec::xz) filter.push(boost::iostreams::lzma_compressor());
    else filter.push(boost::iostreams::gzip_compressor());
    filter.push(out);
    filter.write(content.data(), static_cast<std::streamsize>(content.size()));
  }  // the filter flushes its last block when it is destroyed
  return out.str();
}

/// Little-endian bytes of a value, for binary PLY and STL files.
template <typename T>
void append_binary(std::string& out, T value) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  // The test machine is little-endian (x86-64); a big-endian one would need a byte swap here.
  out.append(reinterpret_cast<const char*>(bytes), sizeof(T));
}

/// ASCII OFF text of a mesh, coordinates with 17 significant digits (exact round trip).
std::string off_text(const std::vector<std::array<double, 3>>& points, const std::vector<std::vector<std::size_t>>& faces) {
  std::ostringstream s;
  s.precision(17);
  s << "OFF\n" << points.size() << " " << faces.size() << " 0\n";
  for (const auto& p : points) s << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (const auto& f : faces) {
    s << f.size();
    for (std::size_t i : f) s << " " << i;
    s << "\n";
  }
  return s.str();
}

std::string off_text(const Mesh& mesh) {
  std::vector<std::array<double, 3>> points;
  for (auto v : mesh.vertices()) points.push_back({mesh.point(v).x(), mesh.point(v).y(), mesh.point(v).z()});
  std::vector<std::vector<std::size_t>> faces;
  for (auto f : mesh.faces()) {
    std::vector<std::size_t> face;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) face.push_back(static_cast<std::size_t>(v));
    faces.push_back(face);
  }
  return off_text(points, faces);
}

/// Cycles of border halfedges, counted on the halfedge structure itself (not through
/// mesh_topology), so that the two checks are independent.
std::size_t border_cycles(const Mesh& mesh) {
  std::set<Mesh::Halfedge_index> seen;
  std::size_t cycles = 0;
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_border(h) || seen.count(h)) continue;
    ++cycles;
    auto g = h;
    do {
      seen.insert(g);
      g = mesh.next(g);
    } while (g != h && seen.size() <= mesh.number_of_halfedges());
  }
  return cycles;
}

internal::Mesh_topology topology_of(const Mesh& mesh) {
  return internal::mesh_topology(internal::to_triangle_arrays(mesh, parameters::default_values()));
}

double area_of(const Mesh& mesh) { return CGAL::Polygon_mesh_processing::area(mesh); }

/// Every face of a halfedge mesh traverses each of its edges opposite to the face across it;
/// checked here on the vertex triples, independently of the halfedge structure.
bool consistently_oriented(const Mesh& mesh) {
  std::set<std::pair<std::size_t, std::size_t>> directed;
  for (auto f : mesh.faces())
    for (auto h : CGAL::halfedges_around_face(mesh.halfedge(f), mesh))
      if (!directed.insert({static_cast<std::size_t>(mesh.source(h)), static_cast<std::size_t>(mesh.target(h))}).second)
        return false;  // the same directed edge in two faces: a flip
  return true;
}

/// Reads a file that must be accepted, and checks the structure every accepted mesh has.
Mesh read_valid(const std::string& path, Mesh_report* report = nullptr, bool keep_all = false) {
  Mesh mesh = read_mesh(path, report, parameters::keep_all_components(keep_all));
  BOOST_TEST(mesh.is_valid(false));
  BOOST_TEST(!mesh.has_garbage());
  BOOST_TEST(CGAL::is_triangle_mesh(mesh));
  BOOST_TEST(consistently_oriented(mesh));
  BOOST_TEST(border_cycles(mesh) == topology_of(mesh).boundary_loops);
  if (report) BOOST_TEST(report->source == path);
  return mesh;
}

/// read_mesh (with `strict` or not) must throw exactly `Expected` (Invalid_mesh_error for a mesh
/// that was read but is unusable, Input_error but not Invalid_mesh_error for a file that could
/// not be read), with a message that names the file and contains `problem`.
template <typename Expected>
void expect_error(const std::string& path, const std::string& problem, bool strict = false) {
  try {
    read_mesh(path, nullptr, parameters::strict(strict));
    BOOST_ERROR(path << ": read_mesh accepted the file, expected an error about '" << problem << "'");
  } catch (const Input_error& e) {
    const std::string message = e.what();
    BOOST_TEST_MESSAGE(message);
    const bool is_mesh_error = dynamic_cast<const Invalid_mesh_error*>(&e) != nullptr;
    BOOST_TEST(is_mesh_error == (std::is_same<Expected, Invalid_mesh_error>::value), "wrong error type: " << message);
    BOOST_TEST(message.find(path) != std::string::npos, "the message does not name the file: " << message);
    BOOST_TEST(message.find(problem) != std::string::npos, "the message does not say '" << problem << "': " << message);
  }
}

// Unit square in z = 0 split into two triangles, counter-clockwise seen from +z.
const std::string square_off = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";

/// Regular tetrahedron-like closed mesh with outward faces.
const std::vector<std::array<double, 3>> tetrahedron_points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<std::vector<std::size_t>> tetrahedron_faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

/// An nx x ny grid of unit quads in z = 0, vertex (i, j) = j (nx+1) + i, quads counter-clockwise.
std::vector<std::array<double, 3>> grid_points(int nx, int ny) {
  std::vector<std::array<double, 3>> points;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) points.push_back({double(i), double(j), 0.0});
  return points;
}
std::vector<std::size_t> grid_quad(int nx, int i, int j) {
  const std::size_t a = static_cast<std::size_t>(j * (nx + 1) + i);
  return {a, a + 1, a + static_cast<std::size_t>(nx) + 2, a + static_cast<std::size_t>(nx) + 1};
}
std::vector<std::vector<std::size_t>> grid_triangles(int nx, int ny) {
  std::vector<std::vector<std::size_t>> faces;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto q = grid_quad(nx, i, j);
      faces.push_back({q[0], q[1], q[2]});
      faces.push_back({q[0], q[2], q[3]});
    }
  return faces;
}

}  // namespace

// ------------------------------------------------------------------------------------------
// File formats
// ------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(off_with_comments_and_single_triangle) {
  Temporary_folder folder("mesh_io");
  const std::string path = folder.file("triangle.off");
  write_bytes(path, "# a comment before the header\nOFF # after the header\n# between\n3 1 3\n"
                    "0 0 0 # first vertex\n1 0 0\n\n# blank line above\n0 1 0\n3 0 1 2 # the face\n# trailing\n");
  Mesh_report report;
  const Mesh mesh = read_valid(path, &report);
  BOOST_TEST(mesh.number_of_vertices() == 3u);
  BOOST_TEST(mesh.number_of_faces() == 1u);
  BOOST_TEST(report.input_vertices == 3u);
  BOOST_TEST(report.input_faces == 1u);
  BOOST_TEST(report.changes.empty());
  BOOST_TEST(report.components == 1u);
  BOOST_TEST(border_cycles(mesh) == 1u);
  BOOST_TEST(topology_of(mesh).boundary_loops == 1u);
  BOOST_TEST(!CGAL::is_closed(mesh));
  BOOST_TEST(std::abs(area_of(mesh) - 0.5) < 1e-15);
}

BOOST_AUTO_TEST_CASE(off_variants_noff_coff_stoff) {
  Temporary_folder folder("mesh_io");
  // Each variant holds the unit square; its extra per-vertex values must be skipped, not read as
  // coordinates of the next vertex.
  const std::vector<std::pair<std::string, std::string>> files = {
      {"noff.off", "NOFF\n4 2 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n3 0 2 3\n"},
      {"coff3.off", "COFF\n4 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n3 0 1 2\n3 0 2 3\n"},
      {"coff4.off", "COFF\n4 2 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 0.5\n1 1 0 0 0 1 1\n0 1 0 .2 .2 .2 1\n"
                    "3 0 1 2 255 0 0\n3 0 2 3 0 255 0 255\n"},
      {"cnoff.off", "CNOFF\n4 2 0\n0 0 0 0 0 1 1 1 1\n1 0 0 0 0 1 1 1 1\n1 1 0 0 0 1 1 1 1\n0 1 0 0 0 1 1 1 1\n"
                    "3 0 1 2\n3 0 2 3\n"},
      {"stoff.off", "STOFF\n4 2 0\n0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n3 0 1 2\n3 0 2 3\n"},
      {"counts_on_header_line.off", "OFF 4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"},
      {"no_edge_count.off", "OFF\n4 2\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"},
      {"vertices_across_lines.off", "OFF\n4 2 0\n0 0\n0 1 0 0 1\n1 0 0 1 0\n3 0 1 2\n3 0 2 3\n"},
      {"UPPER_CASE.OFF", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n"},
      {"crlf.off", "OFF\r\n4 2 0\r\n0 0 0\r\n1 0 0\r\n1 1 0\r\n0 1 0\r\n3 0 1 2\r\n3 0 2 3\r\n"},
  };
  for (const auto& [name, content] : files) {
    BOOST_TEST_CONTEXT(name) {
      write_bytes(folder.file(name), content);
      Mesh_report report;
      const Mesh mesh = read_valid(folder.file(name), &report);
      BOOST_TEST(mesh.number_of_vertices() == 4u);
      BOOST_TEST(mesh.number_of_faces() == 2u);
      BOOST_TEST(report.changes.empty());
      BOOST_TEST(std::abs(area_of(mesh) - 1.0) < 1e-15);
      for (auto v : mesh.vertices()) BOOST_TEST(mesh.point(v).z() == 0.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(ply_ascii_and_binary_little_endian) {
  Temporary_folder folder("mesh_io");
  const std::string ascii =
      "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
  std::string binary =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
      "property double z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : std::vector<std::array<double, 3>>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}})
    for (double c : p) append_binary(binary, c);
  for (const auto& f : std::vector<std::array<std::int32_t, 3>>{{0, 1, 2}, {0, 2, 3}}) {
    append_binary(binary, std::uint8_t(3));
    for (std::int32_t i : f) append_binary(binary, i);
  }
  for (const auto& [name, content] : {std::pair{std::string("ascii.ply"), ascii}, std::pair{std::string("binary.ply"), binary}}) {
    BOOST_TEST_CONTEXT(name) {
      write_bytes(folder.file(name), content);
      Mesh_report report;
      const Mesh mesh = read_valid(folder.file(name), &report);
      BOOST_TEST(mesh.number_of_vertices() == 4u);
      BOOST_TEST(mesh.number_of_faces() == 2u);
      BOOST_TEST(report.changes.empty());
      BOOST_TEST(std::abs(area_of(mesh) - 1.0) < 1e-15);
    }
  }
  // A binary body cut short.
  write_bytes(folder.file("truncated.ply"), binary.substr(0, binary.size() - 7));
  expect_error<Input_error>(folder.file("truncated.ply"), "malformed or truncated");
  // A face index beyond the vertices.
  write_bytes(folder.file("bad_index.ply"),
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  expect_error<Input_error>(folder.file("bad_index.ply"), "vertex 7");
  // A header promising four billion vertices over a few bytes: must fail at the end of the data,
  // not try to allocate them.
  write_bytes(folder.file("huge.ply"),
              "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
              "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n");
  expect_error<Input_error>(folder.file("huge.ply"), "malformed or truncated");
}

BOOST_AUTO_TEST_CASE(obj_with_polygons_is_triangulated_and_reported) {
  Temporary_folder folder("mesh_io");
  const std::string path = folder.file("mixed.obj");
  // A 2x1 strip: one quad (with texture/normal indices) and, beside it, a square split into two
  // triangles, one of them given with a relative (negative) index.
  write_bytes(path,
              "# OBJ test\no strip\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nvt 0 0\nvn 0 0 1\n"
              "f 1/1/1 2/1/1 3/1/1 4/1/1\nf 2 5 6\nf 2 6 -4\n");
  Mesh_report report;
  const Mesh mesh = read_valid(path, &report);
  BOOST_TEST(report.input_vertices == 6u);
  BOOST_TEST(report.input_faces == 3u);
  BOOST_TEST(report.triangulated_polygons == 1u);
  BOOST_TEST(report.changes.size() == 1u);
  BOOST_TEST(mesh.number_of_vertices() == 6u);
  BOOST_TEST(mesh.number_of_faces() == 4u);
  BOOST_TEST(std::abs(area_of(mesh) - 2.0) < 1e-15);
  BOOST_TEST(border_cycles(mesh) == 1u);

  write_bytes(folder.file("bad_index.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expect_error<Input_error>(folder.file("bad_index.obj"), folder.file("bad_index.obj") + ":");
  write_bytes(folder.file("zero_index.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  expect_error<Input_error>(folder.file("zero_index.obj"), "vertex 3 of 3");
  write_bytes(folder.file("garbage.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nthis is not obj\nf 1 2 3\n");
  expect_error<Input_error>(folder.file("garbage.obj"), "malformed");
}

BOOST_AUTO_TEST_CASE(stl_ascii_and_binary_merge_repeated_points) {
  Temporary_folder folder("mesh_io");
  // A tetrahedron: 4 facets, 12 corners in the file, 4 distinct points.
  std::ostringstream ascii;
  ascii << "solid tetra\n";
  std::string binary(80, ' ');
  binary.replace(0, 12, "binary tetra");
  append_binary(binary, std::uint32_t(tetrahedron_faces.size()));
  for (const auto& f : tetrahedron_faces) {
    ascii << "facet normal 0 0 0\n outer loop\n";
    for (int c = 0; c < 3; ++c) append_binary(binary, 0.0f);
    for (std::size_t i : f) {
      const auto& p = tetrahedron_points[i];
      ascii << "  vertex " << p[0] << " " << p[1] << " " << p[2] << "\n";
      for (double x : p) append_binary(binary, static_cast<float>(x));
    }
    ascii << " endloop\nendfacet\n";
    append_binary(binary, std::uint16_t(0));
  }
  ascii << "endsolid tetra\n";
  // Many exporters start binary files with "solid" too.
  std::string solid_binary = binary;
  solid_binary.replace(0, 12, "solid binary");
  for (const auto& [name, content] : {std::pair{std::string("ascii.stl"), ascii.str()}, std::pair{std::string("binary.stl"), binary},
                                      std::pair{std::string("solid_binary.stl"), solid_binary}}) {
    BOOST_TEST_CONTEXT(name) {
      write_bytes(folder.file(name), content);
      Mesh_report report;
      const Mesh mesh = read_valid(folder.file(name), &report);
      // CGAL's STL reader merges the repeated corners itself: the soup has 4 points already, and
      // the merge is not reported (every STL file would report it).
      BOOST_TEST(report.input_vertices == 4u);
      BOOST_TEST(report.input_faces == 4u);
      BOOST_TEST(report.changes.empty());
      BOOST_TEST(mesh.number_of_vertices() == 4u);
      BOOST_TEST(mesh.number_of_faces() == 4u);
      BOOST_TEST(CGAL::is_closed(mesh));
      BOOST_TEST(border_cycles(mesh) == 0u);
      BOOST_TEST(topology_of(mesh).genus == 0);
      BOOST_TEST(std::abs(CGAL::Polygon_mesh_processing::volume(mesh) - 1.0 / 6.0) < 1e-7);
    }
  }
  // Binary facets cut short.
  write_bytes(folder.file("truncated_binary.stl"), binary.substr(0, 84 + 50 * 2 + 20));
  expect_error<Input_error>(folder.file("truncated_binary.stl"), "truncated");
  // An ASCII file cut inside its second facet.
  const std::string text = ascii.str();
  write_bytes(folder.file("truncated_ascii.stl"), text.substr(0, text.find("endfacet") + 20));
  expect_error<Input_error>(folder.file("truncated_ascii.stl"), "truncated");
  // ... also when what is left is shorter than a binary header (80 bytes).
  write_bytes(folder.file("short_ascii.stl"), "solid t\nfacet\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n");
  expect_error<Input_error>(folder.file("short_ascii.stl"), "truncated");
}

BOOST_AUTO_TEST_CASE(compressed_copies_read_like_the_original) {
  Temporary_folder folder("mesh_io");
  const Mesh sphere = make_icosphere(2);
  const std::string text = off_text(sphere);
  const std::vector<std::pair<std::string, std::string>> files = {
      {"sphere.off", text},
      {"sphere.off.xz", compress(text, Codec::xz)},
      {"sphere.off.gz", compress(text, Codec::gzip)},
      // Compression is recognized by its magic bytes, not by the name.
      {"sphere_mislabelled.off", compress(text, Codec::gzip)},
  };
  for (const auto& [name, content] : files) {
    BOOST_TEST_CONTEXT(name) {
      write_bytes(folder.file(name), content);
      const Mesh mesh = read_valid(folder.file(name));
      BOOST_TEST(mesh.number_of_vertices() == sphere.number_of_vertices());
      BOOST_TEST(mesh.number_of_faces() == sphere.number_of_faces());
      BOOST_TEST(CGAL::is_closed(mesh));
      bool same_points = true;
      for (auto v : mesh.vertices()) same_points = same_points && mesh.point(v) == sphere.point(v);
      BOOST_TEST(same_points);
    }
  }
  // A compressed PLY as well.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  write_bytes(folder.file("triangle.ply.xz"), compress(ply, Codec::xz));
  BOOST_TEST(read_valid(folder.file("triangle.ply.xz")).number_of_faces() == 1u);
}

BOOST_AUTO_TEST_CASE(an_xz_file_parsed_while_it_is_decompressed_reads_as_the_whole_file) {
  // A sphere of 10,242 vertices in free-form OFF, some 700 kB, so that the decompression
  // publishes it in many chunks: comments longer than a chunk, a vertex's coordinates spread
  // over lines, runs of blank space, a face whose corners span lines.
  const Mesh sphere = make_icosphere(5);
  std::ostringstream text;
  text.precision(17);
  text << "# a comment before the header\nOFF\n" << sphere.number_of_vertices() << " " << sphere.number_of_faces()
       << " 0\n";
  std::size_t i = 0;
  for (auto v : sphere.vertices()) {
    const auto& p = sphere.point(v);
    if (i % 997 == 0) text << "# " << std::string(70000, 'x') << "\n";  // longer than a 64 kB chunk
    if (i % 3 == 0) text << p.x() << "\n" << p.y() << "\n\n" << p.z() << "\n";
    else text << p.x() << " \t " << p.y() << " " << p.z() << "   \n";
    ++i;
  }
  i = 0;
  for (auto f : sphere.faces()) {
    text << "3";
    for (auto v : CGAL::vertices_around_face(sphere.halfedge(f), sphere)) text << (i % 5 == 0 ? "\n" : " ") << static_cast<std::size_t>(v);
    text << (i % 7 == 0 ? " # a face comment\n" : "\n");
    ++i;
  }
  Temporary_folder folder("mesh_io");
  const std::string path = folder.file("sphere.off.xz");
  write_bytes(path, compress(text.str(), Codec::xz));
  std::string raw = internal::read_raw_file(path);
  const auto stream = internal::Streamed_content::start(path, raw);
  if (all_cores() < 2) {
    BOOST_TEST(!stream.get());  // one thread: the file is decompressed, then parsed
    BOOST_TEST_MESSAGE("one core only: the streamed reading is not used");
    return;
  }
  BOOST_TEST_REQUIRE(stream.get() != nullptr);
  BOOST_TEST(stream->size() == text.str().size());
  const Polygon_soup streamed = internal::read_off(path, *stream);
  const Polygon_soup whole = internal::read_off(path, text.str());
  BOOST_TEST(streamed.points.size() == sphere.number_of_vertices());
  BOOST_TEST((streamed.points == whole.points));
  BOOST_TEST((streamed.polygons == whole.polygons));
  BOOST_TEST(std::memcmp(stream->data(), text.str().data(), text.str().size()) == 0);
  // A content of exactly three 64 kB chunks: the call that fills the last one can stop before
  // the stream's checks, which are then read with no room left.
  std::string exact = off_text(make_icosphere(3));
  BOOST_TEST_REQUIRE(exact.size() + 3 < 3u * 65536u);
  exact += "# " + std::string(3 * 65536 - exact.size() - 3, 'x') + "\n";
  const std::string exact_path = folder.file("exact.off.xz");
  write_bytes(exact_path, compress(exact, Codec::xz));
  std::string exact_raw = internal::read_raw_file(exact_path);
  const auto exact_stream = internal::Streamed_content::start(exact_path, exact_raw);
  BOOST_TEST_REQUIRE(exact_stream.get() != nullptr);
  BOOST_TEST(exact_stream->size() == 3u * 65536u);
  BOOST_TEST((internal::read_off(exact_path, *exact_stream).polygons == internal::read_off(exact_path, exact).polygons));
  // A syntax error far into the file: the same message as the whole file's reading.
  std::string broken = text.str();
  broken[broken.rfind("\n3") + 1] = 'x';  // the start of a line, not in a comment
  const std::string broken_path = folder.file("broken.off.xz");
  write_bytes(broken_path, compress(broken, Codec::xz));
  std::string message_streamed, message_whole;
  try {
    read_polygon_soup(broken_path);
  } catch (const Input_error& e) {
    message_streamed = e.what();
  }
  try {
    internal::read_off(broken_path, broken);
  } catch (const Input_error& e) {
    message_whole = e.what();
  }
  BOOST_TEST(!message_whole.empty());
  BOOST_TEST(message_streamed == message_whole);
  // A syntax error in a file whose data decompresses but whose check (CRC64, the 8 bytes before
  // the index) is wrong: the stream is corrupted, as the whole file's reading says.
  std::string packed = compress("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 x\n", Codec::xz);
  const std::size_t backward_size = 4 * (1 + std::size_t(static_cast<unsigned char>(packed[packed.size() - 8])) +
                                         256 * std::size_t(static_cast<unsigned char>(packed[packed.size() - 7])));
  packed[packed.size() - 12 - backward_size - 1] ^= 0x01;  // the last byte of the check
  const std::string bad_check = folder.file("bad_check.off.xz");
  write_bytes(bad_check, packed);
  expect_error<Input_error>(bad_check, "corrupted or truncated xz");
}

BOOST_AUTO_TEST_CASE(truncated_and_corrupted_compressed_files) {
  Temporary_folder folder("mesh_io");
  const std::string text = off_text(make_icosphere(2));
  for (Codec codec : {Codec::xz, Codec::gzip}) {
    const std::string packed = compress(text, codec);
    const std::string suffix = codec == Codec::xz ? ".off.xz" : ".off.gz";
    const std::string kind = codec == Codec::xz ? "xz" : "gzip";
    BOOST_TEST_CONTEXT(kind) {
      write_bytes(folder.file("truncated" + suffix), packed.substr(0, packed.size() / 2));
      expect_error<Input_error>(folder.file("truncated" + suffix), "corrupted or truncated " + kind);
      // Cut just before the end: only the stream's trailer (its checksum) is missing.
      write_bytes(folder.file("no_trailer" + suffix), packed.substr(0, packed.size() - 4));
      expect_error<Input_error>(folder.file("no_trailer" + suffix), "corrupted or truncated " + kind);
      std::string flipped = packed;
      flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5A);
      write_bytes(folder.file("flipped" + suffix), flipped);
      expect_error<Input_error>(folder.file("flipped" + suffix), "corrupted or truncated " + kind);
      // Named as compressed but plain text.
      write_bytes(folder.file("plain" + suffix), text);
      expect_error<Input_error>(folder.file("plain" + suffix), "bad magic bytes");
    }
  }
}

// ------------------------------------------------------------------------------------------
// Unreadable and malformed files
// ------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(missing_empty_directory_unknown_extension) {
  Temporary_folder folder("mesh_io");
  expect_error<Input_error>(folder.file("missing.off"), "no such file");
  write_bytes(folder.file("empty.off"), "");
  expect_error<Input_error>(folder.file("empty.off"), "empty");
  write_bytes(folder.file("empty.off.xz"), compress("", Codec::xz));
  expect_error<Input_error>(folder.file("empty.off.xz"), "holds no data");
  fs::create_directories(folder.file("folder.off"));
  expect_error<Input_error>(folder.file("folder.off"), "is a directory");
  write_bytes(folder.file("mesh.vtk"), square_off);
  expect_error<Input_error>(folder.file("mesh.vtk"), "unknown mesh format");
  write_bytes(folder.file("mesh.xz"), compress(square_off, Codec::xz));
  expect_error<Input_error>(folder.file("mesh.xz"), "unknown mesh format");
  write_bytes(folder.file("whitespace.off"), " \n# only a comment\n");
  expect_error<Input_error>(folder.file("whitespace.off"), "expected OFF");
}

BOOST_AUTO_TEST_CASE(malformed_off_files) {
  Temporary_folder folder("mesh_io");
  struct Case {
    std::string name, content, problem;
  };
  const std::vector<Case> cases = {
      {"not_off.off", "PLY\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "expected OFF"},
      {"four_d.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n", "unsupported OFF variant"},
      {"binary.off", "OFF BINARY\n3 1 0\n", "binary OFF is not supported"},
      {"binary_next_line.off", "OFF\nBINARY\n3 1 0\n", "binary OFF is not supported"},
      {"few_vertices.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n", "truncated"},
      {"cut_vertex.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n", "truncated"},
      {"few_faces.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n", "truncated: the header declares 2 faces, the file holds 1"},
      {"cut_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "truncated"},
      // The header under-counts the vertices: the fourth vertex is read where a face should be.
      {"wrong_vertex_count.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n", "face 0 has 0 corners"},
      // The header under-counts the faces: the file holds data after the last declared face.
      {"wrong_face_count.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n", "after the 1 faces the header declares"},
      {"negative_count.off", "OFF\n-3 1 0\n", "negative vertex or face count"},
      {"count_not_integer.off", "OFF\n3.5 1 0\n", "expected the vertex count (an integer), found '3.5'"},
      {"index_out_of_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "vertex index 3, outside [0, 3)"},
      {"negative_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "vertex index -1, outside [0, 3)"},
      {"non_numeric.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "expected a vertex coordinate, found 'zero'"},
      {"glued_token.off", "OFF\n3 1 0\n0 0 0\n1 0x1 0\n0 1 0\n3 0 1 2\n", "found '0x1'"},
      {"two_corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0 has 2 corners"},
      // Counts the file cannot hold: must fail at the end of the data, without allocating them
      // (reserving 2e12 vertices would throw std::bad_alloc or length_error, not Input_error).
      {"huge_vertex_count.off", "OFF\n2000000000000 1 0\n0 0 0\n", "truncated: the header declares 2000000000000 vertices"},
      {"huge_face_count.off", "OFF\n3 2000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "truncated: the header declares 2000000000000 faces"},
      {"huge_corner_count.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3000000000000 0 1 2\n", "declares too many corners"},
      {"overflowing_count.off", "OFF\n99999999999999999999999 1 0\n", "expected the vertex count"},
  };
  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      write_bytes(folder.file(c.name), c.content);
      expect_error<Input_error>(folder.file(c.name), c.problem);
    }
  }
  // Errors in the file body say where they are.
  write_bytes(folder.file("line.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 x\n3 0 1 2\n");
  expect_error<Input_error>(folder.file("line.off"), "line 5:");
}

BOOST_AUTO_TEST_CASE(non_finite_coordinates) {
  Temporary_folder folder("mesh_io");
  for (const std::string value : {"nan", "NaN", "inf", "-inf", "1e999"}) {
    BOOST_TEST_CONTEXT(value) {
      const std::string path = folder.file("non_finite.off");
      write_bytes(path, "OFF\n3 1 0\n0 0 0\n1 " + value + " 0\n0 1 0\n3 0 1 2\n");
      try {
        read_mesh(path);
        BOOST_ERROR("accepted a non-finite coordinate");
      } catch (const Input_error& e) {
        // Either the parser refuses the token (1e999 overflows) or validation refuses the value.
        const std::string message = e.what();
        BOOST_TEST(message.find(path) != std::string::npos);
        BOOST_TEST((message.find("non-finite coordinate") != std::string::npos ||
                    message.find("expected a vertex coordinate") != std::string::npos),
                   message);
      }
    }
  }
  write_bytes(folder.file("nan.off"), "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n");
  expect_error<Invalid_mesh_error>(folder.file("nan.off"), "vertex 1 has a non-finite coordinate");
}

// ------------------------------------------------------------------------------------------
// Validation: errors
// ------------------------------------------------------------------------------------------

// Without `strict` these defects are repaired: test_mesh_repair.cpp.
BOOST_AUTO_TEST_CASE(degenerate_faces_are_errors_when_strict) {
  Temporary_folder folder("mesh_io");
  // Collinear corners, inside an otherwise fine square.
  write_bytes(folder.file("zero_area.off"),
              "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n3 0 1 2\n3 0 2 3\n3 0 1 4\n");
  expect_error<Invalid_mesh_error>(folder.file("zero_area.off"), "1 zero-area triangle (first: triangle 2", true);
  // Two copies of one point are merged first, which makes the face degenerate.
  write_bytes(folder.file("zero_area_by_merge.off"), "OFF\n4 1 0\n0 0 0\n1 0 0\n1 0 0\n0 1 0\n4 0 1 2 3\n");
  expect_error<Invalid_mesh_error>(folder.file("zero_area_by_merge.off"), "degenerate", true);
  write_bytes(folder.file("repeated_corner.off"), "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 1\n");
  expect_error<Invalid_mesh_error>(folder.file("repeated_corner.off"), "face 1 is degenerate (zero area: it uses one vertex twice)",
                                   true);
  write_bytes(folder.file("no_faces.off"), "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  expect_error<Invalid_mesh_error>(folder.file("no_faces.off"), "no faces");
  write_bytes(folder.file("no_vertices.off"), "OFF\n0 0 0\n");
  expect_error<Invalid_mesh_error>(folder.file("no_vertices.off"), "no vertices");
  // Polygon corners all on a line.
  write_bytes(folder.file("flat_pentagon.off"), "OFF\n5 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 0\n4 0 0\n5 0 1 2 3 4\n");
  expect_error<Invalid_mesh_error>(folder.file("flat_pentagon.off"), "face 0");
}

BOOST_AUTO_TEST_CASE(non_manifold_edge_is_an_error_when_strict) {
  Temporary_folder folder("mesh_io");
  // Three triangles on the edge (0, 1).
  write_bytes(folder.file("fin.off"),
              "OFF\n5 3 0\n0 0 0\n1 0 0\n0.5 1 0\n0.5 -1 0\n0.5 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
  expect_error<Invalid_mesh_error>(folder.file("fin.off"), "non-manifold edge between vertices 0", true);
  expect_error<Invalid_mesh_error>(folder.file("fin.off"), "(in 3 faces)", true);
}

BOOST_AUTO_TEST_CASE(non_manifold_vertex_is_an_error_when_strict) {
  Temporary_folder folder("mesh_io");
  // Two closed cones (square pyramids with their base) touching at their apex, vertex 0.
  std::vector<std::array<double, 3>> points = {{0, 0, 0}};
  std::vector<std::vector<std::size_t>> faces;
  for (double side : {1.0, -1.0}) {
    const std::size_t base = points.size();
    for (int k = 0; k < 4; ++k)
      points.push_back({std::cos(k * M_PI / 2), std::sin(k * M_PI / 2), side});
    for (std::size_t k = 0; k < 4; ++k) {
      const std::size_t a = base + k, b = base + (k + 1) % 4;
      faces.push_back(side > 0 ? std::vector<std::size_t>{0, b, a} : std::vector<std::size_t>{0, a, b});
    }
    faces.push_back(side > 0 ? std::vector<std::size_t>{base, base + 1, base + 2, base + 3}
                             : std::vector<std::size_t>{base + 3, base + 2, base + 1, base});
  }
  write_bytes(folder.file("cones.off"), off_text(points, faces));
  expect_error<Invalid_mesh_error>(folder.file("cones.off"), "non-manifold vertex", true);
  // The same with one cone turned inside out: now the orientation step meets the vertex first.
  for (std::size_t f = 5; f < faces.size(); ++f) std::reverse(faces[f].begin(), faces[f].end());
  faces[0] = {0, faces[0][2], faces[0][1]};  // and one face of the other flipped, to force reorientation
  write_bytes(folder.file("cones_flipped.off"), off_text(points, faces));
  expect_error<Invalid_mesh_error>(folder.file("cones_flipped.off"), "non-manifold vertex 0 (0, 0, 0)", true);
  // Two open triangles sharing one corner (a bow tie).
  write_bytes(folder.file("bowtie.off"), "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n-1 0 0\n-1 -1 0\n3 0 1 2\n3 0 3 4\n");
  expect_error<Invalid_mesh_error>(folder.file("bowtie.off"), "non-manifold vertex 0", true);
}

BOOST_AUTO_TEST_CASE(non_orientable_strip_is_an_error) {
  Temporary_folder folder("mesh_io");
  // A Moebius strip: 8 quads around a loop with a half twist.
  const int n = 8;
  std::vector<std::array<double, 3>> points;
  for (int i = 0; i < n; ++i) {
    const double u = 2 * M_PI * i / n;
    for (double t : {-0.3, 0.3})
      points.push_back({(1 + t * std::cos(u / 2)) * std::cos(u), (1 + t * std::cos(u / 2)) * std::sin(u), t * std::sin(u / 2)});
  }
  std::vector<std::vector<std::size_t>> faces;
  for (int i = 0; i < n; ++i) {
    const std::size_t a = 2 * i, b = 2 * i + 1;
    const std::size_t c = i + 1 < n ? 2 * (i + 1) : 1, d = i + 1 < n ? 2 * (i + 1) + 1 : 0;  // the twist
    faces.push_back({a, c, b});
    faces.push_back({b, c, d});
  }
  write_bytes(folder.file("moebius.off"), off_text(points, faces));
  expect_error<Invalid_mesh_error>(folder.file("moebius.off"), "non-orientable");
  expect_error<Invalid_mesh_error>(folder.file("moebius.off"), "non-orientable", true);
}

// ------------------------------------------------------------------------------------------
// Validation: repairs
// ------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(duplicated_vertices_are_merged_and_reported) {
  Temporary_folder folder("mesh_io");
  // The second triangle of the square uses copies 4 and 5 of vertices 0 and 2.
  write_bytes(folder.file("dup.off"), "OFF\n6 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 0\n1 1 0\n3 0 1 2\n3 4 5 3\n");
  Mesh_report report;
  const Mesh mesh = read_valid(folder.file("dup.off"), &report);
  BOOST_TEST(report.input_vertices == 6u);
  BOOST_TEST(report.merged_duplicate_points == 2u);
  BOOST_TEST(report.removed_isolated_vertices == 0u);
  BOOST_TEST(report.changes.size() == 1u);
  BOOST_TEST(mesh.number_of_vertices() == 4u);
  BOOST_TEST(mesh.number_of_edges() == 5u);  // the diagonal is shared: the two triangles are joined
  BOOST_TEST(border_cycles(mesh) == 1u);
  // A face given twice (after merging) is kept once.
  write_bytes(folder.file("dup_face.off"), "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 0 0\n3 0 1 2\n3 0 3 2\n");
  const Mesh single = read_valid(folder.file("dup_face.off"), &report);
  BOOST_TEST(report.merged_duplicate_points == 1u);
  BOOST_TEST(report.removed_duplicate_faces == 1u);
  BOOST_TEST(single.number_of_faces() == 1u);
  BOOST_TEST(single.number_of_vertices() == 3u);
  // -0 and 0 are the same coordinate (they compare equal, their bits differ); copies are
  // merged into the first of them, whatever their order in the file.
  write_bytes(folder.file("signed_zero.off"),
              "OFF\n6 2 0\n1 1 0\n0 0 0\n1 0 -0\n-0 0 0\n0 1 0\n1 -0 0\n3 1 2 0\n3 3 0 4\n");
  const Mesh zeros = read_valid(folder.file("signed_zero.off"), &report);
  BOOST_TEST(report.merged_duplicate_points == 2u);
  BOOST_TEST(zeros.number_of_vertices() == 4u);
  BOOST_TEST(zeros.number_of_edges() == 5u);
  BOOST_TEST(border_cycles(zeros) == 1u);
  std::vector<std::array<double, 3>> kept;
  for (auto v : zeros.vertices()) kept.push_back({zeros.point(v).x(), zeros.point(v).y(), zeros.point(v).z()});
  BOOST_TEST(kept.size() == 4u);
  // Vertex 2 (1 0 -0) is kept with its own coordinates, not those of its later copy (1 -0 0).
  BOOST_TEST((std::signbit(kept[2][2]) && !std::signbit(kept[2][1])));
  BOOST_TEST(!std::signbit(kept[1][0]));  // vertex 1 (0 0 0), not its copy -0 0 0
}

BOOST_AUTO_TEST_CASE(inconsistent_orientation_is_repaired) {
  Temporary_folder folder("mesh_io");
  const Mesh sphere = make_icosphere(2);
  std::vector<std::array<double, 3>> points;
  for (auto v : sphere.vertices()) points.push_back({sphere.point(v).x(), sphere.point(v).y(), sphere.point(v).z()});
  std::vector<std::vector<std::size_t>> faces;
  for (auto f : sphere.faces()) {
    std::vector<std::size_t> face;
    for (auto v : CGAL::vertices_around_face(sphere.halfedge(f), sphere)) face.push_back(static_cast<std::size_t>(v));
    faces.push_back(face);
  }
  const std::vector<std::size_t> flipped = {0, 7, 33, 100, 101, 250};
  for (std::size_t f : flipped) std::swap(faces[f][1], faces[f][2]);
  write_bytes(folder.file("flipped.off"), off_text(points, faces));
  Mesh_report report;
  const Mesh mesh = read_valid(folder.file("flipped.off"), &report);
  // Orientation is only defined up to a global flip: either the flipped faces or all the others.
  BOOST_TEST((report.reoriented_faces == flipped.size() || report.reoriented_faces == faces.size() - flipped.size()));
  BOOST_TEST(report.changes.size() == 1u);
  BOOST_TEST(mesh.number_of_faces() == sphere.number_of_faces());
  BOOST_TEST(CGAL::is_closed(mesh));
  BOOST_TEST(border_cycles(mesh) == 0u);
  BOOST_TEST(std::abs(std::abs(CGAL::Polygon_mesh_processing::volume(mesh)) -
                      CGAL::Polygon_mesh_processing::volume(sphere)) < 1e-12);
  // An open mesh (a grid with every other triangle flipped) as well.
  auto grid = grid_triangles(4, 3);
  for (std::size_t f = 0; f < grid.size(); f += 3) std::swap(grid[f][0], grid[f][1]);
  write_bytes(folder.file("grid_flipped.off"), off_text(grid_points(4, 3), grid));
  const Mesh open = read_valid(folder.file("grid_flipped.off"), &report);
  BOOST_TEST(report.reoriented_faces > 0u);
  BOOST_TEST(open.number_of_faces() == grid.size());
  BOOST_TEST(border_cycles(open) == 1u);
  BOOST_TEST(std::abs(area_of(open) - 12.0) < 1e-12);
}

BOOST_AUTO_TEST_CASE(isolated_vertices_are_removed_and_reported) {
  Temporary_folder folder("mesh_io");
  write_bytes(folder.file("isolated.off"),
              "OFF\n7 2 0\n5 5 5\n0 0 0\n1 0 0\n-3 2 1\n1 1 0\n0 1 0\n9 9 9\n3 1 2 4\n3 1 4 5\n");
  Mesh_report report;
  const Mesh mesh = read_valid(folder.file("isolated.off"), &report);
  BOOST_TEST(report.removed_isolated_vertices == 3u);
  BOOST_TEST(report.merged_duplicate_points == 0u);
  BOOST_TEST(report.changes.size() == 1u);
  BOOST_TEST(mesh.number_of_vertices() == 4u);
  // The kept vertices keep their relative order.
  std::vector<double> xs;
  for (auto v : mesh.vertices()) xs.push_back(mesh.point(v).x() + 10 * mesh.point(v).y());
  BOOST_TEST(xs == (std::vector<double>{0, 1, 11, 10}), boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(components_keep_the_largest_or_all) {
  Temporary_folder folder("mesh_io");
  // A unit square (vertices 0..3), a small far triangle (4..6) and an isolated vertex (7).
  write_bytes(folder.file("two.off"),
              "OFF\n8 3 0\n10 10 0\n10.1 10 0\n10 10.1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n50 50 50\n"
              "3 0 1 2\n3 3 4 5\n3 3 5 6\n");
  Mesh_report report;
  const Mesh largest = read_valid(folder.file("two.off"), &report);
  BOOST_TEST(report.components == 2u);
  BOOST_TEST(report.dropped_component_vertices == 3u);
  BOOST_TEST(report.removed_isolated_vertices == 1u);
  BOOST_TEST(report.changes.size() == 2u);
  BOOST_TEST(largest.number_of_vertices() == 4u);
  BOOST_TEST(largest.number_of_faces() == 2u);
  BOOST_TEST(std::abs(area_of(largest) - 1.0) < 1e-15);

  const Mesh both = read_valid(folder.file("two.off"), &report, true);
  BOOST_TEST(report.components == 2u);
  BOOST_TEST(report.dropped_component_vertices == 0u);
  BOOST_TEST(report.removed_isolated_vertices == 1u);
  BOOST_TEST(both.number_of_vertices() == 7u);
  BOOST_TEST(both.number_of_faces() == 3u);
  BOOST_TEST(topology_of(both).components == 2u);
  BOOST_TEST(border_cycles(both) == 2u);
  BOOST_TEST(std::abs(area_of(both) - 1.005) < 1e-12);
}

BOOST_AUTO_TEST_CASE(holes_are_boundary_loops) {
  Temporary_folder folder("mesh_io");
  // A 5x5 grid of quads without two separate interior quads: three boundary loops, genus 0.
  auto faces = std::vector<std::vector<std::size_t>>();
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i)
      if (!((i == 1 && j == 1) || (i == 3 && j == 3))) faces.push_back(grid_quad(5, i, j));
  write_bytes(folder.file("holes.off"), off_text(grid_points(5, 5), faces));
  Mesh_report report;
  const Mesh mesh = read_valid(folder.file("holes.off"), &report);
  BOOST_TEST(report.triangulated_polygons == 23u);
  BOOST_TEST(mesh.number_of_faces() == 46u);
  const internal::Mesh_topology topology = topology_of(mesh);
  BOOST_TEST(topology.boundary_loops == 3u);
  BOOST_TEST(topology.genus == 0);
  BOOST_TEST(topology.components == 1u);
  BOOST_TEST(border_cycles(mesh) == 3u);
  BOOST_TEST(std::abs(area_of(mesh) - 23.0) < 1e-12);
  // The closed sphere has none.
  write_bytes(folder.file("sphere.off"), off_text(make_icosphere(1)));
  const Mesh sphere = read_valid(folder.file("sphere.off"));
  BOOST_TEST(CGAL::is_closed(sphere));
  BOOST_TEST(topology_of(sphere).boundary_loops == 0u);
  BOOST_TEST(topology_of(sphere).euler_characteristic == 2);
}

BOOST_AUTO_TEST_CASE(quads_and_pentagons_are_triangulated) {
  Temporary_folder folder("mesh_io");
  std::vector<std::vector<std::size_t>> quads;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) quads.push_back(grid_quad(4, i, j));
  write_bytes(folder.file("quads.off"), off_text(grid_points(4, 3), quads));
  Mesh_report report;
  const Mesh grid = read_valid(folder.file("quads.off"), &report);
  BOOST_TEST(report.triangulated_polygons == 12u);
  BOOST_TEST(report.changes.size() == 1u);
  BOOST_TEST(grid.number_of_faces() == 24u);
  BOOST_TEST(grid.number_of_vertices() == 20u);
  BOOST_TEST(std::abs(area_of(grid) - 12.0) < 1e-12);
  // A regular pentagon of circumradius 1.
  std::ostringstream pentagon;
  pentagon.precision(17);
  pentagon << "OFF\n5 1 0\n";
  for (int k = 0; k < 5; ++k) pentagon << std::cos(2 * M_PI * k / 5) << " " << std::sin(2 * M_PI * k / 5) << " 0\n";
  pentagon << "5 0 1 2 3 4\n";
  write_bytes(folder.file("pentagon.off"), pentagon.str());
  const Mesh five = read_valid(folder.file("pentagon.off"), &report);
  BOOST_TEST(report.triangulated_polygons == 1u);
  BOOST_TEST(five.number_of_faces() == 3u);
  BOOST_TEST(std::abs(area_of(five) - 2.5 * std::sin(2 * M_PI / 5)) < 1e-14);
  // A closed cube of quads.
  write_bytes(folder.file("cube.off"),
              "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
              "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
  const Mesh cube = read_valid(folder.file("cube.off"), &report);
  BOOST_TEST(report.triangulated_polygons == 6u);
  BOOST_TEST(CGAL::is_closed(cube));
  BOOST_TEST(std::abs(CGAL::Polygon_mesh_processing::volume(cube) - 1.0) < 1e-14);
}

BOOST_AUTO_TEST_CASE(non_convex_polygons_are_triangulated_inside) {
  Temporary_folder folder("mesh_io");
  struct Case {
    std::string name;
    std::vector<std::array<double, 3>> corners;
    double area;
  };
  const std::vector<Case> cases = {
      // An L of three unit squares.
      {"l_shape", {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}, 3.0},
      // The same L, clockwise and in the plane x = 1 (another projection axis).
      {"l_shape_yz", {{1, 0, 0}, {1, 0, 2}, {1, 1, 2}, {1, 1, 1}, {1, 2, 1}, {1, 2, 0}}, 3.0},
      // A comb: the first ear candidates are all blocked by other corners.
      {"comb", {{0, 0, 0}, {5, 0, 0}, {5, 3, 0}, {4, 3, 0}, {4, 1, 0}, {3, 1, 0}, {3, 3, 0}, {2, 3, 0},
                {2, 1, 0}, {1, 1, 0}, {1, 3, 0}, {0, 3, 0}}, 5 + 3 * 2.0},
      // A dart (arrowhead) quadrilateral, reflex at corner 1: its shorter diagonal (0-2) lies
      // outside; splitting along it would add the notch's area instead of removing it.
      {"dart", {{0, 0, 0}, {0.5, 0.1, 0}, {1, 0, 0}, {0.5, 10, 0}}, 0.5 * 1 * 10 - 0.5 * 1 * 0.1},
      // The dart with its reflex corner first.
      {"dart_rotated", {{0.5, 0.1, 0}, {1, 0, 0}, {0.5, 10, 0}, {0, 0, 0}}, 0.5 * 1 * 10 - 0.5 * 1 * 0.1},
  };
  for (const Case& c : cases) {
    BOOST_TEST_CONTEXT(c.name) {
      std::vector<std::size_t> polygon(c.corners.size());
      std::iota(polygon.begin(), polygon.end(), std::size_t(0));
      write_bytes(folder.file(c.name + ".off"), off_text(c.corners, {polygon}));
      Mesh_report report;
      const Mesh mesh = read_valid(folder.file(c.name + ".off"), &report);
      BOOST_TEST(report.triangulated_polygons == 1u);
      BOOST_TEST(mesh.number_of_faces() == c.corners.size() - 2);
      BOOST_TEST(std::abs(area_of(mesh) - c.area) < 1e-12 * c.area);
      BOOST_TEST(border_cycles(mesh) == 1u);
      // All triangles on the polygon's side: no triangle turned over.
      const auto normal_of = [&](Mesh::Face_index f) {
        return CGAL::Polygon_mesh_processing::compute_face_normal(f, mesh);
      };
      const auto first = normal_of(*mesh.faces().begin());
      for (auto f : mesh.faces()) BOOST_TEST(normal_of(f) * first > 0.999);
    }
  }
}

BOOST_AUTO_TEST_CASE(in_memory_soups_use_the_given_source_name) {
  Polygon_soup soup;
  soup.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  soup.polygons = {{0, 1, 2}};
  Mesh_report report;
  const Mesh mesh = mesh_from_polygon_soup(soup, "my soup", false, &report);
  BOOST_TEST(mesh.number_of_faces() == 1u);
  BOOST_TEST(report.source == "my soup");
  soup.polygons = {{0, 1, 3}};
  try {
    mesh_from_polygon_soup(soup, "my soup", false);
    BOOST_ERROR("accepted an index out of range");
  } catch (const Invalid_mesh_error& e) {
    BOOST_TEST(std::string(e.what()).find("my soup: face 0 refers to vertex 3 of 3") != std::string::npos, e.what());
  }
  BOOST_TEST(mesh_name_from_path("a/b/michael0.off.xz") == "michael0");
  BOOST_TEST(mesh_name_from_path("cat1.PLY") == "cat1");
  BOOST_TEST(mesh_name_from_path("x.isod") == "x");
}
