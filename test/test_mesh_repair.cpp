#define BOOST_TEST_MODULE mesh_repair
#include <boost/test/unit_test.hpp>

// The repairs of mesh_from_polygon_soup (default on, off with `strict`) on defects built
// synthetically: the repaired surface, its spectrum and descriptors, and the report's counts.
#include <isomatch/descriptors.h>
#include <isomatch/internal/fem_matrices.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/mesh_io.h>
#include <isomatch/shape_generators.h>
#include <isomatch/spectrum.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "test_support.h"

using namespace isomatch;
using test_support::sphere_relative_error;

namespace {

Polygon_soup soup_of(const Mesh& mesh) {
  Polygon_soup soup;
  for (auto v : mesh.vertices()) {
    const Point_3& p = mesh.point(v);
    soup.points.push_back({p.x(), p.y(), p.z()});
  }
  for (auto f : mesh.faces()) {
    std::vector<std::size_t> polygon;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) polygon.push_back(static_cast<std::size_t>(v));
    soup.polygons.push_back(polygon);
  }
  return soup;
}

std::vector<double> eigenvalues_of(const Mesh& mesh, int k = 16) {
  return laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(k)).eigenvalues;
}

/// Largest relative difference of eigenvalues 2..k (the first is 0).
double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 1; i < std::min(a.size(), b.size()); ++i) worst = std::max(worst, std::abs(a[i] - b[i]) / b[i]);
  return worst;
}

bool descriptor_is_finite(const Mesh& mesh) {
  const Shape_descriptor d =
      internal::describe_shape(internal::to_triangle_arrays(mesh, parameters::default_values()), Descriptor_parameters{});
  // g_max is 0 for the default (spectral) descriptor, whose sampling computes no geodesic distances.
  bool finite = d.pssd.rows() > 0 && d.area > 0 && std::isfinite(d.g_max) && d.g_max >= 0 &&
                d.reference_geodesics.maxCoeff() > 0;
  for (Eigen::Index i = 0; i < d.pssd.rows(); ++i)
    for (Eigen::Index j = 0; j < d.pssd.cols(); ++j) finite = finite && std::isfinite(double(d.pssd(i, j)));
  finite = finite && d.reference_geodesics.allFinite();
  for (double lambda : d.eigenvalues) finite = finite && std::isfinite(lambda);
  return finite;
}

void expect_strict_refusal(const Polygon_soup& soup, const std::string& problem) {
  try {
    mesh_from_polygon_soup(soup, "soup", false, nullptr, true);
    BOOST_ERROR("strict reading accepted the defect, expected '" << problem << "'");
  } catch (const Invalid_mesh_error& e) {
    BOOST_TEST(std::string(e.what()).find(problem) != std::string::npos, e.what());
  }
}

double area_of(const Mesh& mesh) {
  return internal::surface_area(internal::to_triangle_arrays(mesh, parameters::default_values()));
}

}  // namespace

BOOST_AUTO_TEST_CASE(clean_meshes_are_not_changed) {
  for (const Mesh& clean : {make_icosphere(2), make_torus(2.0, 0.7, 24, 12), make_rectangle(2.0, 1.0, 8, 4)}) {
    Mesh_report repaired_report, strict_report;
    const Mesh repaired = mesh_from_polygon_soup(soup_of(clean), "clean", false, &repaired_report);
    const Mesh strict = mesh_from_polygon_soup(soup_of(clean), "clean", false, &strict_report, true);
    BOOST_TEST(repaired_report.changes.empty());
    BOOST_TEST(repaired_report.removed_degenerate_faces == 0u);
    BOOST_TEST(repaired_report.split_non_manifold_vertices == 0u);
    BOOST_TEST(repaired_report.cut_non_manifold_edges == 0u);
    BOOST_TEST(repaired_report.repaired_area_change == 0.0);
    BOOST_TEST(!repaired_report.strict);
    BOOST_TEST(strict_report.strict);
    const Polygon_soup a = soup_of(repaired), b = soup_of(strict);
    BOOST_TEST((a.points == b.points));
    BOOST_TEST((a.polygons == b.polygons));
  }
}

