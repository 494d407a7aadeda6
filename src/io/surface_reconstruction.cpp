// The surface of a point cloud: CGAL's advancing-front surface reconstruction (Cohen-Steiner and
// Da, 2004), which interpolates the points (every input point can become a vertex) by a
// manifold surface grown through the 3D Delaunay triangulation. Kept in its own file: the
// Delaunay triangulation is CGAL's heaviest header here.
#include <isomatch/internal/mesh_readers.h>

#include <CGAL/Advancing_front_surface_reconstruction.h>

#include <array>
#include <iterator>

namespace isomatch {
namespace internal {

std::vector<std::vector<std::size_t>> reconstruct_surface(const std::vector<std::array<double, 3>>& points) {
  std::vector<Point_3> input;
  input.reserve(points.size());
  for (const auto& p : points) input.emplace_back(p[0], p[1], p[2]);
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::advancing_front_surface_reconstruction(input.begin(), input.end(), std::back_inserter(facets));
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(facets.size());
  for (const auto& f : facets) polygons.push_back({f[0], f[1], f[2]});
  return polygons;
}

}  // namespace internal
}  // namespace isomatch
