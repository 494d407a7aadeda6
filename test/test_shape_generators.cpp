#define BOOST_TEST_MODULE shape_generators
#include <boost/test/unit_test.hpp>

#include <isomatch/internal/mesh_topology.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/shape_generators.h>

#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <set>
#include <string>
#include <vector>

namespace PMP = CGAL::Polygon_mesh_processing;
using isomatch::Mesh;
using isomatch::internal::Triangle_arrays;

namespace {

constexpr double pi = 3.14159265358979323846;

Triangle_arrays arrays_of(const Mesh& mesh) {
  return isomatch::internal::to_triangle_arrays(mesh, isomatch::parameters::default_values());
}

double distance(const std::array<double, 3>& p, const std::array<double, 3>& q) {
  return std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
}

double triangle_area(const Triangle_arrays& m, const std::array<std::uint32_t, 3>& t) {
  const auto& a = m.points[t[0]];
  const auto& b = m.points[t[1]];
  const auto& c = m.points[t[2]];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

// The checks every generated mesh must pass: a valid triangle mesh, manifold and consistently
// oriented (vertex_links throws otherwise), one component, no two vertices at the same place,
// and no face with area below 1e-12 of the total.
isomatch::internal::Mesh_topology check_clean_mesh(const Mesh& mesh) {
  BOOST_TEST_REQUIRE(CGAL::is_valid_polygon_mesh(mesh));
  BOOST_TEST_REQUIRE(CGAL::is_triangle_mesh(mesh));
  const Triangle_arrays m = arrays_of(mesh);
  BOOST_CHECK_NO_THROW(isomatch::internal::vertex_links(m));
  const auto topology = isomatch::internal::mesh_topology(m);
  BOOST_TEST(topology.components == 1u);

  std::vector<std::array<double, 3>> sorted = m.points;
  std::sort(sorted.begin(), sorted.end());
  BOOST_TEST(static_cast<std::size_t>(std::adjacent_find(sorted.begin(), sorted.end()) - sorted.begin()) ==
             sorted.size());

  double total = 0, smallest = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    const double area = triangle_area(m, t);
    total += area;
    smallest = std::min(smallest, area);
  }
  BOOST_TEST(smallest >= 1e-12 * total);
  return topology;
}

// Shortest path along mesh edges between two vertices (Dijkstra): an upper bound of the
// geodesic distance that is within a small factor of it on these meshes.
double edge_path_length(const Triangle_arrays& m, std::uint32_t source, std::uint32_t target) {
  const auto adjacency = isomatch::internal::vertex_adjacency(m);
  std::vector<double> dist(m.number_of_vertices(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, std::uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  dist[source] = 0;
  queue.push({0.0, source});
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    if (v == target) return d;
    for (std::uint32_t k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; ++k) {
      const std::uint32_t w = adjacency.neighbors[k];
      const double nd = d + distance(m.points[v], m.points[w]);
      if (nd < dist[w]) {
        dist[w] = nd;
        queue.push({nd, w});
      }
    }
  }
  return dist[target];
}

}  // namespace

BOOST_AUTO_TEST_CASE(icosphere_counts_radius_and_orientation) {
  for (int s = 0; s <= 4; ++s) {
    const Mesh mesh = isomatch::make_icosphere(s);
    const std::size_t expected_vertices = 10 * (std::size_t(1) << (2 * s)) + 2;
    BOOST_TEST(mesh.number_of_vertices() == expected_vertices);
    BOOST_TEST(mesh.number_of_faces() == 2 * expected_vertices - 4);
    const auto topology = check_clean_mesh(mesh);
    BOOST_TEST(topology.euler_characteristic == 2);
    BOOST_TEST(topology.boundary_loops == 0u);
    BOOST_TEST(topology.genus == 0);
    for (auto v : mesh.vertices()) {
      const auto& p = mesh.point(v);
      BOOST_TEST(std::abs(std::sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z()) - 1.0) <= 1e-15);
    }
    // The inscribed polyhedron's volume is positive (outward) and approaches 4 pi / 3 from below.
    const double volume = PMP::volume(mesh);
    BOOST_TEST(volume > 0.0);
    BOOST_TEST(volume < 4 * pi / 3);
  }
  BOOST_TEST(PMP::volume(isomatch::make_icosphere(4)) == 4 * pi / 3, boost::test_tools::tolerance(0.01));
  BOOST_CHECK_THROW(isomatch::make_icosphere(-1), isomatch::Parameter_error);
  BOOST_CHECK_THROW(isomatch::make_icosphere(9), isomatch::Parameter_error);
}

