// Weighted CSR graphs (the mesh edges, and the adjacency of the nodes' cells on the mesh), and a
// Dijkstra search that explores a small ball around its seeds: the eSIG's on-surface test runs
// one per node, so the state it touches is reset through a list instead of being reallocated.
#ifndef ISOMATCH_INTERNAL_BALL_SEARCH_H
#define ISOMATCH_INTERNAL_BALL_SEARCH_H

#include <isomatch/esig_geodesics.h>
#include <isomatch/internal/quad_heap.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace isomatch {
namespace internal {

struct Weighted_graph {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> targets;
  std::vector<double> lengths;
  std::size_t size() const { return offsets.size() - 1; }
};

class Ball_search {
 public:
  explicit Ball_search(const Weighted_graph& graph)
      : m_graph(&graph),
        m_distance(graph.size(), unreached),
        m_key(graph.size(), unreached),
        m_slot(graph.size(), Quad_heap::absent),
        m_heap(m_key.data(), m_slot.data()) {}
  Ball_search(const Ball_search&) = delete;  // the heap points into the arrays
  Ball_search& operator=(const Ball_search&) = delete;

  // Settles vertices in increasing order of distance from the seeds (at distance
  // seed_distances[s], or 0 if null) plus heuristic(vertex), calling visit(vertex, distance) for each, until that order exceeds `bound`
  // or visit returns false. With a consistent heuristic (a lower bound on the remaining distance
  // to the targets that is 1-Lipschitz along edges, as the Euclidean distance to the nearest
  // target) the settled distances are exact and no path to a target of length at most `bound` is
  // missed (A*); with the zero heuristic this is Dijkstra's search of the ball of radius `bound`.
  template <typename Heuristic, typename Visit>
  void run(const std::uint32_t* seeds, const double* seed_distances, std::size_t number_of_seeds, double bound,
           Heuristic&& heuristic, Visit&& visit) {
    for (std::size_t s = 0; s < number_of_seeds; ++s)
      improve(seeds[s], seed_distances ? seed_distances[s] : 0.0, heuristic);
    const std::uint32_t* offsets = m_graph->offsets.data();
    const std::uint32_t* targets = m_graph->targets.data();
    const double* lengths = m_graph->lengths.data();
    while (!m_heap.empty()) {
      const std::uint32_t v = m_heap.top();
      if (m_key[v] > bound) break;
      m_heap.pop();
      const double d = m_distance[v];
      if (!visit(v, d)) break;
      for (std::uint32_t a = offsets[v]; a < offsets[v + 1]; ++a) improve(targets[a], d + lengths[a], heuristic);
    }
    for (std::uint32_t v : m_touched) {
      m_distance[v] = unreached;
      m_key[v] = unreached;
      m_slot[v] = Quad_heap::absent;
    }
    m_touched.clear();
    m_heap.clear();
  }

  template <typename Visit>
  void run(const std::uint32_t* seeds, const double* seed_distances, std::size_t number_of_seeds, double bound,
           Visit&& visit) {
    run(seeds, seed_distances, number_of_seeds, bound, [](std::uint32_t) { return 0.0; }, visit);
  }

 private:
  template <typename Heuristic>
  void improve(std::uint32_t v, double d, Heuristic& heuristic) {
    if (!(d < m_distance[v])) return;  // also skips settled vertices
    if (m_distance[v] == unreached) {
      m_touched.push_back(v);
      m_key[v] = heuristic(v);  // the heuristic part of the key, fixed per vertex
      m_key[v] += d;
    } else {
      m_key[v] += d - m_distance[v];
    }
    m_distance[v] = d;
    m_heap.push_or_decrease(v);
  }

  const Weighted_graph* m_graph;
  std::vector<double> m_distance;
  std::vector<double> m_key;
  std::vector<std::uint32_t> m_slot;
  Quad_heap m_heap;
  std::vector<std::uint32_t> m_touched;
};

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_BALL_SEARCH_H
