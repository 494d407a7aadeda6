// OFF (and NOFF, COFF, CNOFF, STOFF) files, ASCII.
#include <isomatch/internal/mesh_readers.h>

#include <algorithm>
#include <charconv>
#include <cstring>

namespace isomatch {
namespace internal {
namespace {

/// A straight OFF parser over the in-memory content: about 15x faster than CGAL's stream
/// reader on TOSCA's 3 MB files, and it can say where a file is malformed. With a
/// Streamed_content it reads the bytes decompressed so far (up to m_limit) and waits for more
/// where they end; an error waits for the whole file first, so that a corrupted stream is
/// reported as such rather than as the garbage it decompressed to.
class Off_parser {
 public:
  Off_parser(const std::string& path, const char* content, std::size_t size, Streamed_content* stream)
      : m_path(path), m_begin(content), m_cursor(content), m_end(content + size),
        m_limit(stream ? content : m_end), m_stream(stream) {}

  Polygon_soup parse() {
    skip_space_and_comments();
    const std::string header = token();
    if (header.size() < 3 || header.compare(header.size() - 3, 3, "OFF") != 0)
      fail("the header is '" + header + "', expected OFF, NOFF, COFF, CNOFF or STOFF");
    std::string prefix = header.substr(0, header.size() - 3);
    bool texture = false, colour = false, normal = false;
    if (prefix.rfind("ST", 0) == 0) { texture = true; prefix.erase(0, 2); }
    if (!prefix.empty() && prefix[0] == 'C') { colour = true; prefix.erase(0, 1); }
    if (!prefix.empty() && prefix[0] == 'N') { normal = true; prefix.erase(0, 1); }
    if (!prefix.empty()) fail("unsupported OFF variant '" + header + "' (4D and nOFF are not surfaces in 3D)");
    skip_space_and_comments();
    if (m_cursor + 6 <= m_end && std::strncmp(m_cursor, "BINARY", 6) == 0)
      fail("binary OFF is not supported; convert it to ASCII OFF or PLY");

    const long long declared_vertices = integer("the vertex count");
    const long long declared_faces = integer("the face count");
    if (declared_vertices < 0 || declared_faces < 0) fail("negative vertex or face count in the header");
    skip_rest_of_line();  // the edge count, ignored as every reader does

    // A count the file cannot hold is not allocated: each vertex needs at least 6 bytes.
    const std::size_t bytes = static_cast<std::size_t>(m_end - m_cursor);
    Polygon_soup soup;
    soup.points.reserve(std::min<std::size_t>(declared_vertices, bytes / 6 + 1));
    soup.polygons.reserve(std::min<std::size_t>(declared_faces, bytes / 6 + 1));
    for (long long v = 0; v < declared_vertices; ++v) {
      if (at_end()) fail("truncated: the header declares " + std::to_string(declared_vertices) +
                         " vertices, the file holds " + std::to_string(v));
      std::array<double, 3> p{};
      for (double& c : p) c = real("a vertex coordinate");
      if (normal) for (int i = 0; i < 3; ++i) real("a vertex normal");
      if (texture) for (int i = 0; i < 2; ++i) real("a texture coordinate");
      if (colour) skip_rest_of_line();  // 3 or 4 values, integers or reals
      soup.points.push_back(p);
    }
    for (long long f = 0; f < declared_faces; ++f) {
      if (at_end()) fail("truncated: the header declares " + std::to_string(declared_faces) +
                         " faces, the file holds " + std::to_string(f));
      const long long corners = integer("a face's corner count");
      if (corners < 3) fail("face " + std::to_string(f) + " has " + std::to_string(corners) + " corners");
      if (static_cast<std::size_t>(corners) > bytes / 2) fail("face " + std::to_string(f) + " declares too many corners");
      std::vector<std::size_t> polygon(static_cast<std::size_t>(corners));
      for (auto& index : polygon) {
        const long long i = integer("a vertex index");
        if (i < 0 || i >= declared_vertices)
          fail("face " + std::to_string(f) + " has vertex index " + std::to_string(i) + ", outside [0, " +
               std::to_string(declared_vertices) + ")");
        index = static_cast<std::size_t>(i);
      }
      skip_rest_of_line();  // optional face colour
      soup.polygons.push_back(std::move(polygon));
    }
    // More data means the header's counts are wrong, and what was read is not the mesh.
    if (!at_end())
      fail("the file holds data after the " + std::to_string(declared_faces) +
           " faces the header declares (wrong counts in the header?)");
    read_all();  // a stream's integrity check comes after its last byte
    return soup;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    read_all();
    const long line = 1 + std::count(m_begin, m_cursor, '\n');
    throw Input_error(m_path + ": line " + std::to_string(line) + ": " + what);
  }
  /// Whether a byte is at the cursor, waiting for the decompression if it has not got there.
  bool readable() {
    if (m_cursor < m_limit) return true;
    if (m_limit == m_end) return false;
    m_limit = m_begin + m_stream->readable_beyond(static_cast<std::size_t>(m_cursor - m_begin));
    return m_cursor < m_limit;
  }
  /// Waits for the whole stream and its checks (all bytes can be out before a check fails).
  void read_all() {
    if (!m_stream) return;
    m_stream->finish();
    m_limit = m_end;
  }
  bool at_end() {
    skip_space_and_comments();
    return !readable();
  }
  void skip_space_and_comments() {
    while (readable()) {
      if (is_space(*m_cursor)) ++m_cursor;
      else if (*m_cursor == '#') skip_rest_of_line();
      else break;
    }
  }
  void skip_rest_of_line() {
    while (readable() && *m_cursor != '\n') ++m_cursor;
  }
  std::string token() {
    const char* start = m_cursor;
    while (readable() && !is_space(*m_cursor) && *m_cursor != '#') ++m_cursor;
    return std::string(start, m_cursor);
  }
  std::string next_token_for_message() {
    read_all();
    const char* start = m_cursor;
    const char* stop = start;
    while (stop < m_end && !is_space(*stop) && stop - start < 32) ++stop;
    return std::string(start, stop);
  }
  // A number that begins before m_limit ends before it (the bytes up to it end with white
  // space), so from_chars stops at m_limit.
  double real(const char* what) {
    skip_space_and_comments();
    if (!readable()) fail(std::string("truncated: expected ") + what + ", reached the end of the file");
    double value = 0;
    const char* start = (*m_cursor == '+') ? m_cursor + 1 : m_cursor;
    auto [next, error] = std::from_chars(start, m_limit, value);
    if (error != std::errc() || (next < m_limit && !is_space(*next) && *next != '#'))
      fail(std::string("expected ") + what + ", found '" + next_token_for_message() + "'");
    m_cursor = next;
    return value;
  }
  long long integer(const char* what) {
    skip_space_and_comments();
    if (!readable()) fail(std::string("truncated: expected ") + what + ", reached the end of the file");
    long long value = 0;
    const char* start = (*m_cursor == '+') ? m_cursor + 1 : m_cursor;
    auto [next, error] = std::from_chars(start, m_limit, value);
    if (error != std::errc() || (next < m_limit && !is_space(*next) && *next != '#'))
      fail(std::string("expected ") + what + " (an integer), found '" + next_token_for_message() + "'");
    m_cursor = next;
    return value;
  }

  std::string m_path;
  const char* m_begin;
  const char* m_cursor;
  const char* m_end;
  const char* m_limit;  ///< the end of what may be read now (m_end without a stream)
  Streamed_content* m_stream;
};

}  // namespace

Polygon_soup read_off(const std::string& path, const std::string& content) {
  return Off_parser(path, content.data(), content.size(), nullptr).parse();
}

Polygon_soup read_off(const std::string& path, Streamed_content& content) {
  return Off_parser(path, content.data(), content.size(), &content).parse();
}

}  // namespace internal
}  // namespace isomatch