BOOST_AUTO_TEST_CASE(bow_tie_vertex_is_split_per_fan) {
  // Two triangles sharing only vertex 0.
  Polygon_soup soup;
  soup.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -2, 0}};
  soup.polygons = {{0, 1, 2}, {0, 3, 4}};
  expect_strict_refusal(soup, "non-manifold vertex 0");
  Mesh_report report;
  const Mesh all = mesh_from_polygon_soup(soup, "soup", true, &report);
  BOOST_TEST(report.split_non_manifold_vertices == 1u);
  BOOST_TEST(report.components == 2u);
  BOOST_TEST(all.number_of_vertices() == 6u);
  BOOST_TEST(all.number_of_faces() == 2u);
  BOOST_TEST(all.is_valid(false));
  // By default the larger triangle (area 1 against 0.5) is kept.
  const Mesh largest = mesh_from_polygon_soup(soup, "soup", false, &report);
  BOOST_TEST(largest.number_of_faces() == 1u);
  BOOST_TEST(std::abs(area_of(largest) - 1.0) < 1e-12);
  BOOST_TEST(!report.changes.empty());
}

BOOST_AUTO_TEST_CASE(two_spheres_touching_at_a_vertex_are_split) {
  // Two unit icospheres, the second translated so that one of its vertices lands on the first's.
  const Mesh sphere = make_icosphere(3);
  Polygon_soup soup = soup_of(sphere), second = soup_of(sphere);
  const auto top = soup.points[0];
  const std::size_t n = soup.points.size();
  for (auto& p : second.points) p = {p[0] + 2 * top[0], p[1] + 2 * top[1], p[2] + 2 * top[2]};
  // Vertex 0 of the first is at `top`; -top of the first sphere maps onto 2 top - top = top.
  std::size_t antipode = 0;
  const Polygon_soup original = soup_of(sphere);
  for (std::size_t v = 0; v < original.points.size(); ++v) {
    const auto& p = original.points[v];
    if (std::abs(p[0] + top[0]) + std::abs(p[1] + top[1]) + std::abs(p[2] + top[2]) < 1e-12) antipode = v;
  }
  second.points[antipode] = top;  // exactly: merged with vertex 0 as a duplicate point
  for (const auto& p : second.points) soup.points.push_back(p);
  for (auto polygon : second.polygons) {
    for (auto& v : polygon) v += n;
    soup.polygons.push_back(polygon);
  }
  expect_strict_refusal(soup, "non-manifold vertex");
  Mesh_report report;
  const Mesh all = mesh_from_polygon_soup(soup, "soup", true, &report);
  BOOST_TEST(report.merged_duplicate_points == 1u);
  BOOST_TEST(report.split_non_manifold_vertices == 1u);
  BOOST_TEST(report.components == 2u);
  BOOST_TEST(all.number_of_vertices() == 2 * n);
  const Mesh one = mesh_from_polygon_soup(soup, "soup", false, &report);
  BOOST_TEST(one.number_of_vertices() == n);
  BOOST_TEST(relative_difference(eigenvalues_of(one), eigenvalues_of(sphere)) < 1e-9);
}

BOOST_AUTO_TEST_CASE(fin_edge_is_cut_and_the_sphere_kept) {
  // A triangle glued on an edge of a closed sphere: the edge is in three faces.
  const Mesh sphere = make_icosphere(3);
  Polygon_soup soup = soup_of(sphere);
  const std::size_t a = soup.polygons[0][0], b = soup.polygons[0][1];
  const auto &pa = soup.points[a], &pb = soup.points[b];
  soup.points.push_back({1.5 * (pa[0] + pb[0]) / 2, 1.5 * (pa[1] + pb[1]) / 2, 1.5 * (pa[2] + pb[2]) / 2});
  soup.polygons.push_back({a, b, soup.points.size() - 1});
  expect_strict_refusal(soup, "non-manifold edge");
  Mesh_report report;
  const Mesh repaired = mesh_from_polygon_soup(soup, "soup", false, &report);
  BOOST_TEST(report.cut_non_manifold_edges == 1u);
  BOOST_TEST(report.split_non_manifold_vertices >= 2u);  // the fin's copies of a and b
  BOOST_TEST(report.components == 2u);                   // the sphere and the fin, cut apart
  BOOST_TEST(repaired.number_of_vertices() == sphere.number_of_vertices());
  BOOST_TEST(repaired.number_of_faces() == sphere.number_of_faces());
  BOOST_TEST(CGAL::is_closed(repaired));
  BOOST_TEST(relative_difference(eigenvalues_of(repaired), eigenvalues_of(sphere)) < 1e-9);
}

