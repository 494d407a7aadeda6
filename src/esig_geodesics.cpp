#include <isomatch/esig_geodesics.h>

#include <isomatch/exceptions.h>
#include <isomatch/internal/ball_search.h>
#include <isomatch/internal/mesh_topology.h>
#include <isomatch/internal/point_index.h>
#include <isomatch/internal/quad_heap.h>
#include <isomatch/internal/union_find.h>

#if defined(ISOMATCH_HAS_TBB)
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <utility>

namespace isomatch {
namespace {

using internal::Ball_search;
using internal::Point_index;
using internal::Quad_heap;
using internal::Weighted_graph;

using Vec3 = std::array<double, 3>;

// The constants of the edge rules (doc/geodesics.md). An edge is an outlier when it is longer
// than length_cap_factor min(r_i, r_j): it joins a node to a much sparser one (radii more than
// twice apart) far away, as a lone node at a tip or in a sparse patch of mesh vertices reaches
// over its denser neighbourhood; between nodes of similar radii no SIG edge is that long. An
// edge lies off the surface when the shortest path found along the surface between its nodes
// exceeds surface_stretch |p_i - p_j| + surface_slack min(r_i, r_j), the rule the project's
// prototype measured: a mesh-edge path is about 1.1-1.2 times the straight segment on a regular
// triangulation, and the paths start and end a fraction of a face away from the nodes.
constexpr double length_cap_factor = 3.0;
constexpr double surface_stretch = 1.5;
constexpr double surface_slack = 0.5;
// A mesh vertex that is not a node links to its nearest max(min_links, 4k) nodes: as many
// directions to leave by as a node has edges (about 4k), and at least min_links, below which the
// mapping dominates the error on the sphere (doc/geodesics.md: 10 links give twice the mean error
// and 2.3 times the largest error of 24).
constexpr std::size_t min_links = 24;

double distance(const Vec3& a, const Vec3& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return std::sqrt(x * x + y * y + z * z);
}

Vec3 face_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const double vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
  return {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
}

double norm(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// The straight path from p (on a face) to q (on a face sharing the edge ab with it) once q's face
// is unfolded about ab into the plane of p's face: its length if it crosses the segment ab (it
// is then a path on the surface), +inf otherwise.
double unfolded_distance(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b) {
  const Vec3 ab{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double length = norm(ab);
  if (!(length > 0)) return unreached;
  const Vec3 x{ab[0] / length, ab[1] / length, ab[2] / length};
  auto along = [&](const Vec3& y) { return (y[0] - a[0]) * x[0] + (y[1] - a[1]) * x[1] + (y[2] - a[2]) * x[2]; };
  auto off = [&](const Vec3& y, double t) {
    return norm({y[0] - a[0] - t * x[0], y[1] - a[1] - t * x[1], y[2] - a[2] - t * x[2]});
  };
  const double px = along(p), py = off(p, px), qx = along(q), qy = -off(q, qx);
  const double t = py - qy > 0 ? py / (py - qy) : 0.5;
  const double crossing = px + t * (qx - px);
  if (crossing < 0 || crossing > length) return unreached;
  return std::sqrt((px - qx) * (px - qx) + (py - qy) * (py - qy));
}

// A uniform double in [0, 1) from the 53 high bits: std::uniform_real_distribution is not
// specified bit for bit, and the samples must be the same on every platform for a given seed.
double unit_random(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// ---------------------------------------------------------------------------------------------
// Parallel loops over independent items, deterministic whatever the number of threads (each
// item writes only its own results). `make_scratch()` builds one scratch object per thread.

template <typename Make_scratch, typename Body>
void parallel_blocks(std::size_t count, int threads, Make_scratch&& make_scratch, Body&& body) {
#if defined(ISOMATCH_HAS_TBB)
  if (threads != 1 && count > 256) {
    using Scratch = decltype(make_scratch());
    tbb::enumerable_thread_specific<Scratch> scratch(make_scratch);
    auto loop = [&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 64),
                        [&](const tbb::blocked_range<std::size_t>& r) { body(scratch.local(), r.begin(), r.end()); });
    };
    if (threads > 1) {
      tbb::task_arena arena(threads);
      arena.execute(loop);
    } else {
      loop();
    }
    return;
  }
#endif
  auto scratch = make_scratch();
  body(scratch, std::size_t(0), count);
}

// ---------------------------------------------------------------------------------------------
// The graph of the mesh edges (internal/ball_search.h), for the on-surface test.

Weighted_graph mesh_graph(const internal::Triangle_arrays& mesh) {
  internal::Vertex_adjacency adjacency = internal::vertex_adjacency(mesh);
  Weighted_graph graph;
  graph.offsets = std::move(adjacency.offsets);
  graph.targets = std::move(adjacency.neighbors);
  graph.lengths.resize(graph.targets.size());
  for (std::size_t v = 0; v < graph.size(); ++v)
    for (std::uint32_t a = graph.offsets[v]; a < graph.offsets[v + 1]; ++a)
      graph.lengths[a] = distance(mesh.points[v], mesh.points[graph.targets[a]]);
  return graph;
}

// The cells of the owner vertices (the vertices that some node owns): every mesh vertex belongs
// to its nearest owner along mesh edges.
struct Owner_cells {
  std::vector<std::uint32_t> owner;  // per vertex (`invalid` in a component without owners)
  std::vector<double> distance;      // per vertex: mesh-edge distance to it
};

Owner_cells owner_cells(const Weighted_graph& mesh, const std::vector<std::uint32_t>& owned_offsets) {
  const std::size_t nv = mesh.size();
  Owner_cells cells{std::vector<std::uint32_t>(nv, Esig_graph::invalid), std::vector<double>(nv, unreached)};
  std::vector<std::uint32_t> slot(nv, Quad_heap::absent);
  Quad_heap heap(cells.distance.data(), slot.data());
  // Ties go to the smaller owner, so that the cells do not depend on the processing order.
  auto improve = [&](std::uint32_t v, double d, std::uint32_t owner) {
    if (d < cells.distance[v] || (d == cells.distance[v] && owner < cells.owner[v] && slot[v] != Quad_heap::popped)) {
      cells.distance[v] = d;
      cells.owner[v] = owner;
      heap.push_or_decrease(v);
    }
  };
  for (std::uint32_t v = 0; v < nv; ++v)
    if (owned_offsets[v + 1] > owned_offsets[v]) improve(v, 0.0, v);
  while (!heap.empty()) {
    const std::uint32_t v = heap.pop();
    for (std::uint32_t a = mesh.offsets[v]; a < mesh.offsets[v + 1]; ++a)
      improve(mesh.targets[a], cells.distance[v] + mesh.lengths[a], cells.owner[v]);
  }
  return cells;
}

// Two owners are adjacent when a mesh edge (u, v) joins their cells, at the length of the
// mesh-edge walk owner -> u -> v -> owner (the shortest over such edges). A path in this graph
// is a mesh-edge walk, so its length bounds the mesh-edge distance between its ends from above;
// the owners are much denser than the nodes, so the bound is close.
Weighted_graph owner_graph(const Weighted_graph& mesh, const Owner_cells& cells) {
  struct Arc {
    std::uint32_t from, to;
    double length;
  };
  // Counted before they are stored: grown one at a time, the arcs (16 bytes each) and the
  // graph's arrays doubled up to 4 MB on michael0, each doubling holding old and new at once,
  // and describe runs this beside the spectrum's solve, at its memory peak.
  const auto crosses = [&](std::uint32_t u, std::uint32_t a) {
    const std::uint32_t p = cells.owner[u], q = cells.owner[mesh.targets[a]];
    return p != q && p != Esig_graph::invalid && q != Esig_graph::invalid;
  };
  std::size_t count = 0;
  for (std::uint32_t u = 0; u < mesh.size(); ++u)
    for (std::uint32_t a = mesh.offsets[u]; a < mesh.offsets[u + 1]; ++a) count += crosses(u, a);
  std::vector<Arc> arcs;
  arcs.reserve(count);
  for (std::uint32_t u = 0; u < mesh.size(); ++u)
    for (std::uint32_t a = mesh.offsets[u]; a < mesh.offsets[u + 1]; ++a) {
      const std::uint32_t v = mesh.targets[a];
      if (crosses(u, a))
        arcs.push_back({cells.owner[u], cells.owner[v], cells.distance[u] + mesh.lengths[a] + cells.distance[v]});
    }
  std::sort(arcs.begin(), arcs.end(), [](const Arc& x, const Arc& y) {
    return std::tie(x.from, x.to, x.length) < std::tie(y.from, y.to, y.length);
  });
  // Of the arcs between two owners, the shortest (the first in this order).
  arcs.erase(std::unique(arcs.begin(), arcs.end(),
                         [](const Arc& x, const Arc& y) { return x.from == y.from && x.to == y.to; }),
             arcs.end());
  Weighted_graph graph;
  graph.offsets.assign(mesh.size() + 1, 0);
  graph.targets.reserve(arcs.size());
  graph.lengths.reserve(arcs.size());
  for (const Arc& arc : arcs) {
    graph.targets.push_back(arc.to);
    graph.lengths.push_back(arc.length);
    ++graph.offsets[arc.from + 1];
  }
  std::partial_sum(graph.offsets.begin(), graph.offsets.end(), graph.offsets.begin());
  return graph;
}

// ---------------------------------------------------------------------------------------------
// Surface sampling

struct Surface_sample {
  std::uint32_t face;
  Vec3 barycentric;
};

// `count` points spread evenly over the surface: uniform random candidates (faces by area,
// uniform barycentric position), `oversampling` times more than needed, thinned by weighted
// sample elimination (Yuksel 2015): repeatedly drop the candidate most crowded by its neighbours
// within 2 r_max. Plain random points leave holes about twice the mean spacing wide, and the
// nodes around a hole carry the distances of every vertex in it; the thinned set covers the
// surface about as evenly as a Poisson-disk set. Candidates on the two sides of a thin part
// (normals more than 90 degrees apart) do not crowd each other, so thin parts keep their share.
/// Sample elimination's candidates: `m` uniform random points (faces by area, uniform
/// barycentric position), with their positions and the normals of their faces.
struct Surface_candidates {
  std::vector<Surface_sample> samples;
  std::vector<Vec3> positions, normals;
};

Surface_candidates random_surface_points(const internal::Triangle_arrays& mesh,
                                         const std::vector<double>& cumulative_area, std::size_t m,
                                         std::uint64_t seed) {
  const std::size_t nf = mesh.number_of_faces();
  const double total_area = cumulative_area.back();
  std::mt19937_64 rng(seed);
  Surface_candidates c{std::vector<Surface_sample>(m), std::vector<Vec3>(m), std::vector<Vec3>(m)};
  for (std::size_t s = 0; s < m; ++s) {
    const double u = unit_random(rng) * total_area;
    auto f = static_cast<std::uint32_t>(std::upper_bound(cumulative_area.begin(), cumulative_area.end(), u) -
                                        cumulative_area.begin());
    f = std::min<std::uint32_t>(f, static_cast<std::uint32_t>(nf - 1));
    // sqrt of the first variable undoes the density towards the apex.
    const double r1 = std::sqrt(unit_random(rng)), r2 = unit_random(rng);
    c.samples[s] = {f, {1 - r1, r1 * (1 - r2), r1 * r2}};
    const auto& t = mesh.triangles[f];
    const Vec3 &a = mesh.points[t[0]], &b = mesh.points[t[1]], &p = mesh.points[t[2]];
    for (int x = 0; x < 3; ++x)
      c.positions[s][x] = c.samples[s].barycentric[0] * a[x] + c.samples[s].barycentric[1] * b[x] +
                          c.samples[s].barycentric[2] * p[x];
    c.normals[s] = face_normal(a, b, p);
  }
  return c;
}

/// For each candidate, its neighbours within `cell` = 2 r_max that face the same way (normals
/// less than 90 degrees apart) with Yuksel's weight (1 - max(d, r_min) / cell)^8, sorted by
/// neighbour. The search goes through a uniform grid of that cell size: the candidates sorted by
/// cell (x, y, z) with z fastest, so that the three cells along z next to a query are one range.
std::vector<std::vector<std::pair<std::uint32_t, double>>> elimination_neighbours(const Surface_candidates& c,
                                                                                  double cell, double r_min,
                                                                                  int threads) {
  const std::size_t m = c.positions.size();
  Vec3 low = c.positions[0], high = c.positions[0];
  for (const Vec3& p : c.positions)
    for (int x = 0; x < 3; ++x) {
      low[x] = std::min(low[x], p[x]);
      high[x] = std::max(high[x], p[x]);
    }
  std::int64_t dims[3];
  for (int x = 0; x < 3; ++x) dims[x] = static_cast<std::int64_t>((high[x] - low[x]) / cell) + 1;
  auto cell_of = [&](const Vec3& p, int x) {
    return std::min<std::int64_t>(dims[x] - 1, static_cast<std::int64_t>((p[x] - low[x]) / cell));
  };
  auto key_of = [&](std::int64_t cx, std::int64_t cy, std::int64_t cz) { return (cx * dims[1] + cy) * dims[2] + cz; };
  std::vector<std::pair<std::int64_t, std::uint32_t>> grid(m);
  for (std::uint32_t s = 0; s < m; ++s)
    grid[s] = {key_of(cell_of(c.positions[s], 0), cell_of(c.positions[s], 1), cell_of(c.positions[s], 2)), s};
  std::sort(grid.begin(), grid.end());
  std::vector<std::vector<std::pair<std::uint32_t, double>>> near(m);
  parallel_blocks(
      m, threads, [] { return 0; },
      [&](int, std::size_t begin, std::size_t end) {
        for (auto i = static_cast<std::uint32_t>(begin); i < end; ++i) {
          const Vec3& p = c.positions[i];
          const std::int64_t cx = cell_of(p, 0), cy = cell_of(p, 1), cz = cell_of(p, 2);
          for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, dims[0] - 1); ++x)
            for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, dims[1] - 1); ++y) {
              const std::int64_t first = key_of(x, y, std::max<std::int64_t>(cz - 1, 0));
              const std::int64_t last = key_of(x, y, std::min(cz + 1, dims[2] - 1));
              auto it = std::lower_bound(grid.begin(), grid.end(), std::make_pair(first, std::uint32_t(0)));
              for (; it != grid.end() && it->first <= last; ++it) {
                const std::uint32_t j = it->second;
                const Vec3 &ni = c.normals[i], &nj = c.normals[j];
                if (j == i || ni[0] * nj[0] + ni[1] * nj[1] + ni[2] * nj[2] <= 0) continue;
                // Distances as multiples of cell / 2^24: a rigid motion or a scaling changes them
                // by a few ulps, which must not reorder the eliminations, so the weights are
                // computed from the rounded ratio and come out equal to the bit.
                const double ratio = std::round(distance(p, c.positions[j]) / cell * 16777216.0) / 16777216.0;
                if (ratio > 1) continue;
                const double x_ = 1 - std::max(ratio, r_min / cell), x2 = x_ * x_, x4 = x2 * x2;
                near[i].emplace_back(j, x4 * x4);
              }
            }
        }
      });
  for (auto& list : near) std::sort(list.begin(), list.end());
  return near;
}

