// The readers behind read_polygon_soup, one per format in src/io/<format>_reader.cpp, each
// parsing a file's whole (decompressed) content into a soup and throwing Input_error naming the
// file; and what they share (src/io/reader_support.cpp). src/mesh_io.cpp picks the reader by
// extension from its format table. The OFF reader can also parse a content while it is being
// decompressed (Streamed_content).
#ifndef ISOMATCH_INTERNAL_MESH_READERS_H
#define ISOMATCH_INTERNAL_MESH_READERS_H

#include <isomatch/mesh_io.h>

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace isomatch {
namespace internal {

class Streamed_content;

Polygon_soup read_off(const std::string& path, const std::string& content);
Polygon_soup read_off(const std::string& path, Streamed_content& content);  ///< the same soup, as it is decompressed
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

/// The bytes of a file as they are on disk (read_file_content's first step and its errors).
std::string read_raw_file(const std::string& path);

/// read_file_content() of a file whose bytes on disk are `raw`.
std::string decompressed_content(const std::string& path, std::string raw);

/// The content of an xz file decompressed on another thread while the caller parses it: a
/// TOSCA mesh takes liblzma 27 ms (cat7) to decompress and the OFF parser 4 ms to read, which
/// are then no longer one after the other. Only for files whose xz index gives the decompressed
/// size (one stream), so that the content is one buffer from the start.
class Streamed_content {
 public:
  /// Starts decompressing `raw`, the bytes of `path`, if it is such an xz file and isomatch may
  /// use more than one thread (all_cores()); nullptr otherwise, `raw` untouched.
  static std::unique_ptr<Streamed_content> start(const std::string& path, std::string& raw);
  ~Streamed_content();  ///< stops the decompression if it still runs
  Streamed_content(const Streamed_content&) = delete;
  Streamed_content& operator=(const Streamed_content&) = delete;

  const char* data() const { return m_data.get(); }
  std::size_t size() const { return m_size; }  ///< the decompressed size, from the xz index
  /// Waits until more than `position` bytes are decompressed, or all; returns how many may be
  /// read. Unless it is all, the bytes up to it end with white space, so that no token of a
  /// text format is cut. Throws the decompression's error (an Input_error naming the file).
  std::size_t readable_beyond(std::size_t position);
  /// Waits for the end of the decompression, its checks included; throws its error.
  void finish();

 private:
  Streamed_content(const std::string& path, std::string raw, std::size_t size);
  void decompress();

  std::string m_path;
  std::string m_raw;
  std::unique_ptr<char[]> m_data;
  std::size_t m_size;
  std::mutex m_mutex;
  std::condition_variable m_progress;
  std::size_t m_readable = 0;  ///< guarded by m_mutex, as the three below
  bool m_done = false;
  bool m_cancelled = false;
  std::exception_ptr m_error;
  std::thread m_thread;
};

/// The triangles of a surface through the points (CGAL's advancing-front reconstruction), as
/// indices into `points`; empty if the points span no surface.
std::vector<std::vector<std::size_t>> reconstruct_surface(const std::vector<std::array<double, 3>>& points);

/// The soup of CGAL's OBJ or STL reader, its indices checked against the points.
Polygon_soup soup_from_cgal_reader(const std::string& path, const std::vector<Point_3>& points,
                                   std::vector<std::vector<std::size_t>> polygons);

}  // namespace internal
}  // namespace isomatch

#endif  // ISOMATCH_INTERNAL_MESH_READERS_H
