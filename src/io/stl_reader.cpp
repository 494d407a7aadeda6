// STL files (ASCII and binary), through CGAL's reader.
#include <isomatch/internal/mesh_readers.h>

#include <CGAL/IO/STL.h>

#include <cstdint>
#include <sstream>

namespace isomatch {
namespace internal {
namespace {

/// CGAL's binary STL reader merges equal points through an ordered map, where a NaN coordinate
/// compares equal to anything: such a point silently becomes another vertex of the file. The
/// facets of a binary layout (84 + 50 N bytes or more; ASCII text cannot hold one) are checked
/// before, the normals excepted.
void check_binary_stl_coordinates(const std::string& path, const std::string& content) {
  auto u32 = [&](std::size_t offset) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(content[offset + i])) << (8 * i);
    return v;
  };
  if (content.size() < 84) return;
  const std::uint64_t facets = u32(80);
  if (content.size() < 84 + 50 * facets) return;
  for (std::uint64_t f = 0; f < facets; ++f)
    for (std::size_t c = 0; c < 9; ++c)
      if ((u32(84 + 50 * f + 12 + 4 * c) & 0x7f800000u) == 0x7f800000u)  // exponent of an infinity or NaN
        throw Input_error(path + ": facet " + std::to_string(f) + " has a non-finite vertex coordinate");
}

}  // namespace

Polygon_soup read_stl(const std::string& path, const std::string& content) {
  check_binary_stl_coordinates(path, content);
  std::istringstream in(content, std::ios::binary);
  std::vector<Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = CGAL::IO::read_STL(in, points, polygons);
  // CGAL reads an STL file that fails as ASCII once more as binary, and takes anything shorter
  // than a binary header (84 bytes) for an empty binary file: a short ASCII file cut before its
  // "endsolid" would then read as its complete facets only.
  if (ok && content.size() < 84 && content.find("endsolid") == std::string::npos) ok = false;
  if (!ok) throw Input_error(path + ": malformed or truncated file (the reader rejected it)");
  return soup_from_cgal_reader(path, points, std::move(polygons));
}

}  // namespace internal
}  // namespace isomatch
