// OFF (and NOFF, COFF, CNOFF, STOFF) files, ASCII.
#include <isomatch/internal/mesh_readers.h>

#include <algorithm>
#include <charconv>
#include <cstring>

namespace isomatch {
namespace internal {
namespace {

/// A straight OFF parser over the in-memory content: about 15x faster than CGAL's stream
/// reader on TOSCA's 3 MB files, and it can say where a file is malformed.
class Off_parser {
 public:
  Off_parser(const std::string& path, const std::string& content)
      : m_path(path), m_begin(content.data()), m_cursor(content.data()), m_end(content.data() + content.size()) {}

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
    return soup;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const long line = 1 + std::count(m_begin, m_cursor, '\n');
    throw Input_error(m_path + ": line " + std::to_string(line) + ": " + what);
  }
  bool at_end() {
    skip_space_and_comments();
    return m_cursor >= m_end;
  }
  void skip_space_and_comments() {
    while (m_cursor < m_end) {
      if (is_space(*m_cursor)) ++m_cursor;
      else if (*m_cursor == '#') skip_rest_of_line();
      else break;
    }
  }
  void skip_rest_of_line() {
    while (m_cursor < m_end && *m_cursor != '\n') ++m_cursor;
  }
  std::string token() {
    const char* start = m_cursor;
    while (m_cursor < m_end && !is_space(*m_cursor) && *m_cursor != '#') ++m_cursor;
    return std::string(start, m_cursor);
  }
  std::string next_token_for_message() {
    const char* start = m_cursor;
    const char* stop = start;
    while (stop < m_end && !is_space(*stop) && stop - start < 32) ++stop;
    return std::string(start, stop);
  }
  double real(const char* what) {
    skip_space_and_comments();
    if (m_cursor >= m_end) fail(std::string("truncated: expected ") + what + ", reached the end of the file");
    double value = 0;
    const char* start = (*m_cursor == '+') ? m_cursor + 1 : m_cursor;
    auto [next, error] = std::from_chars(start, m_end, value);
    if (error != std::errc() || (next < m_end && !is_space(*next) && *next != '#'))
      fail(std::string("expected ") + what + ", found '" + next_token_for_message() + "'");
    m_cursor = next;
    return value;
  }
  long long integer(const char* what) {
    skip_space_and_comments();
    if (m_cursor >= m_end) fail(std::string("truncated: expected ") + what + ", reached the end of the file");
    long long value = 0;
    const char* start = (*m_cursor == '+') ? m_cursor + 1 : m_cursor;
    auto [next, error] = std::from_chars(start, m_end, value);
    if (error != std::errc() || (next < m_end && !is_space(*next) && *next != '#'))
      fail(std::string("expected ") + what + " (an integer), found '" + next_token_for_message() + "'");
    m_cursor = next;
    return value;
  }

  std::string m_path;
  const char* m_begin;
  const char* m_cursor;
  const char* m_end;
};

}  // namespace

Polygon_soup read_off(const std::string& path, const std::string& content) {
  return Off_parser(path, content).parse();
}

}  // namespace internal
}  // namespace isomatch
