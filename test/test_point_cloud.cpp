#define BOOST_TEST_MODULE point_cloud
#include <boost/test/unit_test.hpp>

// Point clouds (.xyz, .pts, PLY without faces): the readers, and read_mesh's surface of a cloud
// against the sphere's known spectrum l(l+1).
#include <isomatch/descriptors.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh_io.h>
#include <isomatch/spectrum.h>

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>

#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

using namespace isomatch;
using namespace isomatch::test_support;

namespace {

/// n points spread uniformly by area on the unit sphere (the Fibonacci lattice: deterministic).
std::vector<std::array<double, 3>> sphere_points(int n) {
  std::vector<std::array<double, 3>> points;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z);
    points.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
  }
  return points;
}

std::string xyz_text(const std::vector<std::array<double, 3>>& points, bool normals) {
  std::ostringstream out;
  out.precision(17);
  for (const auto& p : points) {
    out << p[0] << " " << p[1] << " " << p[2];
    if (normals) out << " " << p[0] << " " << p[1] << " " << p[2];  // the unit sphere's normal is the point
    out << "\n";
  }
  return out.str();
}

std::string vertex_only_ply(const std::vector<std::array<double, 3>>& points) {
  std::ostringstream out;
  out.precision(17);
  out << "ply\nformat ascii 1.0\nelement vertex " << points.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\n"
         "property float nz\nend_header\n";
  for (const auto& p : points) out << p[0] << " " << p[1] << " " << p[2] << " " << p[0] << " " << p[1] << " " << p[2] << "\n";
  return out.str();
}

