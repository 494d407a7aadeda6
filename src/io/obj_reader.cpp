// Wavefront OBJ files, through CGAL's reader.
#include <isomatch/internal/mesh_readers.h>

#include <CGAL/IO/OBJ.h>

#include <sstream>

namespace isomatch {
namespace internal {

Polygon_soup read_obj(const std::string& path, const std::string& content) {
  std::istringstream in(content, std::ios::binary);
  std::vector<Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_OBJ(in, points, polygons))
    throw Input_error(path + ": malformed or truncated file (the reader rejected it)");
  return soup_from_cgal_reader(path, points, std::move(polygons));
}

}  // namespace internal
}  // namespace isomatch
