// The readers behind read_polygon_soup, one per format in src/io/<format>_reader.cpp, each
// parsing a file's whole (decompressed) content into a soup and throwing Input_error naming the
// file; and what they share (src/io/reader_support.cpp). src/mesh_io.cpp picks the reader by
// extension from its format table.
#ifndef ISOMATCH_INTERNAL_MESH_READERS_H
#define ISOMATCH_INTERNAL_MESH_READERS_H

#include <isomatch/mesh_io.h>

#include <string>
#include <vector>

namespace isomatch {
namespace internal {

Polygon_soup read_off(const std::string& path, const std::string& content);
Polygon_soup read_ply(const std::string& path, const std::string& content);
Polygon_soup read_obj(const std::string& path, const std::string& content);
Polygon_soup read_stl(const std::string& path, const std::string& content);
Polygon_soup read_xyz(const std::string& path, const std::string& content);  ///< .xyz and .pts: points only

/// Whether `s` ends with the lower-case `suffix`, ignoring the case of `s` (MESH.OFF is an OFF file).
bool ends_with(const std::string& s, const std::string& suffix);

/// Whether `c` is white space in the C locale (space, \t, \n, \v, \f, \r), whatever the
/// program's locale: the text formats are defined in those bytes, and std::isspace, a call into
/// the locale per character, had been a fifth of parsing an OFF file.
inline bool is_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

/// `path` without a trailing .xz or .gz.
std::string strip_compression_suffix(const std::string& path);

/// The whole (decompressed) content of a file. Compression is recognized by magic bytes, so a
/// mislabelled file still reads, and a corrupted or truncated stream is an error, not garbage.
std::string read_file_content(const std::string& path);

/// The triangles of a surface through the points (CGAL's advancing-front reconstruction), as
/// indices into `points`; empty if the points span no surface.
std::vector<std::vector<std::size_t>> reconstruct_surface(const std::vector<std::array<double, 3>>& points);

/// The soup of CGAL's OBJ or STL reader, its indices checked against the points.
Polygon_soup soup_from_cgal_reader(const std::string& path, const std::vector<Point_3>& points,
                                   std::vector<std::vector<std::size_t>> polygons);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_MESH_READERS_H