BOOST_AUTO_TEST_CASE(torus_is_closed_genus_one_and_outward) {
  const double R = 2.0, r = 0.5;
  const Mesh mesh = isomatch::make_torus(R, r, 48, 16);
  BOOST_TEST(mesh.number_of_vertices() == 48u * 16u);
  BOOST_TEST(mesh.number_of_faces() == 2u * 48u * 16u);
  const auto topology = check_clean_mesh(mesh);
  BOOST_TEST(topology.euler_characteristic == 0);
  BOOST_TEST(topology.boundary_loops == 0u);
  BOOST_TEST(topology.genus == 1);
  // Inscribed polyhedron of the torus of volume 2 pi^2 R r^2: positive and within 3% (the two
  // chord-vs-arc deficits of 48 and 16 segments are about 0.3% and 2.6%).
  const double volume = PMP::volume(mesh);
  BOOST_TEST(volume > 0.0);
  BOOST_TEST(volume == 2 * pi * pi * R * r * r, boost::test_tools::tolerance(0.03));
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    const double rho = std::hypot(p.x(), p.y());
    BOOST_TEST(std::hypot(rho - R, p.z()) == r, boost::test_tools::tolerance(1e-12));
  }
  BOOST_CHECK_THROW(isomatch::make_torus(1.0, 1.0, 8, 8), isomatch::Parameter_error);
  BOOST_CHECK_THROW(isomatch::make_torus(2.0, 0.5, 2, 8), isomatch::Parameter_error);
}

BOOST_AUTO_TEST_CASE(rectangle_has_one_boundary_loop_and_union_jack_degrees) {
  const int nx = 6, ny = 4;
  const Mesh mesh = isomatch::make_rectangle(3.0, 2.0, nx, ny);
  BOOST_TEST(mesh.number_of_vertices() == std::size_t((nx + 1) * (ny + 1)));
  BOOST_TEST(mesh.number_of_faces() == std::size_t(2 * nx * ny));
  const auto topology = check_clean_mesh(mesh);
  BOOST_TEST(topology.euler_characteristic == 1);
  BOOST_TEST(topology.boundary_loops == 1u);
  BOOST_TEST(topology.genus == 0);
  BOOST_TEST(PMP::area(mesh) == 6.0, boost::test_tools::tolerance(1e-12));
  // Every face normal is +z.
  for (auto f : mesh.faces()) {
    const auto n = PMP::compute_face_normal(f, mesh);
    BOOST_TEST(n.z() == 1.0, boost::test_tools::tolerance(1e-12));
  }
  const auto adjacency = isomatch::internal::vertex_adjacency(arrays_of(mesh));
  for (int j = 1; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      const std::size_t v = j * (nx + 1) + i;
      BOOST_TEST(adjacency.offsets[v + 1] - adjacency.offsets[v] == ((i + j) % 2 == 0 ? 8u : 4u));
    }
  BOOST_CHECK_THROW(isomatch::make_rectangle(0.0, 1.0, 2, 2), isomatch::Parameter_error);
  BOOST_CHECK_THROW(isomatch::make_rectangle(1.0, 1.0, 0, 2), isomatch::Parameter_error);
}

