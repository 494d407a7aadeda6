#define BOOST_TEST_MODULE esig_geodesics
#include <boost/test/unit_test.hpp>

#include <isomatch/esig_geodesics.h>
#include <isomatch/exceptions.h>
#include <isomatch/shape_generators.h>

#include <CGAL/boost/graph/copy_face_graph.h>

#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>
#include <boost/graph/dijkstra_shortest_paths_no_color_map.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

using namespace isomatch;

namespace {

constexpr double pi = 3.14159265358979323846;

std::vector<std::array<double, 3>> mesh_points(const Mesh& mesh) {
  std::vector<std::array<double, 3>> points;
  for (auto v : vertices(mesh)) {
    const auto& p = mesh.point(v);
    points.push_back({p.x(), p.y(), p.z()});
  }
  return points;
}

double great_circle(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return std::acos(std::max(-1.0, std::min(1.0, dot)));
}

// Dijkstra on the mesh edges alone, with Boost.Graph: the baseline that the eSIG improves on.
std::vector<double> mesh_edge_distances(const Mesh& mesh, std::uint32_t source) {
  using Graph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, Esig_edge>;
  std::vector<std::pair<std::size_t, std::size_t>> arcs;
  std::vector<Esig_edge> weights;
  for (auto h : halfedges(mesh)) {
    arcs.emplace_back(std::size_t(mesh.source(h)), std::size_t(mesh.target(h)));
    weights.push_back({std::sqrt(CGAL::squared_distance(mesh.point(mesh.source(h)), mesh.point(mesh.target(h))))});
  }
  Graph g(boost::edges_are_unsorted_multi_pass, arcs.begin(), arcs.end(), weights.begin(), num_vertices(mesh));
  std::vector<double> d(num_vertices(mesh));
  boost::dijkstra_shortest_paths_no_color_map(
      g, source, boost::distance_map(boost::make_iterator_property_map(d.begin(), get(boost::vertex_index, g)))
                     .weight_map(get(&Esig_edge::weight, g)));
  return d;
}

// Breadth-first component count of the Boost graph, independent of the construction's own count.
std::size_t count_components(const Esig_graph& graph) {
  std::vector<char> seen(graph.number_of_nodes(), 0);
  std::size_t components = 0;
  std::vector<node_index> stack;
  for (node_index s = 0; s < graph.number_of_nodes(); ++s) {
    if (seen[s]) continue;
    ++components;
    seen[s] = 1;
    stack.push_back(s);
    while (!stack.empty()) {
      const node_index u = stack.back();
      stack.pop_back();
      for (auto [e, end] = boost::out_edges(u, graph.graph); e != end; ++e) {
        const node_index v = boost::target(*e, graph.graph);
        if (!seen[v]) {
          seen[v] = 1;
          stack.push_back(v);
        }
      }
    }
  }
  return components;
}

std::vector<double> boost_distances(const Esig_graph& graph, node_index source) {
  std::vector<double> d(graph.number_of_nodes());
  boost::dijkstra_shortest_paths(
      graph.graph, source,
      boost::distance_map(boost::make_iterator_property_map(d.begin(), get(boost::vertex_index, graph.graph)))
          .weight_map(get(&Esig_edge::weight, graph.graph)));
  return d;
}

Mesh transformed(const Mesh& mesh, double scale, bool rotate) {
  Mesh copy = mesh;
  // A rotation about an oblique axis (a unit quaternion) and a translation.
  const double qw = 0.8, qx = 0.36, qy = 0.48, qz = 0.0;  // qw^2 + qx^2 + qy^2 + qz^2 = 1
  for (auto v : vertices(copy)) {
    const auto& p = copy.point(v);
    double x = p.x(), y = p.y(), z = p.z();
    if (rotate) {
      const double r[3][3] = {{1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)},
                              {2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)},
                              {2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)}};
      const double rx = r[0][0] * x + r[0][1] * y + r[0][2] * z;
      const double ry = r[1][0] * x + r[1][1] * y + r[1][2] * z;
      const double rz = r[2][0] * x + r[2][1] * y + r[2][2] * z;
      x = rx + 3.0;
      y = ry - 1.5;
      z = rz + 0.25;
    }
    copy.point(v) = Point_3(scale * x, scale * y, scale * z);
  }
  return copy;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