/// Eliminates the heaviest candidate until `count` remain: a max-heap on the weights, kept as a
/// min-heap on their negatives (a removal only lowers its neighbours' weights). The weights are
/// sums in the order of the candidates' generation, recomputed after each change, so that equal
/// weights (two candidates left with only each other) are equal to the bit and the choice
/// between them does not depend on the coordinates (rigid motions give the same samples).
/// Returns, per candidate, whether it was kept.
std::vector<char> eliminate(const std::vector<std::vector<std::pair<std::uint32_t, double>>>& near,
                            std::size_t count) {
  const std::size_t m = near.size();
  std::vector<double> negative_weight(m, 0.0);
  std::vector<std::uint32_t> slot(m, Quad_heap::absent);
  auto weigh = [&](std::uint32_t i) {
    double w = 0;
    for (const auto& [j, wij] : near[i])
      if (slot[j] != Quad_heap::popped) w += wij;
    negative_weight[i] = -w;
  };
  for (std::uint32_t i = 0; i < m; ++i) weigh(i);
  Quad_heap heap(negative_weight.data(), slot.data());
  for (std::uint32_t i = 0; i < m; ++i) heap.push_or_decrease(i);
  for (std::size_t remaining = m; remaining > count; --remaining) {
    const std::uint32_t i = heap.pop();
    for (const auto& neighbor : near[i]) {
      const std::uint32_t j = neighbor.first;
      if (slot[j] == Quad_heap::popped) continue;
      weigh(j);
      heap.increase(j);
    }
  }
  std::vector<char> kept(m);
  for (std::size_t s = 0; s < m; ++s) kept[s] = slot[s] != Quad_heap::popped;
  return kept;
}