BOOST_AUTO_TEST_CASE(collapsed_triangle_inside_a_sphere_is_removed) {
  // Edge (a, b) of a sphere split at its midpoint m on one side only, the gap closed by the
  // zero-area triangle (a, b, m): a closed, manifold surface with a collapsed face.
  const Mesh sphere = make_icosphere(4);
  Polygon_soup soup = soup_of(sphere);
  const std::size_t a = soup.polygons[0][0], b = soup.polygons[0][1], c = soup.polygons[0][2];
  const auto &pa = soup.points[a], &pb = soup.points[b];
  soup.points.push_back({(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, (pa[2] + pb[2]) / 2});
  const std::size_t m = soup.points.size() - 1;
  soup.polygons[0] = {a, m, c};
  soup.polygons.push_back({m, b, c});
  soup.polygons.push_back({a, b, m});
  expect_strict_refusal(soup, "zero-area triangle");
  Mesh_report report;
  const Mesh repaired = mesh_from_polygon_soup(soup, "soup", false, &report);
  BOOST_TEST(report.collapsed_edges == 1u);
  BOOST_TEST(report.removed_degenerate_faces == 2u);  // (a, b, m) and (a, m, c) or (m, b, c)
  BOOST_TEST(repaired.number_of_vertices() == sphere.number_of_vertices());
  BOOST_TEST(repaired.number_of_faces() == sphere.number_of_faces());
  BOOST_TEST(CGAL::is_closed(repaired));
  BOOST_TEST(report.repaired_area_change < 1e-12);
  // The clean sphere of this resolution is within 0.006 of l(l+1) (test_spectrum); so is this one.
  const std::vector<double> clean = eigenvalues_of(sphere), fixed = eigenvalues_of(repaired);
  BOOST_TEST(sphere_relative_error(fixed) < 0.006);
  BOOST_TEST(relative_difference(fixed, clean) < 1e-9);
  BOOST_TEST(descriptor_is_finite(repaired));
}

BOOST_AUTO_TEST_CASE(needle_band_is_collapsed) {
  // A 12 x 6 grid whose row y = 3 is doubled at y = 3 + 1e-9: the rows above use the copy, and
  // a band of 24 needle triangles (one edge 1e-9, below 2^-23 of the diagonal) joins the two.
  const int nx = 12, ny = 6, band = 3;
  Polygon_soup soup, clean;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) clean.points.push_back({double(i), double(j), 0.0});
  auto index = [&](int i, int j) { return static_cast<std::size_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      clean.polygons.push_back({index(i, j), index(i + 1, j), index(i + 1, j + 1)});
      clean.polygons.push_back({index(i, j), index(i + 1, j + 1), index(i, j + 1)});
    }
  soup = clean;
  const std::size_t copy = soup.points.size();
  for (int i = 0; i <= nx; ++i) soup.points.push_back({double(i), band + 1e-9, 0.0});
  for (auto& polygon : soup.polygons) {
    const bool above = soup.points[polygon[0]][1] + soup.points[polygon[1]][1] + soup.points[polygon[2]][1] > 3 * band;
    if (above)
      for (auto& v : polygon)
        if (v >= index(0, band) && v <= index(nx, band)) v = copy + (v - index(0, band));
  }
  for (int i = 0; i < nx; ++i) {
    soup.polygons.push_back({index(i, band), index(i + 1, band), copy + i + 1});
    soup.polygons.push_back({index(i, band), copy + i + 1, copy + i});
  }
  Mesh_report report;
  const Mesh repaired = mesh_from_polygon_soup(soup, "soup", false, &report);
  BOOST_TEST(report.collapsed_edges == static_cast<std::size_t>(nx + 1));
  BOOST_TEST(report.removed_degenerate_faces == static_cast<std::size_t>(2 * nx));
  BOOST_TEST(report.repaired_area_change < 1e-7);
  const Mesh reference = mesh_from_polygon_soup(clean, "clean", false);
  BOOST_TEST(repaired.number_of_vertices() == reference.number_of_vertices());
  BOOST_TEST(repaired.number_of_faces() == reference.number_of_faces());
  BOOST_TEST(relative_difference(eigenvalues_of(repaired, 10), eigenvalues_of(reference, 10)) < 1e-6);
  BOOST_TEST(descriptor_is_finite(repaired));
  // Strict: the needles have a positive area, and were accepted before; only zero area is refused.
  BOOST_CHECK_NO_THROW(mesh_from_polygon_soup(soup, "soup", false, nullptr, true));
}

