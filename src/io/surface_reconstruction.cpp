// The surface of a point cloud: CGAL's advancing-front surface reconstruction (Cohen-Steiner and
// Da, 2004), which interpolates the points (every input point can become a vertex) by a
// manifold surface grown through the 3D Delaunay triangulation. Kept in its own file: the
// Delaunay triangulation is CGAL's heaviest header here.
//
// The same cloud gives the same surface in every run, which CGAL alone does not: on clouds with
// exact ties (points on a grid, symmetric shapes: several Delaunay facets of equal radius) it
// takes the tied candidates of its front in heap-address order, which differs between runs and
// even between two calls in one process. Four measures, each for one source of ties:
// - the triangulation is built from the points moved by at most 2^-30 of the bounding-box
//   diagonal, in a direction fixed by the point's index (the output refers to the input points by
//   index, so the mesh keeps the exact coordinates): no two radii stay equal by symmetry;
// - CGAL's front, a std::set ordered by (priority, address of the edge record), is ordered by
//   (priority, the edge's point indices) through a std::less specialization for its key (it names
//   a vertex type of this file): two edges proposing the same facet have the same priority;
// - the triangulation's vertices and cells carry time stamps (CGAL's `Has_timestamp`), so that
//   their handles compare by creation, not by address: the triangulation's facet iterator reports
//   a facet from the cell of the smaller handle, and near-coincident points make the priority the
//   front computes from the two sides differ;
// - the facets are put in a canonical order and orientation (CGAL lists them through a map of
//   vertex addresses, and orients them as it meets them).
#include <isomatch/internal/mesh_readers.h>

#include <CGAL/Advancing_front_surface_reconstruction_cell_base_3.h>
#include <CGAL/Advancing_front_surface_reconstruction_vertex_base_3.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <type_traits>
#include <utility>

namespace isomatch {
namespace internal {
namespace reconstruction {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// SplitMix64's finalizer: a fixed pseudo-random 64-bit value per input.
inline std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A time stamp for CGAL's containers (`Has_timestamp`): the triangulation's handles then compare
/// in the order of their creation instead of by heap address. The triangulation reports each facet
/// from the cell of the smaller handle (its facet iterator), and the advancing front computes a
/// facet's priority from the side it meets first: on a cloud whose near-coincident points make the
/// circumcentres ill-conditioned, the two sides' values differed in the eighth digit, and one cloud
/// (85 points, 25 of them within 1e-9 of the diagonal of another) reconstructed as 157 or 159
/// triangles in successive reads in one process.
struct Creation_order {
  using Has_timestamp = CGAL::Tag_true;
  std::size_t time_stamp() const { return m_time_stamp; }
  void set_time_stamp(const std::size_t& stamp) { m_time_stamp = stamp; }

 private:
  std::size_t m_time_stamp = std::size_t(-1);
};

/// CGAL's vertex of the reconstruction, whose point index (`id()`) is set from its creation:
/// CGAL leaves it uninitialized on the vertex it adds for a planar cloud, and the front's order
/// below reads it.
template <typename Base = CGAL::Advancing_front_surface_reconstruction_vertex_base_3<Kernel>>
struct Indexed_vertex : Base, Creation_order {
  template <typename Tds> struct Rebind_TDS {
    using Other = Indexed_vertex<typename Base::template Rebind_TDS<Tds>::Other>;
  };
  Indexed_vertex() { this->id() = SIZE_MAX; }
  template <typename First, typename... Rest,
            typename = std::enable_if_t<!std::is_same<std::decay_t<First>, Indexed_vertex>::value>>
  explicit Indexed_vertex(First&& first, Rest&&... rest) : Base(std::forward<First>(first), std::forward<Rest>(rest)...) {
    this->id() = SIZE_MAX;
  }
  Indexed_vertex(const Indexed_vertex& other) : Base(other), Creation_order(other) { this->id() = other.id(); }
};

/// CGAL's cell of the reconstruction, with a time stamp.
template <typename Base = CGAL::Advancing_front_surface_reconstruction_cell_base_3<Kernel>>
struct Stamped_cell : Base, Creation_order {
  template <typename Tds> struct Rebind_TDS {
    using Other = Stamped_cell<typename Base::template Rebind_TDS<Tds>::Other>;
  };
  using Base::Base;
};

using Tds = CGAL::Triangulation_data_structure_3<Indexed_vertex<>, Stamped_cell<>>;
static_assert(CGAL::internal::Has_timestamp<Tds::Cell>::value && CGAL::internal::Has_timestamp<Tds::Vertex>::value,
              "the triangulation's handles must compare by creation");
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using Front_key = Delaunay::Vertex::Radius_ptr_type;  // (priority, the border edge's record)

}  // namespace reconstruction
}  // namespace internal
}  // namespace isomatch