std::vector<Surface_sample> sample_surface(const internal::Triangle_arrays& mesh,
                                           const std::vector<double>& cumulative_area, std::size_t count,
                                           std::uint64_t seed, int threads) {
  constexpr std::size_t oversampling = 4;
  constexpr double beta = 0.65, gamma = 1.5;  // Yuksel's weight limiting; his alpha = 8 is below
  if (count == 0) return {};
  const std::size_t m = oversampling * count;
  if (m >= Esig_graph::invalid) throw Parameter_error("esig_surface_points: too many points");
  const Surface_candidates candidates = random_surface_points(mesh, cumulative_area, m, seed);
  const double r_max = std::sqrt(cumulative_area.back() / (2 * std::sqrt(3.0) * static_cast<double>(count)));
  const double r_min = r_max * beta * (1 - std::pow(static_cast<double>(count) / static_cast<double>(m), gamma));
  const std::vector<char> kept = eliminate(elimination_neighbours(candidates, 2 * r_max, r_min, threads), count);

  // Numbered by face, then in order of generation: nodes on nearby faces get near indices
  // (meshes list their faces with locality, which keeps the searches in cache), and unlike a
  // numbering by coordinates it does not change under rigid motions.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order;
  order.reserve(count);
  for (std::uint32_t s = 0; s < m; ++s)
    if (kept[s]) order.emplace_back(candidates.samples[s].face, s);
  std::sort(order.begin(), order.end());
  std::vector<Surface_sample> samples;
  samples.reserve(count);
  for (const auto& entry : order) samples.push_back(candidates.samples[entry.second]);
  return samples;
}

// ---------------------------------------------------------------------------------------------
// The Dijkstra kernel on the eSIG: the 4-ary heap (internal/quad_heap.h), each node pushed once, its slot array
// doubling as the settled flag. With labels it also carries the source of each node, ties going
// to the smaller label. It relaxes only strict improvements of the distances it is given, which
// makes one kernel serve fresh searches (distances at +inf) and the incremental Voronoi update
// (distances of the existing diagram).

template <bool Labels>
class Esig_search {
 public:
  Esig_search(const Esig_graph::Graph& graph, double* distance, std::uint32_t* label)
      : m_graph(graph),
        m_distance(distance),
        m_label(label),
        m_slot(boost::num_vertices(graph), Quad_heap::absent),
        m_heap(distance, m_slot.data()) {}
  Esig_search(const Esig_search&) = delete;  // the heap points into the slot array
  Esig_search& operator=(const Esig_search&) = delete;

  void seed(node_index v, double d, std::uint32_t label) { improve(v, d, label); }

  // Settles nodes in increasing distance; stops beyond `bound` or when visit(node) returns false.
  // Nodes left in the heap keep tentative distances; `discard_tentative` resets them.
  template <typename Visit>
  void run(double bound, Visit&& visit) {
    while (!m_heap.empty()) {
      const node_index u = m_heap.top();
      const double du = m_distance[u];
      if (du > bound) break;
      m_heap.pop();
      if (!visit(u)) break;
      const std::uint32_t lu = Labels ? m_label[u] : 0;
      for (auto [e, end] = boost::out_edges(u, m_graph); e != end; ++e)
        improve(boost::target(*e, m_graph), du + m_graph[*e].weight, lu);
    }
  }