BOOST_AUTO_TEST_CASE(sphere_accuracy_against_great_circles) {
  // Unit icosphere with 2,562 vertices, default eSIG. Pairs: from 40 sources to every vertex at
  // least a tenth of the diameter (pi / 10) away; closer pairs (a few node spacings) have large
  // relative errors from the spacing alone (measured: 4.9% max at 0.1, 2.8% at pi / 10).
  // Tolerances: eSIG mean relative error <= 1% and max <= 5%; Dijkstra on mesh edges is much
  // worse (measured 6.8% mean), and the eSIG mean must be below a quarter of it.
  const Mesh mesh = make_icosphere(4);
  BOOST_REQUIRE_EQUAL(num_vertices(mesh), 2562u);
  const auto points = mesh_points(mesh);
  const Esig_graph graph = build_esig(mesh);
  BOOST_TEST(graph.statistics.components == 1u);
  double esig_sum = 0, esig_max = 0, edge_sum = 0;
  std::size_t pairs = 0;
  for (std::uint32_t s = 0; s < 40; ++s) {
    const std::uint32_t source = (s * 613) % 2562;
    const std::vector<double> esig = vertex_geodesic_distances(graph, source);
    const std::vector<double> edges = mesh_edge_distances(mesh, source);
    BOOST_TEST(esig[source] == 0.0);
    for (std::uint32_t v = 0; v < 2562; ++v) {
      const double exact = great_circle(points[source], points[v]);
      if (exact < 0.1 * pi) continue;
      const double e = std::abs(esig[v] - exact) / exact;
      esig_sum += e;
      esig_max = std::max(esig_max, e);
      edge_sum += std::abs(edges[v] - exact) / exact;
      ++pairs;
    }
  }
  const double esig_mean = esig_sum / pairs, edge_mean = edge_sum / pairs;
  BOOST_TEST_MESSAGE("sphere: eSIG mean " << 100 * esig_mean << "% max " << 100 * esig_max << "%, mesh edges mean "
                                          << 100 * edge_mean << "% over " << pairs << " pairs");
  BOOST_TEST(esig_mean <= 0.01);
  BOOST_TEST(esig_max <= 0.05);
  BOOST_TEST(esig_mean < 0.25 * edge_mean);
}

BOOST_AUTO_TEST_CASE(sphere_with_mesh_vertices_as_nodes) {
  // With the vertices as nodes, a vertex's distances are those of its node exactly.
  const Mesh mesh = make_icosphere(3);
  const Esig_graph graph = build_esig(mesh, parameters::esig_use_mesh_vertices(true).esig_surface_points(2000));
  BOOST_REQUIRE_EQUAL(graph.number_of_nodes(), num_vertices(mesh) + 2000);
  for (std::uint32_t v = 0; v < num_vertices(mesh); ++v) {
    BOOST_REQUIRE_EQUAL(graph.vertex_nodes[v], v);
    BOOST_REQUIRE_EQUAL(graph.link_offsets[v + 1] - graph.link_offsets[v], 1u);
    BOOST_TEST(graph.vertices[v] == v);
  }
  const std::uint32_t source = 17;
  const std::vector<double> by_vertex = vertex_geodesic_distances(graph, source);
  const std::vector<double> by_node = geodesic_distances(graph, source);
  for (std::uint32_t v = 0; v < num_vertices(mesh); ++v) BOOST_TEST(by_vertex[v] == by_node[v]);
}

