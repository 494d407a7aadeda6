// The mesh formats and the dispatch to their readers (src/io/), and names from paths.
#include <isomatch/mesh_io.h>

#include <isomatch/internal/mesh_readers.h>

#include <cmath>
#include <cstring>
#include <iterator>

namespace isomatch {
namespace {

using internal::ends_with;

/// One row per format: its extension and its reader, and the reader that parses while the file
/// is decompressed if the format has one. Adding a format = one reader in src/io/, its row
/// here, one fuzz target (doc/design.md).
struct Format_entry {
  const char* extension;
  Polygon_soup (*read)(const std::string& path, const std::string& content);
  Polygon_soup (*read_streamed)(const std::string& path, internal::Streamed_content& content);
};
const Format_entry formats[] = {
    {".off", internal::read_off, internal::read_off},
    {".ply", internal::read_ply, nullptr},
    {".obj", internal::read_obj, nullptr},
    {".stl", internal::read_stl, nullptr},
    {".xyz", internal::read_xyz, nullptr},
    {".pts", internal::read_xyz, nullptr},
};

const Format_entry& format_of(const std::string& path) {
  const std::string base = internal::strip_compression_suffix(path);
  for (const Format_entry& entry : formats)
    if (ends_with(base, entry.extension)) return entry;
  std::string expected;
  for (std::size_t i = 0; i < std::size(formats); ++i)
    expected += (i == 0 ? "" : i + 1 == std::size(formats) ? " or " : ", ") + std::string(formats[i].extension);
  throw Input_error(path + ": unknown mesh format (expected " + expected + ", optionally .xz or .gz)");
}

}  // namespace

Polygon_soup read_polygon_soup(const std::string& path) {
  const Format_entry& entry = format_of(path);
  std::string raw = internal::read_raw_file(path);
  if (entry.read_streamed)
    if (const auto stream = internal::Streamed_content::start(path, raw)) return entry.read_streamed(path, *stream);
  return entry.read(path, internal::decompressed_content(path, std::move(raw)));
}

std::vector<std::array<double, 3>> read_point_cloud(const std::string& path) {
  Polygon_soup soup = read_polygon_soup(path);
  if (soup.points.empty()) throw Invalid_mesh_error(path + ": the file holds no point");
  for (std::size_t v = 0; v < soup.points.size(); ++v)
    for (double c : soup.points[v])
      if (!std::isfinite(c))
        throw Invalid_mesh_error(path + ": point " + std::to_string(v) + " has a non-finite coordinate");
  return std::move(soup.points);
}

std::string mesh_name_from_path(const std::string& path) {
  std::string name = path.substr(path.find_last_of("/\\") == std::string::npos ? 0 : path.find_last_of("/\\") + 1);
  for (const char* suffix : {".xz", ".gz"})
    if (ends_with(name, suffix)) name.erase(name.size() - std::strlen(suffix));
  for (const char* suffix : {".off", ".ply", ".obj", ".stl", ".xyz", ".pts", ".isod"})
    if (ends_with(name, suffix)) name.erase(name.size() - std::strlen(suffix));
  return name;
}

}  // namespace isomatch