  void discard_tentative() {
    for (node_index v : m_heap.items()) {
      m_distance[v] = unreached;
      if (Labels) m_label[v] = Esig_graph::invalid;
      m_slot[v] = Quad_heap::absent;
    }
    m_heap.clear();
  }

 private:
  // A settled node never improves (its distance is at most that of the node being expanded), so
  // only a tie has to look at the slot.
  void improve(node_index v, double d, std::uint32_t label) {
    if (d < m_distance[v]) {
      m_distance[v] = d;
      if (Labels) m_label[v] = label;
      m_heap.push_or_decrease(v);
    } else if (Labels && d == m_distance[v] && label < m_label[v] && m_slot[v] < Quad_heap::popped) {
      m_label[v] = label;  // a tie: the smaller label wins while v is still open
    }
  }

  const Esig_graph::Graph& m_graph;
  double* m_distance;
  std::uint32_t* m_label;
  std::vector<std::uint32_t> m_slot;
  Quad_heap m_heap;
};

void check_node(const Esig_graph& graph, node_index node, const char* what) {
  if (node >= graph.number_of_nodes())
    throw Parameter_error(std::string(what) + ": node " + std::to_string(node) + " is not a node of the eSIG (" +
                          std::to_string(graph.number_of_nodes()) + " nodes)");
}

void check_vertex(const Esig_graph& graph, std::uint32_t vertex, const char* what) {
  if (vertex >= graph.number_of_mesh_vertices())
    throw Parameter_error(std::string(what) + ": vertex " + std::to_string(vertex) + " is not a vertex of the mesh (" +
                          std::to_string(graph.number_of_mesh_vertices()) + " vertices)");
}

// ---------------------------------------------------------------------------------------------
// build_esig, phase by phase (doc/geodesics.md): nodes on the surface, their owners among the mesh
// vertices, spheres of influence, candidate edges, the on-surface test, the graph, the links from
// the mesh vertices.
// ---------------------------------------------------------------------------------------------

/// The first incident face of every vertex. Isolated vertices have no place on the surface (no
/// face to locate a node, no mesh path): refused, as indices out of range.
std::vector<std::uint32_t> incident_faces(const internal::Triangle_arrays& mesh) {
  const std::size_t nv = mesh.number_of_vertices();
  const std::size_t nf = mesh.number_of_faces();
  std::vector<std::uint32_t> incident_face(nv, Esig_graph::invalid);
  for (std::uint32_t f = 0; f < nf; ++f)
    for (std::uint32_t c : mesh.triangles[f]) {
      if (c >= nv) throw Invalid_mesh_error("mesh: face " + std::to_string(f) + " has a vertex index out of range");
      if (incident_face[c] == Esig_graph::invalid) incident_face[c] = f;
    }
  for (std::size_t v = 0; v < nv; ++v)
    if (incident_face[v] == Esig_graph::invalid)
      throw Invalid_mesh_error("mesh: vertex " + std::to_string(v) + " is isolated (no incident face)");
  return incident_face;
}

/// The running sum of the face areas, which area-uniform sampling draws from.
std::vector<double> cumulative_face_areas(const internal::Triangle_arrays& mesh) {
  std::vector<double> cumulative_area(mesh.number_of_faces());
  double total_area = 0;
  for (std::size_t f = 0; f < mesh.number_of_faces(); ++f) {
    const auto& t = mesh.triangles[f];
    total_area += 0.5 * norm(face_normal(mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]]));
    cumulative_area[f] = total_area;
  }
  if (!(total_area > 0) || !std::isfinite(total_area))
    throw Invalid_mesh_error("mesh: the surface area is zero or not finite, cannot sample it");
  return cumulative_area;
}

/// The nodes of `graph`: the mesh vertices (if wanted), then the surface samples, then one node
/// at the centre of the largest face of every mesh component that no sample fell on (it would
/// have no distances at all). Returns the number of mesh components.
std::size_t place_nodes(const internal::Triangle_arrays& mesh, const Esig_options& options,
                        const std::vector<std::uint32_t>& incident_face, const std::vector<double>& cumulative_area,
                        Esig_graph& graph) {
  const std::size_t nv = mesh.number_of_vertices();
  auto add_node = [&](std::uint32_t face, const Vec3& b, std::uint32_t vertex) {
    const auto& t = mesh.triangles[face];
    Vec3 p;
    for (int a = 0; a < 3; ++a)
      p[a] = b[0] * mesh.points[t[0]][a] + b[1] * mesh.points[t[1]][a] + b[2] * mesh.points[t[2]][a];
    graph.positions.push_back(vertex == Esig_graph::invalid ? p : mesh.points[vertex]);
    graph.faces.push_back(face);
    graph.barycentric.push_back(b);
    graph.vertices.push_back(vertex);
  };
  graph.vertex_nodes.assign(nv, Esig_graph::invalid);
  if (options.esig_use_mesh_vertices)
    for (std::uint32_t v = 0; v < nv; ++v) {
      const auto& t = mesh.triangles[incident_face[v]];
      add_node(incident_face[v], {t[0] == v ? 1.0 : 0.0, t[1] == v ? 1.0 : 0.0, t[2] == v ? 1.0 : 0.0}, v);
      graph.vertex_nodes[v] = v;
    }
  for (const Surface_sample& sample : sample_surface(mesh, cumulative_area, options.esig_surface_points,
                                                     options.random_seed, options.number_of_threads))
    add_node(sample.face, sample.barycentric, Esig_graph::invalid);

  std::size_t mesh_components = 0;
  const std::vector<std::uint32_t> component = internal::connected_components(mesh, &mesh_components);
  std::vector<char> covered(mesh_components, 0);
  for (std::uint32_t f : graph.faces) covered[component[mesh.triangles[f][0]]] = 1;
  std::vector<std::uint32_t> largest_face(mesh_components, Esig_graph::invalid);
  std::vector<double> largest_area(mesh_components, -1);
  for (std::uint32_t f = 0; f < mesh.number_of_faces(); ++f) {
    const std::uint32_t c = component[mesh.triangles[f][0]];
    const double area = cumulative_area[f] - (f > 0 ? cumulative_area[f - 1] : 0.0);
    if (!covered[c] && area > largest_area[c]) {
      largest_area[c] = area;
      largest_face[c] = f;
    }
  }
  for (std::size_t c = 0; c < mesh_components; ++c)
    if (!covered[c]) add_node(largest_face[c], {1.0 / 3, 1.0 / 3, 1.0 / 3}, Esig_graph::invalid);
  return mesh_components;
}