BOOST_AUTO_TEST_CASE(repeated_corners_are_dropped) {
  Polygon_soup soup;
  soup.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  soup.polygons = {{0, 1, 1, 2}, {0, 2, 3}, {2, 3, 3}};  // a quad with an edge of length 0, a corner twice
  expect_strict_refusal(soup, "uses one vertex twice");
  Mesh_report report;
  const Mesh repaired = mesh_from_polygon_soup(soup, "soup", false, &report);
  BOOST_TEST(repaired.number_of_faces() == 2u);
  BOOST_TEST(report.removed_degenerate_faces == 1u);
  BOOST_TEST(std::abs(area_of(repaired) - 1.0) < 1e-12);
}

BOOST_AUTO_TEST_CASE(what_is_not_a_surface_is_still_refused) {
  Polygon_soup soup;
  soup.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  soup.polygons = {{0, 1, 2}};
  try {
    mesh_from_polygon_soup(soup, "flat soup", false);
    BOOST_ERROR("accepted a surface of zero area");
  } catch (const Invalid_mesh_error& e) {
    BOOST_TEST(std::string(e.what()).find("flat soup: no face is left") != std::string::npos, e.what());
  }
  soup.points = {{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}};
  BOOST_CHECK_THROW(mesh_from_polygon_soup(soup, "nan soup", false), Invalid_mesh_error);
  soup.points = {{0, 0, 0}, {1, 0, 0}};
  BOOST_CHECK_THROW(mesh_from_polygon_soup(soup, "index soup", false), Invalid_mesh_error);
  soup.polygons.clear();
  BOOST_CHECK_THROW(mesh_from_polygon_soup(soup, "no faces", false), Invalid_mesh_error);
}

