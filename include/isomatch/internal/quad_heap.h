// The priority queue of the eSIG's Dijkstra searches (esig_geodesics.cpp: Esig_search and
// Ball_search).
#ifndef ISOMATCH_INTERNAL_QUAD_HEAP_H
#define ISOMATCH_INTERNAL_QUAD_HEAP_H

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace isomatch {
namespace internal {

// A 4-ary min-heap of indices keyed by an external distance array, with each index's slot in a
// caller-owned array (so a search can reset only what it touched). An index is in the heap, or
// `absent`, or `popped` (settled).

class Quad_heap {
 public:
  static constexpr std::uint32_t absent = std::numeric_limits<std::uint32_t>::max();
  static constexpr std::uint32_t popped = absent - 1;

  Quad_heap(const double* key, std::uint32_t* slot) : m_key(key), m_slot(slot) {}

  bool empty() const { return m_heap.empty(); }
  std::uint32_t top() const { return m_heap.front(); }
  const std::vector<std::uint32_t>& items() const { return m_heap; }

  // After the key of v decreased (or v is new).
  void push_or_decrease(std::uint32_t v) {
    if (m_slot[v] >= popped) {
      m_slot[v] = static_cast<std::uint32_t>(m_heap.size());
      m_heap.push_back(v);
    }
    sift_up(m_slot[v]);
  }

  // After the key of v (in the heap) increased.
  void increase(std::uint32_t v) { sift_down(m_slot[v]); }

  std::uint32_t pop() {
    const std::uint32_t v = m_heap.front();
    const std::uint32_t last = m_heap.back();
    m_heap.pop_back();
    if (!m_heap.empty()) {
      m_heap[0] = last;
      sift_down(0);
    }
    m_slot[v] = popped;
    return v;
  }

  // Forgets the heap content; the caller resets the slots.
  void clear() { m_heap.clear(); }

 private:
  void sift_up(std::uint32_t i) {
    const std::uint32_t v = m_heap[i];
    const double d = m_key[v];
    while (i > 0) {
      const std::uint32_t parent = (i - 1) / 4;
      const std::uint32_t p = m_heap[parent];
      if (!(d < m_key[p])) break;
      m_heap[i] = p;
      m_slot[p] = i;
      i = parent;
    }
    m_heap[i] = v;
    m_slot[v] = i;
  }

  void sift_down(std::uint32_t i) {
    const std::uint32_t v = m_heap[i];
    const double d = m_key[v];
    const auto n = static_cast<std::uint32_t>(m_heap.size());
    for (;;) {
      const std::uint32_t first = 4 * i + 1;
      if (first >= n) break;
      std::uint32_t best = first;
      double best_d = m_key[m_heap[first]];
      const std::uint32_t last = std::min(first + 4, n);
      for (std::uint32_t c = first + 1; c < last; ++c) {
        const double dc = m_key[m_heap[c]];
        if (dc < best_d) {
          best = c;
          best_d = dc;
        }
      }
      if (!(best_d < d)) break;
      m_heap[i] = m_heap[best];
      m_slot[m_heap[i]] = i;
      i = best;
    }
    m_heap[i] = v;
    m_slot[v] = i;
  }

  const double* m_key;
  std::uint32_t* m_slot;
  std::vector<std::uint32_t> m_heap;
};

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_QUAD_HEAP_H