/// The owners of the nodes: the mesh vertices through which a node enters the mesh-edge graph (a
/// vertex node itself, a sample the corners of its face), with their distances, and the inverse.
struct Node_owners {
  std::vector<std::uint32_t> offsets, owners;       // node i: owners[offsets[i] .. offsets[i + 1])
  std::vector<double> offset;                       // |p_i - owner|, per entry of `owners`
  std::vector<std::uint32_t> owned_offsets, owned;  // vertex v: the nodes it owns

  /// |p_node - vertex| for an owner `vertex` of `node`, unreached for any other vertex.
  double offset_of(node_index node, std::uint32_t vertex) const {
    for (std::uint32_t o = offsets[node]; o < offsets[node + 1]; ++o)
      if (owners[o] == vertex) return offset[o];
    return unreached;
  }
};

Node_owners node_owners(const internal::Triangle_arrays& mesh, const Esig_graph& graph) {
  const std::size_t n = graph.number_of_nodes();
  Node_owners result;
  result.offsets.assign(n + 1, 0);
  result.owners.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    if (graph.vertices[i] != Esig_graph::invalid)
      result.owners.push_back(graph.vertices[i]);
    else
      result.owners.insert(result.owners.end(), mesh.triangles[graph.faces[i]].begin(),
                           mesh.triangles[graph.faces[i]].end());
    result.offsets[i + 1] = static_cast<std::uint32_t>(result.owners.size());
  }
  result.owned_offsets.assign(mesh.number_of_vertices() + 1, 0);
  result.owned.resize(result.owners.size());
  for (std::uint32_t v : result.owners) ++result.owned_offsets[v + 1];
  std::partial_sum(result.owned_offsets.begin(), result.owned_offsets.end(), result.owned_offsets.begin());
  std::vector<std::uint32_t> fill(result.owned_offsets.begin(), result.owned_offsets.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t o = result.offsets[i]; o < result.offsets[i + 1]; ++o)
      result.owned[fill[result.owners[o]]++] = i;
  result.offset.resize(result.owners.size());
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t o = result.offsets[i]; o < result.offsets[i + 1]; ++o)
      result.offset[o] = distance(graph.positions[i], mesh.points[result.owners[o]]);
  return result;
}

/// Spheres of influence: the radius of node i is its distance to its k-th nearest node.
void spheres_of_influence(const Point_index& index, std::size_t k, int threads, Esig_graph& graph) {
  const std::size_t n = graph.number_of_nodes();
  graph.radii.resize(n);
  parallel_blocks(
      n, threads, [] { return 0; },
      [&](int, std::size_t begin, std::size_t end) {
        for (auto i = static_cast<std::uint32_t>(begin); i < end; ++i) graph.radii[i] = index.kth_neighbor_distance(i, k);
      });
  std::vector<double> sorted = graph.radii;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  graph.statistics.median_radius = sorted[n / 2];
}

struct Candidate_edge {
  std::uint32_t other;
  double length;
};

/// The SIG edges |p_i - p_j| <= r_i + r_j that are no outliers, listed at their endpoint of
/// larger radius: |p_i - p_j| <= r_i + r_j <= 2 max(r_i, r_j), so searching the ball of radius
/// 2 r_i around each node finds every edge from that endpoint, once.
std::vector<std::vector<Candidate_edge>> candidate_edges(const Point_index& index, int threads, Esig_graph& graph) {
  const std::size_t n = graph.number_of_nodes();
  std::vector<std::vector<Candidate_edge>> candidates(n);
  std::vector<std::size_t> long_edges(n, 0);
  parallel_blocks(
      n, threads, [] { return std::vector<std::uint32_t>(); },
      [&](std::vector<std::uint32_t>& ball, std::size_t begin, std::size_t end) {
        for (auto i = static_cast<std::uint32_t>(begin); i < end; ++i) {
          const double ri = graph.radii[i];
          index.ball(i, 2 * ri, ball);
          for (std::uint32_t j : ball) {
            const double rj = graph.radii[j];
            if (j == i || rj > ri || (rj == ri && j < i)) continue;
            const double d = distance(graph.positions[i], graph.positions[j]);
            if (!(d <= ri + rj)) continue;
            if (d > length_cap_factor * std::min(ri, rj))
              ++long_edges[i];
            else
              candidates[i].push_back({j, d});
          }
        }
      });
  for (std::size_t i = 0; i < n; ++i) {
    graph.statistics.long_edges += long_edges[i];
    graph.statistics.candidate_edges += long_edges[i] + candidates[i].size();
  }
  return candidates;
}

