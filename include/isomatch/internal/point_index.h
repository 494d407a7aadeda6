// Nearest-neighbour queries over the eSIG's nodes (its spheres of influence and candidate edges).
#ifndef ISOMATCH_INTERNAL_POINT_INDEX_H
#define ISOMATCH_INTERNAL_POINT_INDEX_H

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <memory>
#include <numeric>
#include <vector>

namespace isomatch {
namespace internal {

// CGAL's kd-tree over a set of points, queried by index (k-th neighbour distance, ball).
// Queries are const and may run concurrently once the tree is built.

class Point_index {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Point = Kernel::Point_3;
  using Point_map = CGAL::Pointer_property_map<Point>::const_type;
  using Base_traits = CGAL::Search_traits_3<Kernel>;
  using Traits = CGAL::Search_traits_adapter<std::uint32_t, Point_map, Base_traits>;
  using Knn = CGAL::Orthogonal_k_neighbor_search<Traits>;
  using Tree = Knn::Tree;

 public:
  explicit Point_index(const std::vector<std::array<double, 3>>& positions) {
    m_points.reserve(positions.size());
    for (const auto& p : positions) m_points.emplace_back(p[0], p[1], p[2]);
    m_map = Point_map(m_points.data());
    std::vector<std::uint32_t> indices(m_points.size());
    std::iota(indices.begin(), indices.end(), 0u);
    m_tree = std::make_unique<Tree>(indices.begin(), indices.end(), Tree::Splitter(), Traits(m_map));
    m_tree->build();
  }

  // Distance from point i to its k-th nearest other point (duplicates count as neighbours).
  double kth_neighbor_distance(std::uint32_t i, std::size_t k) const {
    // The query point is its own first neighbour: ask for k + 1.
    Knn search(*m_tree, m_points[i], static_cast<unsigned int>(k + 1), 0.0, true, Knn::Distance(m_map), false);
    double r2 = 0;
    for (const auto& neighbor : search) r2 = std::max(r2, neighbor.second);
    return std::sqrt(r2);
  }

  // The points within `radius` of point i (i included), in increasing index order.
  void ball(std::uint32_t i, double radius, std::vector<std::uint32_t>& out) const {
    out.clear();
    m_tree->search(std::back_inserter(out), CGAL::Fuzzy_sphere<Traits>(m_points[i], radius, 0.0, Traits(m_map)));
    std::sort(out.begin(), out.end());
  }

 private:
  std::vector<Point> m_points;
  Point_map m_map;
  std::unique_ptr<Tree> m_tree;
};

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_POINT_INDEX_H