template <typename Read>
void expect_input_error(Read&& read, const std::string& fragment) {
  try {
    read();
    BOOST_ERROR("accepted, expected an error about '" << fragment << "'");
  } catch (const Input_error& e) {
    BOOST_TEST(std::string(e.what()).find(fragment) != std::string::npos, e.what());
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(sphere_cloud_has_the_sphere_spectrum) {
  Temporary_folder folder("point_cloud");
  const auto points = sphere_points(3000);
  write_bytes(folder.file("sphere.xyz"), xyz_text(points, true));
  write_bytes(folder.file("sphere.ply"), vertex_only_ply(points));
  for (const std::string name : {"sphere.xyz", "sphere.ply"}) {
    const std::string path = folder.file(name);
    BOOST_TEST(read_point_cloud(path).size() == points.size());
    Mesh_report report;
    const Mesh mesh = read_mesh(path, &report);
    BOOST_TEST(report.reconstructed_from_points == points.size());
    BOOST_TEST(mesh.number_of_vertices() == points.size());  // the reconstruction interpolates every point
    BOOST_TEST(CGAL::is_closed(mesh));
    const Spectrum spectrum = laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(16));
    BOOST_TEST_MESSAGE(name << ": sphere relative error " << sphere_relative_error(spectrum.eigenvalues));
    // A mesh of the sphere with 2562 vertices is within 0.006 (test_spectrum); 3000 points as well.
    BOOST_TEST(sphere_relative_error(spectrum.eigenvalues) < 0.006);
  }
  // Descriptors of the cloud are finite.
  const Mesh mesh = read_mesh(folder.file("sphere.xyz"));
  const Shape_descriptor d =
      internal::describe_shape(internal::to_triangle_arrays(mesh, parameters::default_values()), Descriptor_parameters{});
  BOOST_TEST(d.pssd.rows() > 0);
  bool finite = d.reference_geodesics.allFinite();
  for (Eigen::Index i = 0; i < d.pssd.rows(); ++i)
    for (Eigen::Index j = 0; j < d.pssd.cols(); ++j) finite = finite && std::isfinite(double(d.pssd(i, j)));
  BOOST_TEST(finite);
}

BOOST_AUTO_TEST_CASE(xyz_and_pts_text) {
  Temporary_folder folder("point_cloud");
  write_bytes(folder.file("a.pts"), "4\n0 0 0 10\n1 0 0 10\n0 1 0 10\n# a comment\n0 0 1 10\n");
  BOOST_TEST(read_point_cloud(folder.file("a.pts")).size() == 4u);
  const Mesh tetrahedron = read_mesh(folder.file("a.pts"));
  BOOST_TEST(tetrahedron.number_of_faces() == 4u);
  write_bytes(folder.file("wrong_count.pts"), "5\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  expect_input_error([&] { read_point_cloud(folder.file("wrong_count.pts")); }, "declares 5 points, the file holds 4");
  write_bytes(folder.file("columns.xyz"), "0 0 0\n1 0 0 5\n");
  expect_input_error([&] { read_point_cloud(folder.file("columns.xyz")); }, "line 2: 4 numbers, the first point has 3");
  write_bytes(folder.file("word.xyz"), "0 0 0\n1 zero 0\n");
  expect_input_error([&] { read_point_cloud(folder.file("word.xyz")); }, "line 2: expected a number, found 'zero'");
  write_bytes(folder.file("inf.pts"), "inf\n0 0 0\n1 0 0\n0 1 0\n");  // not a point count: no conversion to an integer
  expect_input_error([&] { read_point_cloud(folder.file("inf.pts")); }, "a point needs x y z, the line holds 1 numbers");
  write_bytes(folder.file("short.xyz"), "0 0\n");
  expect_input_error([&] { read_point_cloud(folder.file("short.xyz")); }, "a point needs x y z");
  write_bytes(folder.file("nan.xyz"), "0 0 0\n1 nan 0\n0 1 0\n0 0 1\n");
  expect_input_error([&] { read_point_cloud(folder.file("nan.xyz")); }, "point 1 has a non-finite coordinate");
  expect_input_error([&] { read_mesh(folder.file("nan.xyz")); }, "vertex 1 has a non-finite coordinate");
  write_bytes(folder.file("empty.xyz"), "# nothing\n");
  expect_input_error([&] { read_point_cloud(folder.file("empty.xyz")); }, "holds no point");
  write_bytes(folder.file("three.xyz"), "0 0 0\n1 0 0\n0 1 0\n");
  expect_input_error([&] { read_mesh(folder.file("three.xyz")); }, "no faces, and its 3 points span no surface");
  BOOST_TEST(mesh_name_from_path("scans/bunny.xyz.gz") == "bunny");
}

BOOST_AUTO_TEST_CASE(reconstruction_is_the_same_in_every_run) {
  // Points on a grid over the faces of a cube: many Delaunay facets of equal radius, the ties
  // that CGAL would otherwise take in heap-address order.
  std::vector<std::array<double, 3>> points;
  const int n = 7;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k)
        if (i == 0 || i == n || j == 0 || j == n || k == 0 || k == n) points.push_back({double(i), double(j), double(k)});
  Temporary_folder folder("point_cloud");
  write_bytes(folder.file("cube.xyz"), xyz_text(points, false));
  auto faces_of = [&] {
    std::vector<std::array<std::size_t, 3>> faces;
    const Mesh mesh = read_mesh(folder.file("cube.xyz"));
    for (Mesh::Face_index f : mesh.faces()) {
      std::array<std::size_t, 3> corners{};
      std::size_t c = 0;
      for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) corners[c++] = std::size_t(v);
      faces.push_back(corners);
    }
    return faces;
  };
  const auto first = faces_of();
  BOOST_TEST(!first.empty());
  // Other heap states: blocks of several sizes kept alive between the reads.
  std::vector<std::vector<char>> held;
  for (int run = 1; run <= 4; ++run) {
    for (int b = 0; b < 50 * run; ++b) held.emplace_back(std::size_t(24 + 40 * ((b * 7919 + run) % 97)));
    BOOST_TEST((faces_of() == first), "run " << run << " built another surface");
  }
}