/// The on-surface test of the edges found from node i: U, the length of a path along the surface
/// from p_i to p_j, must be at most surface_stretch |p_i - p_j| + surface_slack min(r_i, r_j).
/// U is the shortest of: the segment itself if both nodes lie on one face; the segment unfolded
/// across the edge of two adjacent faces if it crosses it; and the walks from p_i to an owner of
/// i, along mesh edges to an owner of j, and on to p_j. Walks are searched first in the owner
/// graph (an upper bound, cheap: it confirms almost every edge), then exactly for the edges left,
/// by an A* search along mesh edges towards their nodes, which explores about the ellipse of
/// walks shorter than the threshold instead of the whole ball. Returns, per candidate, whether
/// it passed.
std::vector<std::vector<char>> confirm_on_surface(const internal::Triangle_arrays& mesh, const Esig_graph& graph,
                                                  const std::vector<std::vector<Candidate_edge>>& candidates,
                                                  const Node_owners& owners, const Weighted_graph& mesh_edges,
                                                  const Weighted_graph& owner_edges, int threads) {
  const std::size_t n = graph.number_of_nodes();
  // The segment within a face or across a shared edge, for nodes on neighbouring faces.
  auto direct_path = [&](node_index i, node_index j) {
    const auto& fi = mesh.triangles[graph.faces[i]];
    const auto& fj = mesh.triangles[graph.faces[j]];
    if (graph.faces[i] == graph.faces[j]) return distance(graph.positions[i], graph.positions[j]);
    std::uint32_t shared[3], count = 0;
    for (std::uint32_t a : fi)
      if (a == fj[0] || a == fj[1] || a == fj[2]) shared[count++] = a;
    if (count != 2) return unreached;
    return unfolded_distance(graph.positions[i], graph.positions[j], mesh.points[shared[0]], mesh.points[shared[1]]);
  };
  std::vector<std::vector<char>> confirmed(n);
  struct Check_scratch {
    Check_scratch(const Weighted_graph& owner_edges, const Weighted_graph& mesh_edges, std::size_t n)
        : owner_ball(owner_edges), mesh_ball(mesh_edges), slot(n, Esig_graph::invalid) {}
    Ball_search owner_ball, mesh_ball;
    std::vector<std::uint32_t> slot;  // per node: its index among the edges of the node tested
    std::vector<double> threshold;
    std::vector<Vec3> targets;  // positions of the nodes left to the exact test
  };
  parallel_blocks(
      n, threads, [&] { return std::make_shared<Check_scratch>(owner_edges, mesh_edges, n); },
      [&](std::shared_ptr<Check_scratch>& scratch, std::size_t begin, std::size_t end) {
        std::vector<std::uint32_t>& slot = scratch->slot;
        std::vector<double>& threshold = scratch->threshold;
        std::vector<Vec3>& targets = scratch->targets;
        for (auto i = static_cast<std::uint32_t>(begin); i < end; ++i) {
          const std::vector<Candidate_edge>& edges = candidates[i];
          if (edges.empty()) continue;
          std::vector<char>& ok = confirmed[i];
          ok.assign(edges.size(), 0);
          threshold.resize(edges.size());
          std::size_t pending = 0;
          double bound = 0;
          for (std::uint32_t c = 0; c < edges.size(); ++c) {
            const std::uint32_t j = edges[c].other;
            slot[j] = c;
            threshold[c] = surface_stretch * edges[c].length + surface_slack * std::min(graph.radii[i], graph.radii[j]);
            if (direct_path(i, j) <= threshold[c]) {
              ok[c] = 1;
            } else {
              ++pending;
              bound = std::max(bound, threshold[c]);
            }
          }
          // A walk that reaches owner b of node j at distance d has length d + |b - p_j|.
          auto arrive = [&](std::uint32_t vertex, double d) {
            for (std::uint32_t a = owners.owned_offsets[vertex]; a < owners.owned_offsets[vertex + 1]; ++a) {
              const node_index j = owners.owned[a];
              const std::uint32_t c = slot[j];
              if (c != Esig_graph::invalid && !ok[c] && d + owners.offset_of(j, vertex) <= threshold[c]) {
                ok[c] = 1;
                --pending;
              }
            }
            return pending > 0;
          };
          const std::uint32_t* seeds = owners.owners.data() + owners.offsets[i];
          const double* seed_distances = owners.offset.data() + owners.offsets[i];
          const std::size_t number_of_seeds = owners.offsets[i + 1] - owners.offsets[i];
          if (pending > 0) scratch->owner_ball.run(seeds, seed_distances, number_of_seeds, bound, arrive);
          if (pending > 0) {
            double exact_bound = 0;
            targets.clear();
            for (std::uint32_t c = 0; c < edges.size(); ++c)
              if (!ok[c]) {
                exact_bound = std::max(exact_bound, threshold[c]);
                targets.push_back(graph.positions[edges[c].other]);
              }
            // |v - p_j| is at most any walk from v to p_j and changes by at most the length of a
            // mesh edge along one: a consistent A* heuristic.
            auto to_targets = [&](std::uint32_t v) {
              const Vec3& p = mesh.points[v];
              double h2 = unreached;
              for (const Vec3& t : targets) {
                const double x = p[0] - t[0], y = p[1] - t[1], z = p[2] - t[2];
                h2 = std::min(h2, x * x + y * y + z * z);
              }
              return std::sqrt(h2);
            };
            scratch->mesh_ball.run(seeds, seed_distances, number_of_seeds, exact_bound, to_targets, arrive);
          }
          for (const Candidate_edge& edge : edges) slot[edge.other] = Esig_graph::invalid;
        }
      });
  return confirmed;
}

/// The graph of the confirmed edges (both arcs of each), joined into one component per mesh
/// component where the on-surface test split one: nodes that share an owner, and the nodes of
/// adjacent owners, are neighbours on the surface, and these relations join all the nodes of a
/// mesh component (every vertex is in some owner's cell), so extra components are joined by such
/// links between them.
void connect_nodes(const std::vector<std::vector<Candidate_edge>>& candidates,
                   const std::vector<std::vector<char>>& confirmed, const Node_owners& owners,
                   const Weighted_graph& owner_edges, std::size_t mesh_components, Esig_graph& graph) {
  const std::size_t n = graph.number_of_nodes();
  const std::size_t nv = owners.owned_offsets.size() - 1;
  std::vector<std::vector<std::pair<node_index, double>>> rows(n);
  internal::Union_find sets(n);
  std::size_t components = n;
  auto add_edge = [&](node_index a, node_index b, double length) {
    rows[a].emplace_back(b, length);
    rows[b].emplace_back(a, length);
    if (sets.unite(a, b)) --components;
  };
  for (node_index i = 0; i < n; ++i)
    for (std::size_t c = 0; c < candidates[i].size(); ++c) {
      if (confirmed[i][c])
        add_edge(i, candidates[i][c].other, candidates[i][c].length);
      else
        ++graph.statistics.off_surface_edges;
    }
  if (components > mesh_components) {
    auto link = [&](node_index a, node_index b) {
      if (sets.find(a) == sets.find(b)) return;
      add_edge(a, b, distance(graph.positions[a], graph.positions[b]));
      ++graph.statistics.repair_links;
    };
    for (std::uint32_t o = 0; o < nv; ++o) {
      if (owners.owned_offsets[o] == owners.owned_offsets[o + 1]) continue;
      const node_index a = owners.owned[owners.owned_offsets[o]];
      for (std::uint32_t x = owners.owned_offsets[o] + 1; x < owners.owned_offsets[o + 1]; ++x)
        link(a, owners.owned[x]);
      for (std::uint32_t e = owner_edges.offsets[o]; e < owner_edges.offsets[o + 1]; ++e)
        link(a, owners.owned[owners.owned_offsets[owner_edges.targets[e]]]);
    }
  }
  graph.statistics.components = components;

  std::vector<std::pair<node_index, node_index>> arcs;
  std::vector<Esig_edge> weights;
  std::size_t total = 0;
  for (const auto& row : rows) total += row.size();
  arcs.reserve(total);
  weights.reserve(total);
  for (node_index a = 0; a < n; ++a) {
    std::sort(rows[a].begin(), rows[a].end());
    for (const auto& [b, length] : rows[a]) {
      arcs.emplace_back(a, b);
      weights.push_back({length});
    }
    std::vector<std::pair<node_index, double>>().swap(rows[a]);
  }
  // The edge count given: without it Boost 1.74 grows the graph's target and property arrays one
  // edge at a time (it computes the count of a random-access range but reserves the argument),
  // 19 reallocations of each on michael0, old and new array alive at each.
  graph.graph = Esig_graph::Graph(boost::edges_are_sorted, arcs.begin(), arcs.end(), weights.begin(), n, total);
}

