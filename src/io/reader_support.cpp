// What the readers share: the whole, decompressed content of a file, and the soup of a CGAL reader.
#include <isomatch/internal/mesh_readers.h>

#include <boost/iostreams/copy.hpp>
#include <boost/iostreams/filter/gzip.hpp>
#include <boost/iostreams/filter/lzma.hpp>
#include <boost/iostreams/filtering_stream.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace isomatch {
namespace internal {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char lower, char c) { return std::tolower(static_cast<unsigned char>(c)) == lower; });
}

std::string strip_compression_suffix(const std::string& path) {
  for (const char* suffix : {".xz", ".gz"})
    if (ends_with(path, suffix)) return path.substr(0, path.size() - std::strlen(suffix));
  return path;
}

namespace {
enum class Compression { none, xz, gzip };
}  // namespace

std::string read_file_content(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) throw Input_error(path + ": no such file");
  if (S_ISDIR(info.st_mode)) throw Input_error(path + ": is a directory, not a mesh file");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Input_error(path + ": cannot open the file for reading");
  std::string raw((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw Input_error(path + ": read error");
  if (raw.empty()) throw Input_error(path + ": the file is empty");

  Compression compression = Compression::none;
  static const unsigned char xz_magic[6] = {0xFD, '7', 'z', 'X', 'Z', 0x00};
  if (raw.size() >= 6 && std::memcmp(raw.data(), xz_magic, 6) == 0) compression = Compression::xz;
  else if (raw.size() >= 2 && static_cast<unsigned char>(raw[0]) == 0x1F &&
           static_cast<unsigned char>(raw[1]) == 0x8B)
    compression = Compression::gzip;
  else if (ends_with(path, ".xz") || ends_with(path, ".gz"))
    throw Input_error(path + ": not a valid " + (ends_with(path, ".xz") ? "xz" : "gzip") +
                      " stream (bad magic bytes)");
  if (compression == Compression::none) return raw;

  std::istringstream compressed(raw, std::ios::binary);
  boost::iostreams::filtering_istream in;
  if (compression == Compression::xz) in.push(boost::iostreams::lzma_decompressor());
  else in.push(boost::iostreams::gzip_decompressor());
  in.push(compressed);
  std::ostringstream out(std::ios::binary);
  try {
    boost::iostreams::copy(in, out);
  } catch (const std::exception& e) {
    throw Input_error(path + ": corrupted or truncated " +
                      std::string(compression == Compression::xz ? "xz" : "gzip") + " data (" + e.what() + ")");
  }
  std::string content = out.str();
  if (content.empty()) throw Input_error(path + ": the compressed file holds no data");
  return content;
}

Polygon_soup soup_from_cgal_reader(const std::string& path, const std::vector<Point_3>& points,
                                   std::vector<std::vector<std::size_t>> polygons) {
  Polygon_soup soup;
  soup.points.reserve(points.size());
  for (const Point_3& p : points) soup.points.push_back({p.x(), p.y(), p.z()});
  for (const auto& polygon : polygons)
    for (std::size_t index : polygon)
      if (index >= points.size())
        throw Input_error(path + ": a face refers to vertex " + std::to_string(index) + " of " +
                          std::to_string(points.size()));
  soup.polygons = std::move(polygons);
  return soup;
}

}  // namespace internal
}  // namespace isomatch