BOOST_AUTO_TEST_CASE(near_copies_reconstruct_the_same_in_every_read) {
  // Points within 1e-9 of others make the advancing front's facet priorities ill-conditioned, and
  // their value depended on the side of the facet CGAL met first, which it chose by comparing
  // cell addresses: such clouds read as 157 or 159 triangles in successive reads in one process.
  // With the triangulation's handles ordered by creation, every read gives the same surface.
  std::mt19937_64 rng(7);
  // In [-0.5, 0.5) from the top 53 bits: the same clouds on every standard library.
  const auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1p-53 - 0.5; };
  Temporary_folder folder("point_cloud");
  std::vector<std::vector<std::array<double, 3>>> held;  // other blocks between the reads
  for (int cloud_number = 0; cloud_number < 6; ++cloud_number) {
    std::vector<std::array<double, 3>> cloud;
    while (cloud.size() < 60) {
      const std::array<double, 3> p{uniform(), uniform(), uniform()};
      const double norm = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      if (norm > 0.1 && norm <= 0.5) cloud.push_back({p[0] / norm, p[1] / norm, p[2] / norm});
    }
    for (int k = 0; k < 25; ++k) {
      const std::array<double, 3> p = cloud[static_cast<std::size_t>((uniform() + 0.5) * 60)];
      cloud.push_back({p[0] + 1e-9 * uniform(), p[1] + 1e-9 * uniform(), p[2] + 1e-9 * uniform()});
    }
    const std::string name = "near_copies_" + std::to_string(cloud_number) + ".xyz";
    write_bytes(folder.file(name), xyz_text(cloud, false));
    const auto summary = [&] {
      Mesh_report report;
      const Mesh mesh = read_mesh(folder.file(name), &report);
      return std::array<double, 4>{double(mesh.number_of_faces()), double(report.components),
                                   double(report.collapsed_edges), CGAL::Polygon_mesh_processing::area(mesh)};
    };
    const auto first = summary();
    BOOST_TEST(first[0] > 0);
    for (int run = 0; run < 12; ++run) {
      held.push_back(cloud);
      BOOST_TEST((summary() == first), name << " read " << run + 2 << " differs from the first read");
    }
  }
}

BOOST_AUTO_TEST_CASE(copies_of_points_are_reconstructed_once) {
  // fuzz_xyz: each copy of a point moved by its own tie-breaking offset made clusters of
  // near-coincident points, whose ties CGAL broke in heap-address order (one cloud read as 1 or 4
  // components in consecutive reads). Copies are now one point: the same surface, in every read,
  // as the cloud without them.
  const std::vector<std::array<double, 3>> distinct = sphere_points(40);
  std::vector<std::array<double, 3>> copied;
  for (std::size_t i = 0; i < distinct.size(); ++i) {
    copied.push_back(distinct[i]);
    if (i % 2 == 0) copied.push_back(distinct[i]);
    if (i % 5 == 0) copied.push_back(distinct[(i * 7) % distinct.size()]);
  }
  Temporary_folder folder("point_cloud");
  write_bytes(folder.file("distinct.xyz"), xyz_text(distinct, false));
  write_bytes(folder.file("copied.xyz"), xyz_text(copied, false));
  const auto summary = [&](const std::string& name) {
    Mesh_report report;
    const Mesh mesh = read_mesh(folder.file(name), &report);
    return std::array<double, 3>{double(mesh.number_of_faces()), double(report.components),
                                 CGAL::Polygon_mesh_processing::area(mesh)};
  };
  const auto expected = summary("distinct.xyz");
  BOOST_TEST(expected[0] > 0);
  std::vector<std::vector<char>> held;
  for (int run = 0; run < 6; ++run) {
    for (int b = 0; b < 40 * (run + 1); ++b) held.emplace_back(std::size_t(24 + 40 * ((b * 7919 + run) % 97)));
    const auto got = summary("copied.xyz");
    BOOST_TEST(got[0] == expected[0]);
    BOOST_TEST(got[1] == expected[1]);
    BOOST_TEST(std::abs(got[2] - expected[2]) <= 1e-12 * expected[2]);
  }
}