namespace std {
template <>
struct less<isomatch::internal::reconstruction::Front_key> {
  using Key = isomatch::internal::reconstruction::Front_key;
  /// The point indices of the border edge, smaller first.
  static std::pair<std::size_t, std::size_t> corners(const Key& key) {
    const auto& edge = key.second->first.first;  // (cell, i, j)
    const std::size_t a = edge.first->vertex(edge.second)->id(), b = edge.first->vertex(edge.third)->id();
    return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
  }
  bool operator()(const Key& x, const Key& y) const {
    if (x.first != y.first) return x.first < y.first;
    if (x.second == y.second) return false;
    const auto cx = corners(x), cy = corners(y);
    if (cx != cy) return cx < cy;
    return std::less<const void*>()(x.second, y.second);  // one edge twice in the front (not seen in tests)
  }
};
}  // namespace std

#include <CGAL/Advancing_front_surface_reconstruction.h>

namespace isomatch {
namespace internal {

namespace {

/// The surface of distinct points (each given once).
std::vector<std::array<std::size_t, 3>> reconstruct_distinct(const std::vector<std::array<double, 3>>& points);

}  // namespace

std::vector<std::vector<std::size_t>> reconstruct_surface(const std::vector<std::array<double, 3>>& points) {
  // Copies of a point are reconstructed as one (its first index; the others stay unreferenced
  // and the validation removes them): each copy moved by its own offset made clusters of
  // near-coincident points whose ranking in the advancing front tied, and CGAL broke the ties in
  // heap-address order (fuzz_xyz: a cloud with 28 copies among 66 points read as 107 or 97
  // triangles, 1 or 4 components, in consecutive reads).
  std::vector<std::size_t> order(points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return points[a] < points[b]; });
  std::vector<std::array<double, 3>> distinct;
  std::vector<std::size_t> first_index;  // of each distinct point
  for (std::size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && points[order[k]] == points[order[k - 1]]) continue;
    first_index.push_back(order[k]);
  }
  std::sort(first_index.begin(), first_index.end());  // the input order, whatever the coordinates
  distinct.reserve(first_index.size());
  for (const std::size_t i : first_index) distinct.push_back(points[i]);
  std::vector<std::array<std::size_t, 3>> facets;
  if (distinct.size() >= 4) facets = reconstruct_distinct(distinct);
  for (auto& f : facets)
    for (std::size_t& v : f) v = first_index[v];
  // The set of facets is the same in every run, their orientation is not (CGAL orients them as it
  // meets them): each is written with its indices in increasing order, and the validation that
  // follows orients the surface consistently, the same way in every run.
  for (auto& f : facets) std::sort(f.begin(), f.end());
  std::sort(facets.begin(), facets.end());
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(facets.size());
  for (const auto& f : facets) polygons.push_back({f[0], f[1], f[2]});
  return polygons;
}

namespace {

std::vector<std::array<std::size_t, 3>> reconstruct_distinct(const std::vector<std::array<double, 3>>& points) {
  using reconstruction::Delaunay;
  using reconstruction::mix;
  std::array<double, 3> low = points.front(), high = points.front();
  for (const auto& p : points)
    for (int c = 0; c < 3; ++c) low[c] = std::min(low[c], p[c]), high[c] = std::max(high[c], p[c]);
  // Halves first: the extent of coordinates near +-DBL_MAX would overflow.
  std::array<double, 3> centre{}, half{};
  for (int c = 0; c < 3; ++c) centre[c] = 0.5 * low[c] + 0.5 * high[c], half[c] = 0.5 * high[c] - 0.5 * low[c];
  const double step = 0x1p-29 * std::hypot(half[0], half[1], half[2]);
  // Centred on the bounding box, so that the moves are not lost in the rounding of far-off coordinates.
  std::vector<std::pair<Delaunay::Point, std::size_t>> indexed;
  indexed.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    double moved[3];
    for (int c = 0; c < 3; ++c) {
      const double offset = static_cast<double>(mix(3 * std::uint64_t(i) + std::uint64_t(c)) >> 11) * 0x1p-53 - 0.5;
      moved[c] = points[i][c] - centre[c] + step * offset;
    }
    indexed.emplace_back(Delaunay::Point(moved[0], moved[1], moved[2]), i);
  }
  Delaunay triangulation(indexed.begin(), indexed.end());
  if (triangulation.dimension() < 3) return {};  // coplanar or collinear points: no volume to carve a surface from
  CGAL::Advancing_front_surface_reconstruction<Delaunay> front(triangulation);
  front.run();  // CGAL's defaults: radius ratio bound 5, beta 0.52
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::write_triple_indices(std::back_inserter(facets), front);
  return facets;
}

}  // namespace

}  // namespace internal
}  // namespace isomatch