/// Links from mesh vertices to nodes, by the rule of the edges: a node is a candidate for vertex
/// v when a walk from v to it (mesh edges to the owner of v's cell, an owner-graph path to an
/// owner of the node, the segment to the node) is at most surface_stretch |v - p| +
/// surface_slack r of the node; v links to its `links` nearest candidates in space, nearest
/// first (the first is the same for any `links`: the pairs (distance, node) are ordered the
/// same way for the partial sort). Vertices of one owner cell share the search from that
/// owner, up to twice the median radius (which holds about 4k nodes).
void link_vertices(const internal::Triangle_arrays& mesh, const Node_owners& owners, const Owner_cells& cells,
                   const Weighted_graph& owner_edges, std::size_t links, int threads, Esig_graph& graph) {
  const std::size_t nv = mesh.number_of_vertices();
  const std::size_t n = graph.number_of_nodes();
  const double link_reach = 2 * graph.statistics.median_radius;
  std::vector<std::uint32_t> cell_offsets(nv + 1, 0), cell_vertices(nv);
  for (std::uint32_t v = 0; v < nv; ++v)
    if (cells.owner[v] != Esig_graph::invalid) ++cell_offsets[cells.owner[v] + 1];
  std::partial_sum(cell_offsets.begin(), cell_offsets.end(), cell_offsets.begin());
  {
    std::vector<std::uint32_t> fill(cell_offsets.begin(), cell_offsets.end() - 1);
    for (std::uint32_t v = 0; v < nv; ++v)
      if (cells.owner[v] != Esig_graph::invalid) cell_vertices[fill[cells.owner[v]]++] = v;
  }
  std::vector<std::uint32_t> link_count(nv, 0);
  std::vector<node_index> link_nodes(nv * links);
  std::vector<double> link_distances(nv * links);
  struct Link_scratch {
    Link_scratch(const Weighted_graph& owner_edges, std::size_t n) : ball(owner_edges), walk(n, unreached) {}
    Ball_search ball;
    std::vector<double> walk;  // per node: shortest walk found from the cell's owner to its owners
    std::vector<node_index> reached;
    std::vector<std::pair<double, node_index>> pool;
  };
  parallel_blocks(
      nv, threads, [&] { return std::make_shared<Link_scratch>(owner_edges, n); },
      [&](std::shared_ptr<Link_scratch>& scratch, std::size_t begin, std::size_t end) {
        std::vector<double>& walk = scratch->walk;
        std::vector<node_index>& reached = scratch->reached;
        std::vector<std::pair<double, node_index>>& pool = scratch->pool;
        for (auto o = static_cast<std::uint32_t>(begin); o < end; ++o) {
          if (cell_offsets[o] == cell_offsets[o + 1]) continue;
          scratch->ball.run(&o, nullptr, 1, link_reach, [&](std::uint32_t owner, double d) {
            for (std::uint32_t a = owners.owned_offsets[owner]; a < owners.owned_offsets[owner + 1]; ++a) {
              const node_index c = owners.owned[a];
              if (walk[c] == unreached) reached.push_back(c);
              walk[c] = std::min(walk[c], d + owners.offset_of(c, owner));
            }
            return true;
          });
          for (std::uint32_t x = cell_offsets[o]; x < cell_offsets[o + 1]; ++x) {
            const std::uint32_t v = cell_vertices[x];
            pool.clear();
            if (graph.vertex_nodes[v] != Esig_graph::invalid) {
              pool.emplace_back(0.0, graph.vertex_nodes[v]);
            } else {
              double fallback = unreached;
              node_index fallback_node = Esig_graph::invalid;
              for (node_index c : reached) {
                const double along = cells.distance[v] + walk[c];
                const double straight = distance(mesh.points[v], graph.positions[c]);
                if (along <= surface_stretch * straight + surface_slack * graph.radii[c])
                  pool.emplace_back(straight, c);
                else if (along < fallback) {
                  fallback = along;
                  fallback_node = c;
                }
              }
              // The nodes of the vertex's own owner always qualify on a sane mesh; on a
              // degenerate one keep the node nearest along the walk.
              if (pool.empty() && fallback_node != Esig_graph::invalid)
                pool.emplace_back(distance(mesh.points[v], graph.positions[fallback_node]), fallback_node);
            }
            const std::size_t keep = std::min(links, pool.size());
            std::nth_element(pool.begin(), pool.begin() + (keep - (keep > 0)), pool.end());
            std::sort(pool.begin(), pool.begin() + keep);
            link_count[v] = static_cast<std::uint32_t>(keep);
            for (std::size_t l = 0; l < keep; ++l) {
              link_distances[v * links + l] = pool[l].first;
              link_nodes[v * links + l] = pool[l].second;
            }
          }
          for (node_index c : reached) walk[c] = unreached;
          reached.clear();
        }
      });
  // The rows of `links` slots become the compressed rows in place (row v moves down to
  // link_offsets[v] <= v * links, so rows moved in increasing order never overwrite one still to
  // move): no second copy of the links (12 MB for michael0) while the spectrum is at its peak.
  graph.link_offsets.assign(nv + 1, 0);
  for (std::size_t v = 0; v < nv; ++v) graph.link_offsets[v + 1] = graph.link_offsets[v] + link_count[v];
  for (std::size_t v = 0; v < nv; ++v) {
    const std::size_t from = v * links, to = graph.link_offsets[v];
    if (from == to) continue;
    std::copy(link_nodes.begin() + from, link_nodes.begin() + from + link_count[v], link_nodes.begin() + to);
    std::copy(link_distances.begin() + from, link_distances.begin() + from + link_count[v], link_distances.begin() + to);
  }
  link_nodes.resize(graph.link_offsets[nv]);
  link_distances.resize(graph.link_offsets[nv]);
  graph.link_nodes = std::move(link_nodes);
  graph.link_distances = std::move(link_distances);
}

}  // namespace

