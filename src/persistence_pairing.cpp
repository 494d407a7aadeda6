// The extremum-saddle pairs of the lower-star filtrations of f and -f (internal/persistence_pairing.h),
// by the elder rule over a union-find sweep.
#include <isomatch/internal/persistence_pairing.h>

#include <isomatch/internal/union_find.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace isomatch {
namespace internal {

Persistence_pairs persistence_pairs(const Vertex_links& links, const double* f) {
  const std::size_t n = links.offsets.size() - 1;
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [f](std::uint32_t a, std::uint32_t b) { return perturbed_less(f, a, b); });
  std::vector<std::uint32_t> position(n);
  for (std::size_t i = 0; i < n; ++i) position[order[i]] = static_cast<std::uint32_t>(i);

  Union_find components(n);
  std::vector<char> swept(n);
  std::vector<std::uint32_t> roots;
  // The root of a component is kept at its first swept vertex, its extremum, so that the elder
  // rule only compares the roots' sweep positions.
  auto sweep = [&](bool descending, std::vector<Persistence_pair>& pairs) {
    components.reset();
    std::fill(swept.begin(), swept.end(), 0);
    auto older = [&](std::uint32_t a, std::uint32_t b) {
      return descending ? position[a] > position[b] : position[a] < position[b];
    };
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t v = order[descending ? n - 1 - i : i];
      roots.clear();
      for (std::uint32_t k = links.offsets[v]; k < links.offsets[v + 1]; ++k) {
        const std::uint32_t u = links.ring[k];
        if (swept[u]) roots.push_back(components.find(u));
      }
      swept[v] = 1;
      if (roots.empty()) continue;
      std::sort(roots.begin(), roots.end());
      roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
      const std::uint32_t elder = *std::min_element(roots.begin(), roots.end(), older);
      for (std::uint32_t r : roots)
        if (r != elder) {
          pairs.push_back({r, v, std::abs(f[v] - f[r])});
          components.attach(r, elder);
        }
      components.attach(v, elder);
    }
  };
  Persistence_pairs pairs;
  sweep(false, pairs.minima);
  sweep(true, pairs.maxima);
  return pairs;
}

}  // namespace internal

}  // namespace isomatch
