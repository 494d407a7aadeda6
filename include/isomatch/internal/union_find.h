// Disjoint sets over 0..n-1: the mesh's components and fans, the eSIG's connectivity, the
// persistence sweep of the critical points.
#ifndef ISOMATCH_INTERNAL_UNION_FIND_H
#define ISOMATCH_INTERNAL_UNION_FIND_H

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace isomatch {
namespace internal {

class Union_find {
 public:
  /// n singletons.
  explicit Union_find(std::size_t n) : m_parent(n) { reset(); }

  /// Every element its own set again.
  void reset() { std::iota(m_parent.begin(), m_parent.end(), 0u); }

  /// The root of x's set (path halving).
  std::uint32_t find(std::uint32_t x) {
    while (m_parent[x] != x) x = m_parent[x] = m_parent[m_parent[x]];
    return x;
  }

  /// Joins the sets of a and b under the smaller of their roots, so that the roots do not
  /// depend on the order of the calls; false if they were one set already.
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    m_parent[std::max(a, b)] = std::min(a, b);
    return true;
  }

  /// Puts the set of root `root` under root `new_root`, for a caller that chooses the surviving
  /// root itself (the elder rule of persistence).
  void attach(std::uint32_t root, std::uint32_t new_root) { m_parent[root] = new_root; }

  std::size_t size() const { return m_parent.size(); }

 private:
  std::vector<std::uint32_t> m_parent;
};

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_UNION_FIND_H