// =============================================================================================
// build_esig
// =============================================================================================
namespace internal {

Esig_graph build_esig(const Triangle_arrays& mesh, const Esig_options& options) {
  if (options.esig_neighbors < 1)
    throw Parameter_error("esig_neighbors must be at least 1 (got " + std::to_string(options.esig_neighbors) + ")");
  if (options.number_of_threads < 0)
    throw Parameter_error("number_of_threads must be at least 0 (got " + std::to_string(options.number_of_threads) +
                          ")");
  if (mesh.number_of_faces() == 0) throw Invalid_mesh_error("mesh: no face, cannot sample the surface");
  if (mesh.number_of_vertices() >= Esig_graph::invalid) throw Invalid_mesh_error("mesh: too many vertices");
  const std::size_t k = static_cast<std::size_t>(options.esig_neighbors);
  const int threads = options.number_of_threads;

  // === Nodes on the surface
  Esig_graph graph;
  const std::vector<std::uint32_t> incident_face = incident_faces(mesh);
  const std::vector<double> cumulative_area = cumulative_face_areas(mesh);
  const std::size_t mesh_components = place_nodes(mesh, options, incident_face, cumulative_area, graph);
  const std::size_t n = graph.number_of_nodes();
  if (n < k + 1)
    throw Parameter_error("eSIG: " + std::to_string(n) + " nodes, fewer than esig_neighbors + 1 = " +
                          std::to_string(k + 1) + " (raise esig_surface_points or use the mesh vertices)");
  if (n >= Esig_graph::invalid) throw Parameter_error("eSIG: too many nodes");
  const Node_owners owners = node_owners(mesh, graph);

  // === Spheres of influence and the SIG's candidate edges
  const Point_index index(graph.positions);
  spheres_of_influence(index, k, threads, graph);
  const std::vector<std::vector<Candidate_edge>> candidates = candidate_edges(index, threads, graph);

  // === Edges on the surface, the graph
  const Weighted_graph mesh_edges = mesh_graph(mesh);
  const Owner_cells cells = owner_cells(mesh_edges, owners.owned_offsets);
  const Weighted_graph owner_edges = owner_graph(mesh_edges, cells);
  const std::vector<std::vector<char>> confirmed =
      confirm_on_surface(mesh, graph, candidates, owners, mesh_edges, owner_edges, threads);
  connect_nodes(candidates, confirmed, owners, owner_edges, mesh_components, graph);

  // === Links from the mesh vertices
  const std::size_t links = options.vertex_links == 0 ? std::max(min_links, 4 * k) : options.vertex_links;
  link_vertices(mesh, owners, cells, owner_edges, links, threads, graph);
  return graph;
}

}  // namespace internal

// ---------------------------------------------------------------------------------------------
// Searches

void geodesic_distances(const Esig_graph& graph, node_index source, std::vector<double>& out, double bound) {
  check_node(graph, source, "geodesic_distances");
  out.assign(graph.number_of_nodes(), unreached);
  Esig_search<false> search(graph.graph, out.data(), nullptr);
  search.seed(source, 0.0, 0);
  search.run(bound, [](node_index) { return true; });
  search.discard_tentative();
}

std::vector<double> geodesic_distances(const Esig_graph& graph, node_index source) {
  std::vector<double> out;
  geodesic_distances(graph, source, out);
  return out;
}

void geodesic_distances_to_targets(const Esig_graph& graph, node_index source, const std::vector<node_index>& targets,
                                   std::vector<double>& out, double bound) {
  check_node(graph, source, "geodesic_distances_to_targets");
  for (node_index t : targets) check_node(graph, t, "geodesic_distances_to_targets");
  out.assign(graph.number_of_nodes(), unreached);
  std::vector<char> is_target(graph.number_of_nodes(), 0);
  std::size_t pending = 0;
  for (node_index t : targets)
    if (!is_target[t]) {
      is_target[t] = 1;
      ++pending;
    }
  if (pending == 0) return;
  Esig_search<false> search(graph.graph, out.data(), nullptr);
  search.seed(source, 0.0, 0);
  search.run(bound, [&](node_index u) { return !is_target[u] || --pending > 0; });
  search.discard_tentative();
}

Geodesic_voronoi geodesic_voronoi(const Esig_graph& graph, const std::vector<node_index>& sources) {
  for (node_index s : sources) check_node(graph, s, "geodesic_voronoi");
  if (sources.size() >= Esig_graph::invalid) throw Parameter_error("geodesic_voronoi: too many sources");
  Geodesic_voronoi voronoi;
  voronoi.sources = sources;
  voronoi.distance.assign(graph.number_of_nodes(), unreached);
  voronoi.label.assign(graph.number_of_nodes(), Esig_graph::invalid);
  Esig_search<true> search(graph.graph, voronoi.distance.data(), voronoi.label.data());
  for (std::uint32_t l = 0; l < sources.size(); ++l) search.seed(sources[l], 0.0, l);
  search.run(unreached, [](node_index) { return true; });
  return voronoi;
}

void add_voronoi_source(const Esig_graph& graph, node_index source, Geodesic_voronoi& voronoi,
                        std::vector<node_index>* changed) {
  check_node(graph, source, "add_voronoi_source");
  const std::size_t n = graph.number_of_nodes();
  if (voronoi.distance.empty() && voronoi.label.empty() && voronoi.sources.empty()) {
    voronoi.distance.assign(n, unreached);
    voronoi.label.assign(n, Esig_graph::invalid);
  }
  if (voronoi.distance.size() != n || voronoi.label.size() != n)
    throw Parameter_error("add_voronoi_source: the Voronoi diagram has " + std::to_string(voronoi.distance.size()) +
                          " nodes, the eSIG " + std::to_string(n));
  if (voronoi.sources.size() + 1 >= Esig_graph::invalid) throw Parameter_error("add_voronoi_source: too many sources");
  const auto label = static_cast<std::uint32_t>(voronoi.sources.size());
  voronoi.sources.push_back(source);
  if (changed) changed->clear();
  Esig_search<true> search(graph.graph, voronoi.distance.data(), voronoi.label.data());
  search.seed(source, 0.0, label);
  search.run(unreached, [&](node_index u) {
    if (changed) changed->push_back(u);
    return true;
  });
}

void geodesic_distances_from_vertex(const Esig_graph& graph, std::uint32_t vertex, std::vector<double>& out,
                                    double bound) {
  check_vertex(graph, vertex, "geodesic_distances_from_vertex");
  out.assign(graph.number_of_nodes(), unreached);
  Esig_search<false> search(graph.graph, out.data(), nullptr);
  for (std::uint32_t l = graph.link_offsets[vertex]; l < graph.link_offsets[vertex + 1]; ++l)
    search.seed(graph.link_nodes[l], graph.link_distances[l], 0);
  search.run(bound, [](node_index) { return true; });
  search.discard_tentative();
}

void node_to_vertex_distances(const Esig_graph& graph, const std::vector<double>& node_distances,
                              std::vector<double>& out) {
  if (node_distances.size() != graph.number_of_nodes())
    throw Parameter_error("node_to_vertex_distances: " + std::to_string(node_distances.size()) +
                          " values for an eSIG of " + std::to_string(graph.number_of_nodes()) + " nodes");
  const std::size_t nv = graph.number_of_mesh_vertices();
  out.assign(nv, unreached);
  for (std::size_t v = 0; v < nv; ++v)
    for (std::uint32_t l = graph.link_offsets[v]; l < graph.link_offsets[v + 1]; ++l)
      out[v] = std::min(out[v], node_distances[graph.link_nodes[l]] + graph.link_distances[l]);
}

std::vector<double> vertex_geodesic_distances(const Esig_graph& graph, std::uint32_t vertex) {
  std::vector<double> node_distances, out;
  geodesic_distances_from_vertex(graph, vertex, node_distances);
  node_to_vertex_distances(graph, node_distances, out);
  out[vertex] = 0;
  return out;
}

}  // namespace isomatch