BOOST_AUTO_TEST_CASE(nodes_lie_on_their_faces) {
  const Mesh mesh = make_torus(2.0, 0.6, 48, 16);
  const auto points = mesh_points(mesh);
  const Esig_graph graph = build_esig(mesh, parameters::esig_surface_points(3000).esig_use_mesh_vertices(true));
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (auto f : mesh.faces()) {
    // The corner order of internal::to_triangle_arrays: source, target, next target.
    const auto h = mesh.halfedge(f);
    faces.push_back({std::uint32_t(mesh.source(h)), std::uint32_t(mesh.target(h)),
                     std::uint32_t(mesh.target(mesh.next(h)))});
  }
  for (node_index i = 0; i < graph.number_of_nodes(); ++i) {
    const auto& b = graph.barycentric[i];
    BOOST_TEST(std::abs(b[0] + b[1] + b[2] - 1) < 1e-12);
    BOOST_TEST(std::min({b[0], b[1], b[2]}) >= 0.0);
    const auto& t = faces[graph.faces[i]];
    for (int a = 0; a < 3; ++a) {
      const double x = b[0] * points[t[0]][a] + b[1] * points[t[1]][a] + b[2] * points[t[2]][a];
      BOOST_TEST(std::abs(x - graph.positions[i][a]) < 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(slit_ring_geodesic_goes_round) {
  // Annulus 1 <= r <= 2 cut along the positive x axis, lips 0.01 apart. The eSIG must not cross
  // the slit: between the two lips at radius 1.5 the distance is the way round the hole,
  // 2 sqrt(rho^2 - r0^2) + r0 (theta - 2 acos(r0 / rho)) for the angle theta between the lips
  // (about 2 pi), not about the gap. Tolerance 3% (the spacing is about 0.04).
  const double r0 = 1, r1 = 2, gap = 0.01;
  const int radial = 10, angular = 96;
  const Mesh mesh = make_slit_ring(r0, r1, radial, angular, gap);
  const Esig_graph graph = build_esig(mesh);
  BOOST_TEST(graph.statistics.components == 1u);
  BOOST_TEST(graph.statistics.off_surface_edges > 0u);
  // No edge crosses the slit (the segment y = 0, r0 <= x <= r1).
  std::size_t crossing = 0;
  for (node_index a = 0; a < graph.number_of_nodes(); ++a)
    for (auto [e, end] = boost::out_edges(a, graph.graph); e != end; ++e) {
      const auto& p = graph.positions[a];
      const auto& q = graph.positions[boost::target(*e, graph.graph)];
      if ((p[1] > 0) == (q[1] > 0) || p[1] == q[1]) continue;
      const double x = p[0] + (q[0] - p[0]) * p[1] / (p[1] - q[1]);
      if (x > 0) ++crossing;
    }
  BOOST_TEST(crossing == 0u);
  const int ring = radial / 2;  // radius 1.5
  const double rho = r0 + (r1 - r0) * ring / radial;
  const std::uint32_t upper = ring * (angular + 1), lower = ring * (angular + 1) + angular;
  const auto points = mesh_points(mesh);
  BOOST_REQUIRE(std::abs(points[upper][1] - gap / 2) < 1e-12);
  BOOST_REQUIRE(std::abs(points[lower][1] + gap / 2) < 1e-12);
  const double theta = 2 * pi - 2 * std::asin(gap / (2 * rho));
  const double around = 2 * std::sqrt(rho * rho - r0 * r0) + r0 * (theta - 2 * std::acos(r0 / rho));
  const double d = vertex_geodesic_distances(graph, upper)[lower];
  BOOST_TEST_MESSAGE("slit ring: lip to lip " << d << ", way round " << around << ", gap " << gap);
  BOOST_TEST(std::abs(d - around) / around < 0.03);
  BOOST_TEST(d > 100 * gap);
}

BOOST_AUTO_TEST_CASE(connected_graphs_on_connected_meshes) {
  std::vector<Mesh> meshes;
  meshes.push_back(make_icosphere(3));
  meshes.push_back(make_torus(1.0, 0.25, 40, 12));
  meshes.push_back(make_rolled_strip(3.0, 1.0, 30, 10, 0.6));
  meshes.push_back(make_slit_ring(1.0, 2.0, 6, 48, 0.01));
  Synthetic_database_options database;
  database.poses_per_class = 1;
  database.target_vertices = 2000;
  for (Synthetic_shape& shape : make_synthetic_database(database)) meshes.push_back(std::move(shape.mesh));
  for (const Mesh& mesh : meshes) {
    const Esig_graph graph = build_esig(mesh, parameters::esig_surface_points(3000));
    BOOST_TEST(graph.statistics.components == 1u);
    BOOST_TEST(count_components(graph) == 1u);
    const std::vector<double> d = geodesic_distances(graph, 0);
    BOOST_TEST(std::all_of(d.begin(), d.end(), [](double x) { return std::isfinite(x); }));
  }
}

BOOST_AUTO_TEST_CASE(repair_reconnects_a_fragmented_graph) {
  // A planar grid whose rows and columns come in close pairs (0, 0.01, 1, 1.01, 2, ...), its
  // vertices as the only nodes and k = 1: every sphere of influence has radius 0.01, so the
  // sphere-of-influence graph falls apart into clusters of four. The construction must join them
  // into one component along the surface.
  Mesh mesh;
  const int pairs = 6;
  auto coordinate = [](int i) { return (i / 2) + 0.01 * (i % 2); };
  std::vector<Mesh::Vertex_index> grid;
  for (int j = 0; j < 2 * pairs; ++j)
    for (int i = 0; i < 2 * pairs; ++i) grid.push_back(mesh.add_vertex(Point_3(coordinate(i), coordinate(j), 0)));
  for (int j = 0; j + 1 < 2 * pairs; ++j)
    for (int i = 0; i + 1 < 2 * pairs; ++i) {
      const auto a = grid[j * 2 * pairs + i], b = grid[j * 2 * pairs + i + 1];
      const auto c = grid[(j + 1) * 2 * pairs + i + 1], d = grid[(j + 1) * 2 * pairs + i];
      mesh.add_face(a, b, c);
      mesh.add_face(a, c, d);
    }
  const Esig_graph graph =
      build_esig(mesh, parameters::esig_use_mesh_vertices(true).esig_surface_points(0).esig_neighbors(1));
  BOOST_TEST(graph.statistics.repair_links >= std::size_t(pairs * pairs - 1));
  BOOST_TEST(graph.statistics.components == 1u);
  BOOST_TEST(count_components(graph) == 1u);
  // The links are short: between neighbouring clusters, at most the diagonal of a grid cell.
  for (node_index a = 0; a < graph.number_of_nodes(); ++a)
    for (auto [e, end] = boost::out_edges(a, graph.graph); e != end; ++e) BOOST_TEST(graph.graph[*e].weight < 1.42);
}

BOOST_AUTO_TEST_CASE(two_components_stay_apart) {
  // Two disjoint spheres: one graph component per mesh component, unreached across.
  Mesh mesh = make_icosphere(2);
  const Mesh other = transformed(make_icosphere(2), 1.0, true);
  CGAL::copy_face_graph(other, mesh);
  const Esig_graph graph = build_esig(mesh, parameters::esig_surface_points(1500));
  BOOST_TEST(graph.statistics.components == 2u);
  BOOST_TEST(count_components(graph) == 2u);
  const std::vector<double> d = vertex_geodesic_distances(graph, 0);
  const std::size_t half = num_vertices(mesh) / 2;
  for (std::size_t v = 0; v < num_vertices(mesh); ++v) BOOST_TEST(std::isfinite(d[v]) == (v < half));
}

BOOST_AUTO_TEST_CASE(kernel_equals_boost_dijkstra) {
  const Mesh mesh = make_torus(2.0, 0.7, 40, 14);
  const Esig_graph graph = build_esig(mesh, parameters::esig_surface_points(3000));
  for (node_index source : {0u, 517u, 1999u, 2999u}) {
    const std::vector<double> expected = boost_distances(graph, source);
    const std::vector<double> got = geodesic_distances(graph, source);
    double worst = 0;
    for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::abs(got[i] - expected[i]));
    BOOST_TEST(worst <= 1e-12);

    // A bound: exact up to it, unreached beyond.
    const double bound = 0.5 * *std::max_element(expected.begin(), expected.end());
    std::vector<double> bounded;
    geodesic_distances(graph, source, bounded, bound);
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (expected[i] <= bound)
        BOOST_TEST(std::abs(bounded[i] - expected[i]) <= 1e-12);
      else
        BOOST_TEST(bounded[i] == unreached);
    }

    // Targets: exact at the targets, and at every node nearer than the farthest of them.
    const std::vector<node_index> targets = {(source + 11) % 3000, (source + 1200) % 3000, (source + 2500) % 3000};
    std::vector<double> partial;
    geodesic_distances_to_targets(graph, source, targets, partial);
    double farthest = 0;
    for (node_index t : targets) {
      BOOST_TEST(std::abs(partial[t] - expected[t]) <= 1e-12);
      farthest = std::max(farthest, expected[t]);
    }
    for (std::size_t i = 0; i < got.size(); ++i) {
      if (expected[i] < farthest) BOOST_TEST(std::abs(partial[i] - expected[i]) <= 1e-12);
      if (std::isfinite(partial[i])) BOOST_TEST(std::abs(partial[i] - expected[i]) <= 1e-12);
    }
  }
}

BOOST_AUTO_TEST_CASE(voronoi_equals_brute_force_and_incremental_equals_recomputation) {
  const Mesh mesh = make_torus(2.0, 0.7, 40, 14);
  const Esig_graph graph = build_esig(mesh, parameters::esig_surface_points(3000));
  const std::vector<node_index> sources = {5, 400, 1234, 2222, 2900, 77, 1500, 400};  // 400 twice
  std::vector<std::vector<double>> fields;
  for (node_index s : sources) fields.push_back(geodesic_distances(graph, s));
  const Geodesic_voronoi voronoi = geodesic_voronoi(graph, sources);
  BOOST_TEST(voronoi.sources == sources);
  std::size_t compared_labels = 0;
  for (node_index v = 0; v < graph.number_of_nodes(); ++v) {
    std::vector<std::pair<double, std::uint32_t>> order;
    for (std::uint32_t l = 0; l < sources.size(); ++l) order.emplace_back(fields[l][v], l);
    std::sort(order.begin(), order.end());
    BOOST_TEST(voronoi.distance[v] == order[0].first);
    // The label is a nearest source; it is the argmin whenever the nearest is clear.
    BOOST_TEST(fields[voronoi.label[v]][v] == order[0].first);
    if (order[1].first - order[0].first > 1e-9) {
      BOOST_TEST(voronoi.label[v] == order[0].second);
      ++compared_labels;
    }
  }
  BOOST_TEST(compared_labels > graph.number_of_nodes() / 2);
  // The repeated source keeps its first label.
  BOOST_TEST(voronoi.label[400] == 1u);

  Geodesic_voronoi incremental;
  std::vector<node_index> changed;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const std::vector<double> before = incremental.distance;
    add_voronoi_source(graph, sources[s], incremental, &changed);
    const Geodesic_voronoi expected =
        geodesic_voronoi(graph, std::vector<node_index>(sources.begin(), sources.begin() + s + 1));
    BOOST_TEST(incremental.distance == expected.distance);
    BOOST_TEST(incremental.label == expected.label);
    // `changed` is exactly the set of nodes whose distance improved.
    std::vector<node_index> improved;
    for (node_index v = 0; v < graph.number_of_nodes(); ++v)
      if (before.empty() ? std::isfinite(expected.distance[v]) : expected.distance[v] < before[v]) improved.push_back(v);
    std::vector<node_index> sorted_changed = changed;
    std::sort(sorted_changed.begin(), sorted_changed.end());
    BOOST_TEST(sorted_changed == improved);
  }
  BOOST_TEST(changed.empty());  // the repeated source improves nothing
}

BOOST_AUTO_TEST_CASE(invariant_under_rigid_motion_and_scaling) {
  // Same seed: the same faces and barycentric coordinates, hence the same graph up to the node
  // numbering (which follows space), and distances equal (rigid motion) or scaled by s (scaling)
  // to 1e-9 relative.
  const Mesh mesh = make_torus(2.0, 0.7, 40, 14);
  const Esig_graph reference = build_esig(mesh, parameters::esig_surface_points(3000));
  for (const auto& [scale, rotate] : std::vector<std::pair<double, bool>>{{1.0, true}, {2.5, false}, {0.01, true}}) {
    const Esig_graph moved = build_esig(transformed(mesh, scale, rotate), parameters::esig_surface_points(3000));
    BOOST_REQUIRE_EQUAL(moved.number_of_nodes(), reference.number_of_nodes());
    BOOST_TEST(moved.number_of_edges() == reference.number_of_edges());
    std::map<std::tuple<std::uint32_t, double, double, double>, node_index> index;
    for (node_index i = 0; i < moved.number_of_nodes(); ++i)
      index[{moved.faces[i], moved.barycentric[i][0], moved.barycentric[i][1], moved.barycentric[i][2]}] = i;
    std::vector<node_index> match(reference.number_of_nodes());
    for (node_index i = 0; i < reference.number_of_nodes(); ++i) {
      auto it = index.find(
          {reference.faces[i], reference.barycentric[i][0], reference.barycentric[i][1], reference.barycentric[i][2]});
      BOOST_REQUIRE(it != index.end());
      match[i] = it->second;
    }
    for (node_index source : {0u, 1000u, 2999u}) {
      const std::vector<double> a = geodesic_distances(reference, source);
      const std::vector<double> b = geodesic_distances(moved, match[source]);
      double worst = 0;
      for (node_index i = 0; i < reference.number_of_nodes(); ++i)
        worst = std::max(worst, std::abs(b[match[i]] - scale * a[i]) / std::max(scale * a[i], scale * 1e-3));
      BOOST_TEST(worst <= 1e-9);
    }
  }
}

BOOST_AUTO_TEST_CASE(deterministic_for_a_seed) {
  const Mesh mesh = make_icosphere(3);
  const Esig_graph a = build_esig(mesh, parameters::random_seed(7).esig_surface_points(1000));
  const Esig_graph b = build_esig(mesh, parameters::random_seed(7).esig_surface_points(1000).number_of_threads(1));
  const Esig_graph c = build_esig(mesh, parameters::random_seed(8).esig_surface_points(1000));
  BOOST_TEST(a.positions == b.positions);
  BOOST_TEST(a.number_of_edges() == b.number_of_edges());
  BOOST_TEST(geodesic_distances(a, 3) == geodesic_distances(b, 3));
  BOOST_TEST(a.link_nodes == b.link_nodes);
  BOOST_TEST(a.positions != c.positions);
}

BOOST_AUTO_TEST_CASE(fewer_vertex_links_keep_the_nearest_nodes) {
  // What the descriptor pipeline builds (vertex_links = 1) maps every vertex to the node the full
  // links put first, and k links are the first k of the full ones (fewer when fewer are within
  // reach); the graph itself is the same.
  const Mesh mesh = make_icosphere(4);
  const auto np = parameters::esig_surface_points(800);
  const Esig_graph all = build_esig(mesh, np);
  const Esig_graph nearest = build_esig(mesh, np.vertex_links(1));
  const Esig_graph three = build_esig(mesh, np.vertex_links(3));
  BOOST_TEST(all.positions == nearest.positions);
  BOOST_TEST(geodesic_distances(all, 5) == geodesic_distances(nearest, 5));
  const std::size_t nv = num_vertices(mesh);
  BOOST_TEST(nearest.link_nodes.size() == nv);
  BOOST_TEST(all.link_nodes.size() > 10 * nv);  // up to 24 (the candidates within reach)
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t kept = std::min(3u, all.link_offsets[v + 1] - all.link_offsets[v]);
    BOOST_TEST_REQUIRE(nearest.link_offsets[v + 1] - nearest.link_offsets[v] == 1u);
    BOOST_TEST_REQUIRE(three.link_offsets[v + 1] - three.link_offsets[v] == kept);
    for (std::uint32_t l = 0; l < kept; ++l) {
      BOOST_TEST_REQUIRE(three.link_nodes[three.link_offsets[v] + l] == all.link_nodes[all.link_offsets[v] + l]);
      BOOST_TEST_REQUIRE(three.link_distances[three.link_offsets[v] + l] ==
                         all.link_distances[all.link_offsets[v] + l]);
    }
    BOOST_TEST_REQUIRE(nearest.link_nodes[v] == all.link_nodes[all.link_offsets[v]]);
  }
}

BOOST_AUTO_TEST_CASE(errors) {
  const Mesh mesh = make_icosphere(2);
  BOOST_CHECK_THROW(build_esig(mesh, parameters::esig_neighbors(0)), Parameter_error);
  BOOST_CHECK_THROW(build_esig(mesh, parameters::esig_surface_points(5).esig_neighbors(12)), Parameter_error);
  BOOST_CHECK_THROW(build_esig(Mesh()), Invalid_mesh_error);
  const Esig_graph graph = build_esig(mesh, parameters::esig_surface_points(500));
  std::vector<double> out;
  BOOST_CHECK_THROW(geodesic_distances(graph, 500, out), Parameter_error);
  BOOST_CHECK_THROW(geodesic_voronoi(graph, {1, 600}), Parameter_error);
  BOOST_CHECK_THROW(vertex_geodesic_distances(graph, std::uint32_t(num_vertices(mesh))), Parameter_error);
  BOOST_CHECK_THROW(node_to_vertex_distances(graph, std::vector<double>(3), out), Parameter_error);
}