BOOST_AUTO_TEST_CASE(vertices_of_high_degree_are_checked_like_the_others) {
  // A double cone over a 300-gon: its two apexes have 300 edges and faces each, more than the
  // reading's per-vertex insertion sorts take (edges and duplicate faces are sorted by their
  // smallest vertex, the apex here; larger groups go to std::sort).
  const std::size_t rim = 300;
  auto double_cone = [rim](double offset) {
    Polygon_soup cone;
    for (std::size_t i = 0; i < rim; ++i) {
      const double angle = 2 * M_PI * static_cast<double>(i) / static_cast<double>(rim);
      cone.points.push_back({offset + std::cos(angle), std::sin(angle), 0});
    }
    cone.points.push_back({offset, 0, 1});
    cone.points.push_back({offset, 0, -1});
    for (std::size_t i = 0; i < rim; ++i) {
      cone.polygons.push_back({rim, i, (i + 1) % rim});
      cone.polygons.push_back({rim + 1, (i + 1) % rim, i});
    }
    // The apexes first, so that they are the smallest vertex of all their edges and faces.
    std::rotate(cone.points.begin(), cone.points.end() - 2, cone.points.end());
    for (auto& polygon : cone.polygons)
      for (auto& v : polygon) v = (v + 2) % (rim + 2);
    return cone;
  };
  const Polygon_soup clean = double_cone(0);
  Mesh_report report;
  const Mesh reference = mesh_from_polygon_soup(clean, "cone", false, &report, true);
  BOOST_TEST(report.changes.empty());
  BOOST_TEST(reference.number_of_vertices() == rim + 2);
  BOOST_TEST(reference.number_of_edges() == 3 * rim);
  BOOST_TEST(reference.number_of_faces() == 2 * rim);
  BOOST_TEST(CGAL::is_closed(reference));

  // Faces at the apexes flipped (not the first, whose orientation the repair keeps), one
  // duplicated: repaired back to the same surface.
  Polygon_soup defective = clean;
  for (std::size_t f : {1, 2, 4, 101, 203}) std::reverse(defective.polygons[f].begin(), defective.polygons[f].end());
  defective.polygons.push_back(clean.polygons[10]);
  const Mesh repaired = mesh_from_polygon_soup(defective, "cone", false, &report);
  BOOST_TEST(report.removed_duplicate_faces == 1u);
  BOOST_TEST(report.reoriented_faces == 5u);
  BOOST_TEST((soup_of(repaired).polygons == soup_of(reference).polygons));

  // Two double cones sharing an apex: a vertex of 600 faces in two fans.
  Polygon_soup touching = clean, second = double_cone(0);
  for (auto& p : second.points) p[2] += 2;  // its lower apex onto the first's upper one
  const std::size_t n = touching.points.size();
  touching.points.insert(touching.points.end(), second.points.begin(), second.points.end());
  for (auto polygon : second.polygons) {
    for (auto& v : polygon) v += n;
    touching.polygons.push_back(polygon);
  }
  expect_strict_refusal(touching, "non-manifold vertex");
  const Mesh split = mesh_from_polygon_soup(touching, "cones", true, &report);
  BOOST_TEST(report.merged_duplicate_points == 1u);
  BOOST_TEST(report.split_non_manifold_vertices == 1u);
  BOOST_TEST(report.components == 2u);
  BOOST_TEST(split.number_of_vertices() == 2 * (rim + 2));
}

BOOST_AUTO_TEST_CASE(the_arrays_reading_equals_the_halfedge_reading) {
  // internal::triangle_arrays_from_polygon_soup (what describe, spectrum and index read) against
  // to_triangle_arrays(mesh_from_polygon_soup): the same arrays, report and errors, on clean
  // soups (no halfedges built), repaired ones (a bow tie, a flipped face: reoriented, so built)
  // and strict readings.
  std::vector<Polygon_soup> soups = {soup_of(make_icosphere(2)), soup_of(make_rectangle(2.0, 1.0, 8, 4))};
  Polygon_soup bow_tie;
  bow_tie.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -2, 0}};
  bow_tie.polygons = {{0, 1, 2}, {0, 3, 4}};
  soups.push_back(bow_tie);
  Polygon_soup flipped = soup_of(make_torus(2.0, 0.7, 24, 12));
  std::reverse(flipped.polygons[5].begin(), flipped.polygons[5].end());
  soups.push_back(flipped);
  Polygon_soup twice = soup_of(make_icosphere(1));
  twice.polygons.push_back(twice.polygons[3]);
  soups.push_back(twice);
  for (const Polygon_soup& soup : soups)
    for (bool keep_all : {false, true})
      for (bool strict : {false, true}) {
        std::string mesh_error, arrays_error;
        Mesh_report mesh_report, arrays_report;
        internal::Triangle_arrays from_mesh, arrays;
        try {
          from_mesh = internal::to_triangle_arrays(mesh_from_polygon_soup(soup, "soup", keep_all, &mesh_report, strict),
                                                   parameters::default_values());
        } catch (const Invalid_mesh_error& e) {
          mesh_error = e.what();
        }
        try {
          arrays = internal::triangle_arrays_from_polygon_soup(soup, "soup", keep_all, &arrays_report, strict);
        } catch (const Invalid_mesh_error& e) {
          arrays_error = e.what();
        }
        BOOST_TEST(arrays_error == mesh_error);
        BOOST_TEST((arrays.points == from_mesh.points));
        BOOST_TEST((arrays.triangles == from_mesh.triangles));
        BOOST_TEST((arrays_report.changes == mesh_report.changes));
      }
}