BOOST_AUTO_TEST_CASE(rolled_strip_is_isometric_to_flat_strip) {
  const double length = 4.0, width = 1.0, radius = 1.0;
  const int nx = 40, ny = 10;
  const Mesh flat = isomatch::make_flat_strip(length, width, nx, ny);
  const Mesh rolled = isomatch::make_rolled_strip(length, width, nx, ny, radius);
  const Triangle_arrays f = arrays_of(flat), r = arrays_of(rolled);
  BOOST_TEST_REQUIRE(f.number_of_vertices() == r.number_of_vertices());
  BOOST_TEST_REQUIRE(f.triangles == r.triangles);
  const auto topology = check_clean_mesh(rolled);
  BOOST_TEST(topology.boundary_loops == 1u);
  BOOST_TEST(topology.euler_characteristic == 1);
  check_clean_mesh(flat);

  // Every rolled vertex lies on the cylinder, at the image of its flat vertex.
  for (std::size_t v = 0; v < f.number_of_vertices(); ++v) {
    const auto& p = f.points[v];
    const auto& q = r.points[v];
    BOOST_TEST(std::hypot(q[0], q[2] - radius) == radius, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(q[1] == p[1]);
    double angle = std::atan2(q[0], radius - q[2]);
    if (angle < 0) angle += 2 * pi;  // the strip winds less than once: angles in [0, 2 pi)
    BOOST_TEST(std::abs(radius * angle - p[0]) <= 1e-12);
  }
  // An edge of horizontal extent dx rolls into a chord of an arc of length dx, which is shorter
  // by at most dx^3 / (24 R^2): so rolled = flat up to l^3 / (24 R^2), and never longer.
  const auto adjacency = isomatch::internal::vertex_adjacency(f);
  for (std::uint32_t v = 0; v < f.number_of_vertices(); ++v)
    for (std::uint32_t k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; ++k) {
      const std::uint32_t w = adjacency.neighbors[k];
      const double lf = distance(f.points[v], f.points[w]);
      const double lr = distance(r.points[v], r.points[w]);
      BOOST_TEST(lr <= lf * (1 + 1e-12));
      BOOST_TEST(lr >= lf - lf * lf * lf / (24 * radius * radius) - 1e-12);
    }
  BOOST_TEST(PMP::area(rolled) < PMP::area(flat));
  BOOST_TEST(PMP::area(rolled) == PMP::area(flat), boost::test_tools::tolerance(1e-3));
  BOOST_CHECK_THROW(isomatch::make_rolled_strip(7.0, 1.0, 10, 2, 1.0), isomatch::Parameter_error);
}

BOOST_AUTO_TEST_CASE(slit_ring_lips_are_close_in_space_and_far_on_the_surface) {
  const double r0 = 1.0, r1 = 2.0, gap = 0.01;
  const int radial = 8, angular = 64;
  const Mesh mesh = isomatch::make_slit_ring(r0, r1, radial, angular, gap);
  BOOST_TEST(mesh.number_of_vertices() == std::size_t((radial + 1) * (angular + 1)));
  const auto topology = check_clean_mesh(mesh);
  BOOST_TEST(topology.boundary_loops == 1u);
  BOOST_TEST(topology.euler_characteristic == 1);
  BOOST_TEST(topology.genus == 0);
  for (auto f : mesh.faces()) BOOST_TEST(PMP::compute_face_normal(f, mesh).z() > 0.999);

  const Triangle_arrays m = arrays_of(mesh);
  const auto links = isomatch::internal::vertex_links(m);
  double shortest_edge = std::numeric_limits<double>::infinity();
  const auto adjacency = isomatch::internal::vertex_adjacency(m);
  for (std::uint32_t v = 0; v < m.number_of_vertices(); ++v)
    for (std::uint32_t k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; ++k)
      shortest_edge = std::min(shortest_edge, distance(m.points[v], m.points[adjacency.neighbors[k]]));
  BOOST_TEST(gap < 0.5 * shortest_edge);
  for (int i = 0; i <= radial; ++i) {
    const std::uint32_t upper = i * (angular + 1), lower = upper + angular;
    BOOST_TEST(links.is_boundary[upper] == 1);
    BOOST_TEST(links.is_boundary[lower] == 1);
    BOOST_TEST(distance(m.points[upper], m.points[lower]) == gap, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(m.points[upper][0] > 0.0);
    // Around the ring at least the inner circumference, less the chord-vs-arc deficit.
    BOOST_TEST(edge_path_length(m, upper, lower) > 0.99 * 2 * pi * r0);
  }
  BOOST_CHECK_THROW(isomatch::make_slit_ring(1.0, 2.0, 8, 64, 0.2), isomatch::Parameter_error);
  BOOST_CHECK_THROW(isomatch::make_slit_ring(1.0, 2.0, 8, 64, 0.0), isomatch::Parameter_error);
}

BOOST_AUTO_TEST_CASE(monkey_saddle_has_a_degenerate_saddle_at_the_origin) {
  const int n = 21;
  const Mesh mesh = isomatch::make_monkey_saddle(n);
  BOOST_TEST(mesh.number_of_vertices() == std::size_t(n * n));
  const auto topology = check_clean_mesh(mesh);
  BOOST_TEST(topology.boundary_loops == 1u);
  BOOST_TEST(topology.euler_characteristic == 1);

  const Triangle_arrays m = arrays_of(mesh);
  const std::uint32_t origin = (n - 1) / 2 * (n + 1);
  BOOST_TEST(m.points[origin] == (std::array<double, 3>{0.0, 0.0, 0.0}));
  for (const auto& p : m.points) BOOST_TEST(p[2] == p[0] * p[0] * p[0] - 3 * p[0] * p[1] * p[1]);
  // The origin's link, skipping the two neighbours at its own height, changes sign 6 times:
  // three upper and three lower sectors, a saddle of multiplicity 2.
  const auto links = isomatch::internal::vertex_links(m);
  BOOST_TEST(links.is_boundary[origin] == 0);
  BOOST_TEST(links.offsets[origin + 1] - links.offsets[origin] == 8u);
  std::vector<int> signs;
  for (std::uint32_t k = links.offsets[origin]; k < links.offsets[origin + 1]; ++k) {
    const double z = m.points[links.ring[k]][2];
    if (z != 0.0) signs.push_back(z > 0 ? 1 : -1);
  }
  BOOST_TEST(signs.size() == 6u);
  int changes = 0;
  for (std::size_t k = 0; k < signs.size(); ++k) changes += signs[k] != signs[(k + 1) % signs.size()];
  BOOST_TEST(changes == 6);
  BOOST_CHECK_THROW(isomatch::make_monkey_saddle(20), isomatch::Parameter_error);
}

// ---------------------------------------------------------------------------------------------
// Synthetic articulated database

namespace {

double min_triangle_angle_degrees(const Triangle_arrays& m, const std::array<std::uint32_t, 3>& t) {
  double smallest = 180;
  for (int c = 0; c < 3; ++c) {
    const auto& p = m.points[t[c]];
    const auto& q = m.points[t[(c + 1) % 3]];
    const auto& r = m.points[t[(c + 2) % 3]];
    double dot = 0;
    for (int k = 0; k < 3; ++k) dot += (q[k] - p[k]) * (r[k] - p[k]);
    const double cosine = std::clamp(dot / (distance(p, q) * distance(p, r)), -1.0, 1.0);
    smallest = std::min(smallest, std::acos(cosine) * 180 / pi);
  }
  return smallest;
}

double mean_edge_length(const Triangle_arrays& m) {
  const auto adjacency = isomatch::internal::vertex_adjacency(m);
  double total = 0;
  for (std::uint32_t v = 0; v < m.number_of_vertices(); ++v)
    for (std::uint32_t k = adjacency.offsets[v]; k < adjacency.offsets[v + 1]; ++k)
      total += distance(m.points[v], m.points[adjacency.neighbors[k]]);
  return total / static_cast<double>(adjacency.neighbors.size());
}

std::uint32_t nearest_vertex(const Triangle_arrays& m, const isomatch::Point_3& p, double* gap) {
  std::uint32_t best = 0;
  *gap = std::numeric_limits<double>::infinity();
  for (std::uint32_t v = 0; v < m.number_of_vertices(); ++v) {
    const double d = distance(m.points[v], {p.x(), p.y(), p.z()});
    if (d < *gap) {
      *gap = d;
      best = v;
    }
  }
  return best;
}

// Edge-path distances between all pairs of landmarks, in pair order (0,1), (0,2), ..., divided by
// the square root of the area so that they compare across classes.
std::vector<double> landmark_distances(const isomatch::Synthetic_shape& shape) {
  const Triangle_arrays m = arrays_of(shape.mesh);
  std::vector<std::uint32_t> vertices;
  for (const auto& p : shape.landmarks) {
    double gap;
    vertices.push_back(nearest_vertex(m, p, &gap));
  }
  const double scale = std::sqrt(PMP::area(shape.mesh));
  std::vector<double> distances;
  for (std::size_t a = 0; a < vertices.size(); ++a)
    for (std::size_t b = a + 1; b < vertices.size(); ++b)
      distances.push_back(edge_path_length(m, vertices[a], vertices[b]) / scale);
  return distances;
}

bool same_bits(const Mesh& a, const Mesh& b) {
  const Triangle_arrays x = arrays_of(a), y = arrays_of(b);
  return x.points == y.points && x.triangles == y.triangles;
}

// The default database, generated once for the test cases that only read it. They carry the label
// synthetic_database_meshing, which the sanitizer job leaves out (test/CMakeLists.txt).
const std::vector<isomatch::Synthetic_shape>& default_database() {
  static const std::vector<isomatch::Synthetic_shape> database = isomatch::make_synthetic_database();
  return database;
}

}  // namespace

BOOST_AUTO_TEST_CASE(synthetic_database_lists_classes_and_poses_in_order,
                     *boost::unit_test::label("synthetic_database_meshing")) {
  const std::vector<std::string> classes = isomatch::synthetic_class_names();
  BOOST_TEST(classes.size() >= 5u);
  BOOST_TEST(std::set<std::string>(classes.begin(), classes.end()).size() == classes.size());
  const isomatch::Synthetic_database_options defaults;
  const auto& database = default_database();
  BOOST_TEST_REQUIRE(database.size() == classes.size() * static_cast<std::size_t>(defaults.poses_per_class));
  for (std::size_t k = 0; k < database.size(); ++k) {
    const auto& shape = database[k];
    const int pose = static_cast<int>(k % defaults.poses_per_class);
    BOOST_TEST(shape.class_name == classes[k / defaults.poses_per_class]);
    BOOST_TEST(shape.pose == pose);
    BOOST_TEST(shape.name == shape.class_name + "_" + std::to_string(pose));
    BOOST_TEST(shape.landmarks.size() >= 5u);
    BOOST_TEST(shape.landmarks.size() == database[k - pose].landmarks.size());
  }
}

BOOST_AUTO_TEST_CASE(synthetic_meshes_are_clean_closed_spheres,
                     *boost::unit_test::label("synthetic_database_meshing")) {
  const isomatch::Synthetic_database_options defaults;
  for (const auto& shape : default_database()) {
    BOOST_TEST_CONTEXT(shape.name) {
      const auto topology = check_clean_mesh(shape.mesh);
      BOOST_TEST(CGAL::is_closed(shape.mesh));
      BOOST_TEST(topology.boundary_loops == 0u);
      BOOST_TEST(topology.euler_characteristic == 2);
      BOOST_TEST(topology.genus == 0);
      BOOST_TEST(PMP::volume(shape.mesh) > 0.0);
      // About the requested size: within 25% of it.
      BOOST_TEST(std::abs(static_cast<double>(shape.mesh.number_of_vertices()) / defaults.target_vertices - 1) <= 0.25);
      // The mesher's facet angle bound is 30 degrees; 25 leaves room for its bisection error.
      const Triangle_arrays m = arrays_of(shape.mesh);
      double smallest = 180;
      for (const auto& t : m.triangles) smallest = std::min(smallest, min_triangle_angle_degrees(m, t));
      BOOST_TEST(smallest > 25.0);
      // Each landmark is on the surface at a limb's end: within one mean edge of a vertex.
      const double edge = mean_edge_length(m);
      for (const auto& p : shape.landmarks) {
        double gap;
        nearest_vertex(m, p, &gap);
        BOOST_TEST(gap <= edge);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(synthetic_poses_are_nearly_isometric_and_classes_differ,
                     *boost::unit_test::label("synthetic_database_meshing")) {
  const auto& database = default_database();
  const isomatch::Synthetic_database_options defaults;
  std::vector<std::vector<double>> descriptors;
  for (std::size_t k = 0; k < database.size(); ++k) descriptors.push_back(landmark_distances(database[k]));
  for (std::size_t k = 0; k < database.size(); ++k) {
    const auto& shape = database[k];
    const std::size_t rest = k - static_cast<std::size_t>(shape.pose);
    BOOST_TEST_CONTEXT(shape.name) {
      // Bending moves surface only near the joints: the area stays within 2% of the rest pose's
      // (measured: below 1%).
      BOOST_TEST(PMP::area(shape.mesh) == PMP::area(database[rest].mesh), boost::test_tools::tolerance(0.02));
      // Edge-path distances between the limb tips, which also carry the difference of the two
      // triangulations: each within 15% of the rest pose's and 6% on average (measured: 12%, 4%).
      double mean = 0;
      for (std::size_t p = 0; p < descriptors[k].size(); ++p) {
        const double change = std::abs(descriptors[k][p] / descriptors[rest][p] - 1);
        BOOST_TEST(change <= 0.15);
        mean += change / static_cast<double>(descriptors[k].size());
      }
      BOOST_TEST(mean <= 0.06);
    }
  }
  // The classes built on one skeleton (two bipeds, two quadrupeds) differ only in proportions,
  // yet every pose of one is farther from every pose of the other, in the mean absolute
  // difference of these normalized distances, than any two poses of the same class are.
  auto difference = [&](std::size_t a, std::size_t b) {
    double total = 0;
    for (std::size_t p = 0; p < descriptors[a].size(); ++p) total += std::abs(descriptors[a][p] - descriptors[b][p]);
    return total / static_cast<double>(descriptors[a].size());
  };
  const auto classes = isomatch::synthetic_class_names();
  auto first_of = [&](const std::string& name) {
    const auto it = std::find(classes.begin(), classes.end(), name);
    BOOST_TEST_REQUIRE((it != classes.end()));
    return static_cast<std::size_t>(it - classes.begin()) * defaults.poses_per_class;
  };
  for (const auto& [one, other] : {std::pair<std::string, std::string>{"human", "ape"}, {"dog", "horse"}}) {
    BOOST_TEST_CONTEXT(one << " / " << other) {
      const std::size_t a = first_of(one), b = first_of(other), n = defaults.poses_per_class;
      BOOST_TEST_REQUIRE(descriptors[a].size() == descriptors[b].size());
      double within = 0, between = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
          within = std::max({within, difference(a + i, a + j), difference(b + i, b + j)});
          between = std::min(between, difference(a + i, b + j));
        }
      BOOST_TEST(between > within);
    }
  }
}

// Four databases of 14 shapes (left out by the sanitizer job, as the default database's cases: the
// noise case below runs the same generator instrumented).
BOOST_AUTO_TEST_CASE(synthetic_database_is_deterministic_and_seeded,
                     *boost::unit_test::label("synthetic_database_meshing")) {
  isomatch::Synthetic_database_options options;
  options.poses_per_class = 2;
  options.target_vertices = 500;  // the smallest allowed: this case meshes several databases
  const auto first = isomatch::make_synthetic_database(options);
  const auto second = isomatch::make_synthetic_database(options);
  BOOST_TEST_REQUIRE(first.size() == second.size());
  for (std::size_t k = 0; k < first.size(); ++k) {
    BOOST_TEST(same_bits(first[k].mesh, second[k].mesh), first[k].name);
    BOOST_TEST((first[k].landmarks == second[k].landmarks));
  }
  // Another seed keeps the rest poses and changes every other pose.
  options.seed += 1;
  const auto reseeded = isomatch::make_synthetic_database(options);
  for (std::size_t k = 0; k < first.size(); ++k)
    BOOST_TEST(same_bits(first[k].mesh, reseeded[k].mesh) == (first[k].pose == 0), first[k].name);
  // More poses per class leave the first ones as they were.
  options.seed -= 1;
  options.poses_per_class = 3;
  const auto longer = isomatch::make_synthetic_database(options);
  for (std::size_t k = 0; k < first.size(); ++k)
    BOOST_TEST(same_bits(first[k].mesh, longer[k / 2 * 3 + k % 2].mesh), first[k].name);
}

BOOST_AUTO_TEST_CASE(synthetic_noise_moves_vertices_along_normals_only) {
  isomatch::Synthetic_database_options options;
  options.poses_per_class = 2;
  options.target_vertices = 500;  // the smallest allowed: this case meshes several databases
  const auto clean = isomatch::make_synthetic_database(options);
  options.noise = 0.2;
  const auto noisy = isomatch::make_synthetic_database(options);
  BOOST_TEST_REQUIRE(clean.size() == noisy.size());
  for (std::size_t k = 0; k < clean.size(); ++k) {
    BOOST_TEST_CONTEXT(clean[k].name) {
      const Triangle_arrays a = arrays_of(clean[k].mesh), b = arrays_of(noisy[k].mesh);
      BOOST_TEST_REQUIRE((a.triangles == b.triangles));
      const double edge = mean_edge_length(a);
      double largest = 0;
      for (std::size_t v = 0; v < a.number_of_vertices(); ++v) largest = std::max(largest, distance(a.points[v], b.points[v]));
      BOOST_TEST(largest > 0.1 * edge);
      BOOST_TEST(largest <= 0.2 * edge * (1 + 1e-9));
      check_clean_mesh(noisy[k].mesh);
      BOOST_TEST(PMP::volume(noisy[k].mesh) > 0.0);
    }
  }
}

BOOST_AUTO_TEST_CASE(synthetic_database_rejects_bad_options) {
  isomatch::Synthetic_database_options options;
  options.poses_per_class = 0;
  BOOST_CHECK_THROW(isomatch::make_synthetic_database(options), isomatch::Parameter_error);
  options = {};
  options.noise = -0.1;
  BOOST_CHECK_THROW(isomatch::make_synthetic_database(options), isomatch::Parameter_error);
  options = {};
  options.target_vertices = 10;
  BOOST_CHECK_THROW(isomatch::make_synthetic_database(options), isomatch::Parameter_error);
}
