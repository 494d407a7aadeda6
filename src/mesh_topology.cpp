#include <isomatch/internal/mesh_topology.h>

#include <isomatch/internal/union_find.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <unordered_map>

namespace isomatch {
namespace internal {

Vertex_adjacency vertex_adjacency(const Triangle_arrays& mesh) {
  const std::size_t n = mesh.number_of_vertices();
  // Each undirected edge is seen from both of its triangles; collect directed pairs, then dedupe.
  std::vector<std::uint32_t> degree(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      degree[t[c]] += 2;  // both directions of edge (t[c], t[c+1])
    }
  Vertex_adjacency adjacency;
  adjacency.offsets.assign(n + 1, 0);
  std::vector<std::uint32_t> start(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) start[v + 1] = start[v] + degree[v];
  std::vector<std::uint32_t> raw(start[n]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = t[c], b = t[(c + 1) % 3];
      raw[fill[a]++] = b;
      raw[fill[b]++] = a;
    }
  adjacency.neighbors.reserve(raw.size() / 2);
  for (std::size_t v = 0; v < n; ++v) {
    auto first = raw.begin() + start[v], last = raw.begin() + start[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    adjacency.offsets[v] = static_cast<std::uint32_t>(adjacency.neighbors.size());
    adjacency.neighbors.insert(adjacency.neighbors.end(), first, last);
  }
  adjacency.offsets[n] = static_cast<std::uint32_t>(adjacency.neighbors.size());
  return adjacency;
}

Vertex_links vertex_links(const Triangle_arrays& mesh) {
  const std::size_t n = mesh.number_of_vertices();
  // For each vertex v, every incident triangle (v, a, b) in orientation order gives the link
  // edge a -> b. In an oriented manifold each a has at most one successor, and the link is a
  // single cycle (interior) or a single path (boundary).
  std::vector<std::uint32_t> count(n + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) ++count[t[c]];
  std::vector<std::uint32_t> start(n + 1, 0);
  for (std::size_t v = 0; v < n; ++v) start[v + 1] = start[v] + count[v];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> link_edges(start[n]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) link_edges[fill[t[c]]++] = {t[(c + 1) % 3], t[(c + 2) % 3]};

  Vertex_links links;
  links.offsets.assign(n + 1, 0);
  links.is_boundary.assign(n, 0);
  links.ring.reserve(start[n] + n);
  auto fail = [](std::size_t v, const char* why) {
    throw Invalid_mesh_error("mesh: vertex " + std::to_string(v) + " " + why);
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> local;
  std::vector<std::uint32_t> targets;
  for (std::size_t v = 0; v < n; ++v) {
    links.offsets[v] = static_cast<std::uint32_t>(links.ring.size());
    local.assign(link_edges.begin() + start[v], link_edges.begin() + start[v + 1]);
    if (local.empty()) fail(v, "is isolated (no incident face)");
    std::sort(local.begin(), local.end());
    for (std::size_t i = 1; i < local.size(); ++i)
      if (local[i].first == local[i - 1].first)
        fail(v, "is non-manifold or its faces are inconsistently oriented");
    // A path starts at a vertex that is no link edge's target; a cycle can start anywhere.
    targets.clear();
    for (const auto& e : local) targets.push_back(e.second);
    std::sort(targets.begin(), targets.end());
    std::uint32_t first = local.front().first;
    std::size_t path_starts = 0;
    for (const auto& e : local)
      if (!std::binary_search(targets.begin(), targets.end(), e.first)) {
        first = e.first;
        ++path_starts;
      }
    if (path_starts > 1) fail(v, "is non-manifold (its link has several pieces)");
    auto successor = [&](std::uint32_t a) -> const std::pair<std::uint32_t, std::uint32_t>* {
      auto it = std::lower_bound(local.begin(), local.end(), std::make_pair(a, std::uint32_t(0)));
      return (it != local.end() && it->first == a) ? &*it : nullptr;
    };
    std::uint32_t current = first;
    std::size_t steps = 0;
    links.ring.push_back(current);
    while (const auto* e = successor(current)) {
      current = e->second;
      // A cycle is back at its first vertex after its last edge; a path ends on a new vertex.
      if (++steps == local.size() && path_starts == 0) break;
      links.ring.push_back(current);
      if (steps == local.size()) break;
    }
    if (steps != local.size()) fail(v, "is non-manifold (its link has several pieces)");
    if (path_starts == 1) {
      links.is_boundary[v] = 1;
    } else if (current != first) {
      fail(v, "is non-manifold (its link does not close)");
    }
  }
  links.offsets[n] = static_cast<std::uint32_t>(links.ring.size());
  return links;
}

std::vector<std::uint32_t> connected_components(const Triangle_arrays& mesh, std::size_t* count) {
  const std::size_t n = mesh.number_of_vertices();
  Union_find components(n);
  for (const auto& t : mesh.triangles)
    for (int c = 1; c < 3; ++c) components.unite(t[0], t[c]);
  std::vector<std::uint32_t> label(n);
  std::vector<std::uint32_t> root_label(n, UINT32_MAX);
  std::uint32_t next_label = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint32_t r = components.find(static_cast<std::uint32_t>(v));
    if (root_label[r] == UINT32_MAX) root_label[r] = next_label++;
    label[v] = root_label[r];
  }
  if (count) *count = next_label;
  return label;
}

Mesh_topology mesh_topology(const Triangle_arrays& mesh) {
  Mesh_topology topology;
  topology.vertices = mesh.number_of_vertices();
  topology.faces = mesh.number_of_faces();
  topology.edges = vertex_adjacency(mesh).number_of_edges();
  connected_components(mesh, &topology.components);
  topology.euler_characteristic = static_cast<long>(topology.vertices) - static_cast<long>(topology.edges) +
                                  static_cast<long>(topology.faces);

  // Boundary edges are directed edges whose opposite does not exist; follow them into loops.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(mesh.triangles.size() * 3);
  auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; };
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) directed[key(t[c], t[(c + 1) % 3])] = 1;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> boundary_next;
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = t[c], b = t[(c + 1) % 3];
      if (!directed.count(key(b, a))) boundary_next[b].push_back(a);  // boundary runs opposite
    }
  std::unordered_map<std::uint32_t, std::size_t> used;
  for (auto& [start, nexts] : boundary_next) {
    while (used[start] < nexts.size()) {
      std::uint32_t v = start;
      do {
        auto& out = boundary_next[v];
        std::size_t& u = used[v];
        if (u >= out.size()) break;
        v = out[u++];
      } while (v != start);
      ++topology.boundary_loops;
    }
  }
  // chi = sum over components (2 - 2 g_i - b_i)
  const long c = static_cast<long>(topology.components);
  topology.genus = (2 * c - static_cast<long>(topology.boundary_loops) - topology.euler_characteristic) / 2;
  return topology;
}

}  // namespace internal
}  // namespace isomatch
