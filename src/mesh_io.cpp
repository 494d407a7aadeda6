#include <isomatch/mesh_io.h>

#include <isomatch/internal/triangle_arrays.h>

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <boost/iostreams/copy.hpp>
#include <boost/iostreams/filter/gzip.hpp>
#include <boost/iostreams/filter/lzma.hpp>
#include <boost/iostreams/filtering_stream.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>
#include <sys/stat.h>
#include <unordered_map>

namespace isomatch {
namespace {

/// Whether `s` ends with the lower-case `suffix`, ignoring the case of `s` (MESH.OFF is an OFF file).
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char lower, char c) { return std::tolower(static_cast<unsigned char>(c)) == lower; });
}

enum class Compression { none, xz, gzip };
enum class Format { off, ply, obj, stl };

std::string strip_compression_suffix(const std::string& path) {
  for (const char* suffix : {".xz", ".gz"})
    if (ends_with(path, suffix)) return path.substr(0, path.size() - std::strlen(suffix));
  return path;
}

Format format_of(const std::string& path) {
  const std::string base = strip_compression_suffix(path);
  if (ends_with(base, ".off")) return Format::off;
  if (ends_with(base, ".ply")) return Format::ply;
  if (ends_with(base, ".obj")) return Format::obj;
  if (ends_with(base, ".stl")) return Format::stl;
  throw Input_error(path + ": unknown mesh format (expected .off, .ply, .obj or .stl, optionally .xz or .gz)");
}

/// The whole (decompressed) content of a file. Compression is recognized by magic bytes, so a
/// mislabelled file still reads, and a corrupted or truncated stream is an error, not garbage.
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
      if (std::isspace(static_cast<unsigned char>(*m_cursor))) ++m_cursor;
      else if (*m_cursor == '#') skip_rest_of_line();
      else break;
    }
  }
  void skip_rest_of_line() {
    while (m_cursor < m_end && *m_cursor != '\n') ++m_cursor;
  }
  std::string token() {
    const char* start = m_cursor;
    while (m_cursor < m_end && !std::isspace(static_cast<unsigned char>(*m_cursor)) && *m_cursor != '#') ++m_cursor;
    return std::string(start, m_cursor);
  }
  std::string next_token_for_message() {
    const char* start = m_cursor;
    const char* stop = start;
    while (stop < m_end && !std::isspace(static_cast<unsigned char>(*stop)) && stop - start < 32) ++stop;
    return std::string(start, stop);
  }
  double real(const char* what) {
    skip_space_and_comments();
    if (m_cursor >= m_end) fail(std::string("truncated: expected ") + what + ", reached the end of the file");
    double value = 0;
    const char* start = (*m_cursor == '+') ? m_cursor + 1 : m_cursor;
    auto [next, error] = std::from_chars(start, m_end, value);
    if (error != std::errc() || (next < m_end && !std::isspace(static_cast<unsigned char>(*next)) && *next != '#'))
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
    if (error != std::errc() || (next < m_end && !std::isspace(static_cast<unsigned char>(*next)) && *next != '#'))
      fail(std::string("expected ") + what + " (an integer), found '" + next_token_for_message() + "'");
    m_cursor = next;
    return value;
  }

  std::string m_path;
  const char* m_begin;
  const char* m_cursor;
  const char* m_end;
};

/// A PLY parser over the in-memory content (ASCII, binary little and big endian). CGAL's reader
/// trusts the header: a property before any element is written through a null pointer, integer
/// coordinates are read through a failed cast, an element without properties or a list that
/// declares billions of entries loops or allocates without bound. This one checks the header and
/// bounds every count by the bytes left in the file.
class Ply_parser {
 public:
  Ply_parser(const std::string& path, const std::string& content)
      : m_path(path), m_cursor(content.data()), m_end(content.data() + content.size()) {}

  Polygon_soup parse() {
    read_header();
    Polygon_soup soup;
    for (const Element& element : m_elements) {
      m_element = &element;
      for (m_item = 0; m_item < element.count; ++m_item) {
        std::array<double, 3> point{};
        std::vector<std::size_t> polygon;
        for (const Property& property : element.properties) {
          if (property.list) {
            const std::int64_t entries = integer(property.count_type);
            if (entries < 0) fail("negative list length");
            const std::size_t entry_bytes = m_encoding == Encoding::ascii ? 2 : size_of(property.type);
            if (static_cast<std::uint64_t>(entries) > (bytes_left() + 1) / entry_bytes)
              fail("a list of " + std::to_string(entries) + " entries does not fit in the file");
            if (!property.vertex_indices) {
              for (std::int64_t i = 0; i < entries; ++i) real(property.type);
              continue;
            }
            polygon.reserve(static_cast<std::size_t>(entries));
            for (std::int64_t i = 0; i < entries; ++i) {
              const std::int64_t index = integer(property.type);
              if (index < 0) fail("negative vertex index " + std::to_string(index));
              polygon.push_back(static_cast<std::size_t>(index));
            }
          } else {
            const double value = real(property.type);
            if (property.axis >= 0) point[property.axis] = value;
          }
        }
        if (&element == m_vertices) soup.points.push_back(point);
        if (&element == m_faces) soup.polygons.push_back(std::move(polygon));
      }
    }
    m_element = nullptr;
    if (m_encoding == Encoding::ascii) skip_space();
    if (m_cursor != m_end) fail("data after the last element (wrong counts in the header?)");
    for (const auto& polygon : soup.polygons)
      for (std::size_t index : polygon)
        if (index >= soup.points.size())
          throw Input_error(m_path + ": a face refers to vertex " + std::to_string(index) + " of " +
                            std::to_string(soup.points.size()));
    return soup;
  }

 private:
  enum class Encoding { ascii, little_endian, big_endian };
  enum class Scalar { int8, uint8, int16, uint16, int32, uint32, float32, float64 };
  struct Property {
    std::string name;
    Scalar type = Scalar::float32;  // of the entries, for a list
    bool list = false;
    Scalar count_type = Scalar::uint8;
    int axis = -1;                  // 0, 1, 2 for the x, y, z of the vertex element
    bool vertex_indices = false;    // the index list of the face element
  };
  struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> properties;
  };

  static std::size_t size_of(Scalar s) {
    static const std::size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    return sizes[static_cast<int>(s)];
  }
  static bool is_integer(Scalar s) { return s != Scalar::float32 && s != Scalar::float64; }

  [[noreturn]] void fail(const std::string& what) const {
    std::string where;
    if (m_element) where = "element '" + m_element->name + "' item " + std::to_string(m_item) + ": ";
    else if (m_in_header) where = "header line " + std::to_string(m_header_line) + ": ";
    throw Input_error(m_path + ": malformed or truncated PLY file (" + where + what + ")");
  }
  std::size_t bytes_left() const { return static_cast<std::size_t>(m_end - m_cursor); }

  Scalar scalar(const std::string& name) const {
    static const char* const names[][2] = {{"char", "int8"},   {"uchar", "uint8"}, {"short", "int16"},
                                           {"ushort", "uint16"}, {"int", "int32"},   {"uint", "uint32"},
                                           {"float", "float32"}, {"double", "float64"}};
    for (int i = 0; i < 8; ++i)
      if (name == names[i][0] || name == names[i][1]) return static_cast<Scalar>(i);
    fail("unknown property type '" + name + "'");
  }

  void read_header() {
    bool format_seen = false;
    while (true) {
      if (m_cursor >= m_end) fail("no end_header line");
      const char* end_of_line = std::find(m_cursor, m_end, '\n');
      std::istringstream line(std::string(m_cursor, end_of_line));
      m_cursor = end_of_line < m_end ? end_of_line + 1 : m_end;
      ++m_header_line;
      std::vector<std::string> words;
      for (std::string word; line >> word;) words.push_back(word);
      if (m_header_line == 1) {
        if (words.size() != 1 || words[0] != "ply") fail("the file does not start with 'ply'");
        continue;
      }
      if (words.empty()) fail("empty header line");
      const std::string& keyword = words[0];
      if (keyword == "comment" || keyword == "obj_info") continue;
      if (keyword == "format") {
        if (format_seen || words.size() != 3) fail("expected one line 'format <encoding> 1.0'");
        if (words[1] == "ascii") m_encoding = Encoding::ascii;
        else if (words[1] == "binary_little_endian") m_encoding = Encoding::little_endian;
        else if (words[1] == "binary_big_endian") m_encoding = Encoding::big_endian;
        else fail("unknown encoding '" + words[1] + "'");
        format_seen = true;
        continue;
      }
      if (!format_seen) fail("expected the format line before '" + keyword + "'");
      if (keyword == "end_header") {
        if (words.size() != 1) fail("text after end_header");
        break;
      }
      if (keyword == "element") {
        Element element;
        if (words.size() != 3 || !parse_count(words[2], element.count)) fail("expected 'element <name> <count>'");
        element.name = words[1];
        m_elements.push_back(std::move(element));
        continue;
      }
      if (keyword != "property") fail("unknown header keyword '" + keyword + "'");
      if (m_elements.empty()) fail("a property before any element");
      Property property;
      if (words.size() == 3 && words[1] != "list") {
        property.type = scalar(words[1]);
      } else if (words.size() == 5 && words[1] == "list") {
        property.list = true;
        property.count_type = scalar(words[2]);
        property.type = scalar(words[3]);
        if (!is_integer(property.count_type)) fail("the length of list '" + words[4] + "' must have an integer type");
      } else {
        fail("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      property.name = words.back();
      for (const Property& other : m_elements.back().properties)
        if (other.name == property.name) fail("property '" + property.name + "' appears twice");
      m_elements.back().properties.push_back(std::move(property));
    }
    m_in_header = false;
    check_elements();
  }

  static bool parse_count(const std::string& text, std::uint64_t& count) {
    const auto [next, error] = std::from_chars(text.data(), text.data() + text.size(), count);
    return error == std::errc() && next == text.data() + text.size();
  }

  /// The vertex and face elements, their properties, and counts the file can hold.
  void check_elements() {
    for (Element& element : m_elements) {
      const bool vertices = element.name == "vertex" || element.name == "vertices";
      const bool faces = element.name == "face" || element.name == "faces";
      if ((vertices && m_vertices) || (faces && m_faces)) fail("two " + element.name + " elements");
      if (vertices) m_vertices = &element;
      if (faces) m_faces = &element;
    }
    if (!m_vertices) fail("no vertex element");
    for (int axis = 0; axis < 3; ++axis) {
      const std::string name(1, "xyz"[axis]);
      const auto it = std::find_if(m_vertices->properties.begin(), m_vertices->properties.end(),
                                   [&](const Property& p) { return p.name == name; });
      if (it == m_vertices->properties.end() || it->list) fail("the vertex element has no number property '" + name + "'");
      it->axis = axis;
    }
    if (m_faces) {
      auto is_index_list = [](const Property& p, const char* name) { return p.name == name && p.list && is_integer(p.type); };
      auto it = std::find_if(m_faces->properties.begin(), m_faces->properties.end(),
                             [&](const Property& p) { return is_index_list(p, "vertex_indices"); });
      if (it == m_faces->properties.end())
        it = std::find_if(m_faces->properties.begin(), m_faces->properties.end(),
                          [&](const Property& p) { return is_index_list(p, "vertex_index"); });
      if (it == m_faces->properties.end()) fail("the face element has no integer list 'vertex_indices'");
      it->vertex_indices = true;
    }
    // Every item takes at least one byte per number in binary, and a digit and a separator in
    // ASCII (but for the last one of the file).
    std::uint64_t budget = bytes_left() + 1;
    for (const Element& element : m_elements) {
      std::uint64_t item_bytes = 0;
      for (const Property& p : element.properties)
        item_bytes += m_encoding == Encoding::ascii ? 2 : size_of(p.list ? p.count_type : p.type);
      if (item_bytes == 0 && element.count > 0) fail("element '" + element.name + "' has no properties");
      if (item_bytes > 0 && element.count > budget / item_bytes)
        fail("the header declares " + std::to_string(element.count) + " items of element '" + element.name +
             "', more than the file can hold");
      budget -= element.count * item_bytes;
    }
  }

  void skip_space() {
    while (m_cursor < m_end && std::isspace(static_cast<unsigned char>(*m_cursor))) ++m_cursor;
  }
  /// The next ASCII number token.
  std::pair<const char*, const char*> token() {
    skip_space();
    const char* start = m_cursor;
    while (m_cursor < m_end && !std::isspace(static_cast<unsigned char>(*m_cursor))) ++m_cursor;
    if (start == m_cursor) fail("truncated: expected a number, reached the end of the file");
    return {*start == '+' ? start + 1 : start, m_cursor};
  }
  /// The bits of the next binary value of type `type`, in the low bytes.
  std::uint64_t bits(Scalar type) {
    const std::size_t size = size_of(type);
    if (bytes_left() < size) fail("truncated: the file ends inside a value");
    const auto* bytes = reinterpret_cast<const unsigned char*>(m_cursor);
    m_cursor += size;
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < size; ++i)
      value |= std::uint64_t(bytes[m_encoding == Encoding::little_endian ? i : size - 1 - i]) << (8 * i);
    return value;
  }
  std::int64_t integer(Scalar type) {
    static const std::int64_t low[] = {INT8_MIN, 0, INT16_MIN, 0, INT32_MIN, 0};
    static const std::int64_t high[] = {INT8_MAX, UINT8_MAX, INT16_MAX, UINT16_MAX, INT32_MAX, UINT32_MAX};
    if (!is_integer(type)) fail("a list length or vertex index of a floating-point type");
    if (m_encoding == Encoding::ascii) {
      const auto [start, stop] = token();
      std::int64_t value = 0;
      const auto [next, error] = std::from_chars(start, stop, value);
      if (error != std::errc() || next != stop || value < low[static_cast<int>(type)] ||
          value > high[static_cast<int>(type)])
        fail("expected an integer in the range of its type, found '" + std::string(start, stop).substr(0, 32) + "'");
      return value;
    }
    const std::uint64_t raw = bits(type);
    switch (type) {
      case Scalar::int8: return static_cast<std::int8_t>(raw);
      case Scalar::int16: return static_cast<std::int16_t>(raw);
      case Scalar::int32: return static_cast<std::int32_t>(raw);
      default: return static_cast<std::int64_t>(raw);
    }
  }
  double real(Scalar type) {
    if (is_integer(type)) return static_cast<double>(integer(type));
    if (m_encoding == Encoding::ascii) {
      const auto [start, stop] = token();
      double value = 0;
      const auto [next, error] = std::from_chars(start, stop, value);
      if (error != std::errc() || next != stop) fail("expected a number, found '" + std::string(start, stop).substr(0, 32) + "'");
      return value;
    }
    const std::uint64_t raw = bits(type);
    if (type == Scalar::float64) {
      double value;
      std::memcpy(&value, &raw, 8);
      return value;
    }
    float value;
    const std::uint32_t low_bits = static_cast<std::uint32_t>(raw);
    std::memcpy(&value, &low_bits, 4);
    return value;
  }

  std::string m_path;
  const char* m_cursor;
  const char* m_end;
  Encoding m_encoding = Encoding::ascii;
  std::vector<Element> m_elements;
  Element* m_vertices = nullptr;
  Element* m_faces = nullptr;
  bool m_in_header = true;
  std::size_t m_header_line = 0;
  const Element* m_element = nullptr;  // being read, for messages
  std::uint64_t m_item = 0;
};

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

/// Reads OBJ and STL with CGAL's readers into a soup.
Polygon_soup read_with_cgal(const std::string& path, const std::string& content, Format format) {
  if (format == Format::stl) check_binary_stl_coordinates(path, content);
  std::istringstream in(content, std::ios::binary);
  std::vector<Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  switch (format) {
    case Format::obj: ok = CGAL::IO::read_OBJ(in, points, polygons); break;
    case Format::stl: ok = CGAL::IO::read_STL(in, points, polygons); break;
    case Format::off:
    case Format::ply: break;
  }
  // CGAL reads an STL file that fails as ASCII once more as binary, and takes anything shorter
  // than a binary header (84 bytes) for an empty binary file: a short ASCII file cut before its
  // "endsolid" would then read as its complete facets only.
  if (format == Format::stl && ok && content.size() < 84 && content.find("endsolid") == std::string::npos) ok = false;
  if (!ok) throw Input_error(path + ": malformed or truncated file (the reader rejected it)");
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

double polygon_area(const Polygon_soup& soup, const std::vector<std::size_t>& polygon) {
  // Newell's normal: its length is twice the area of a planar polygon.
  double n[3] = {0, 0, 0};
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const auto& a = soup.points[polygon[i]];
    const auto& b = soup.points[polygon[(i + 1) % polygon.size()]];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

void note(Mesh_report& report, std::size_t count, const std::string& what) {
  if (count > 0) report.changes.push_back(std::to_string(count) + " " + what);
}

std::uint64_t edge_key(std::size_t a, std::size_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}

std::string point_text(const std::array<double, 3>& p) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}


using Triangle = std::array<std::uint32_t, 3>;

std::string face_text(const Polygon_soup& soup, const Triangle& t) {
  return point_text(soup.points[t[0]]) + ", " + point_text(soup.points[t[1]]) + ", " + point_text(soup.points[t[2]]);
}

double triangle_area(const Polygon_soup& soup, const Triangle& t) {
  return polygon_area(soup, {t[0], t[1], t[2]});
}

/// Exact duplicates of a point are one vertex (STL files and some exporters repeat them).
void merge_duplicate_points(Polygon_soup& soup, Mesh_report& report) {
  std::vector<std::uint32_t> order(soup.points.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return soup.points[a] < soup.points[b] || (soup.points[a] == soup.points[b] && a < b);
  });
  std::vector<std::uint32_t> canonical(soup.points.size());
  std::size_t merged = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const bool same = i > 0 && soup.points[order[i]] == soup.points[order[i - 1]];
    canonical[order[i]] = same ? canonical[order[i - 1]] : order[i];
    merged += same;
  }
  if (merged == 0) return;
  for (auto& polygon : soup.polygons)
    for (auto& index : polygon) index = canonical[index];
  report.merged_duplicate_points = merged;
  note(report, merged, "duplicated points merged");
}

/// Polygons with more than three corners are split by ear clipping in the plane of their Newell
/// normal (quadrilaterals along the shorter diagonal); a corner used twice is a zero-area face.
std::vector<Triangle> triangulate(const Polygon_soup& soup, const std::string& source, Mesh_report& report) {
  std::vector<Triangle> triangles;
  triangles.reserve(soup.polygons.size());
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    const auto& polygon = soup.polygons[f];
    std::vector<std::size_t> sorted = polygon;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
      throw Invalid_mesh_error(source + ": face " + std::to_string(f) +
                               " is degenerate (zero area: it uses one vertex twice)");
    auto corner = [&](std::size_t i) { return static_cast<std::uint32_t>(polygon[i % polygon.size()]); };
    if (polygon.size() == 3) {
      triangles.push_back({corner(0), corner(1), corner(2)});
      continue;
    }
    ++report.triangulated_polygons;
    double n[3] = {0, 0, 0};  // Newell's normal
    for (std::size_t i = 0; i < polygon.size(); ++i) {
      const auto& a = soup.points[corner(i)];
      const auto& b = soup.points[corner(i + 1)];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    if (polygon.size() == 4) {
      auto length2 = [&](std::size_t a, std::size_t b) {
        double d = 0;
        for (int c = 0; c < 3; ++c) d += std::pow(soup.points[a][c] - soup.points[b][c], 2);
        return d;
      };
      // Whether triangle (a, b, c) of the quadrilateral turns like the polygon: false for the
      // triangle on the wrong side of a diagonal that runs outside a non-convex quadrilateral.
      auto turns_with_polygon = [&](std::size_t a, std::size_t b, std::size_t c) {
        const auto &pa = soup.points[corner(a)], &pb = soup.points[corner(b)], &pc = soup.points[corner(c)];
        const double u[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        const double v[3] = {pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
        return (u[1] * v[2] - u[2] * v[1]) * n[0] + (u[2] * v[0] - u[0] * v[2]) * n[1] +
                   (u[0] * v[1] - u[1] * v[0]) * n[2] > 0;
      };
      // The shorter diagonal, unless it lies outside (then the other one is inside).
      bool diagonal_02 = length2(polygon[0], polygon[2]) <= length2(polygon[1], polygon[3]);
      if (diagonal_02 && !(turns_with_polygon(0, 1, 2) && turns_with_polygon(0, 2, 3))) diagonal_02 = false;
      else if (!diagonal_02 && !(turns_with_polygon(1, 2, 3) && turns_with_polygon(1, 3, 0))) diagonal_02 = true;
      if (diagonal_02) {
        triangles.push_back({corner(0), corner(1), corner(2)});
        triangles.push_back({corner(0), corner(2), corner(3)});
      } else {
        triangles.push_back({corner(1), corner(2), corner(3)});
        triangles.push_back({corner(1), corner(3), corner(0)});
      }
      continue;
    }
    // Ear clipping in the projection that drops the Newell normal's largest axis.
    const int drop = std::fabs(n[0]) > std::fabs(n[1]) ? (std::fabs(n[0]) > std::fabs(n[2]) ? 0 : 2)
                                                        : (std::fabs(n[1]) > std::fabs(n[2]) ? 1 : 2);
    const int u = (drop + 1) % 3, w = (drop + 2) % 3;
    const double orientation = n[drop] >= 0 ? 1.0 : -1.0;
    auto cross2 = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      const auto &pa = soup.points[a], &pb = soup.points[b], &pc = soup.points[c];
      return orientation * ((pb[u] - pa[u]) * (pc[w] - pa[w]) - (pb[w] - pa[w]) * (pc[u] - pa[u]));
    };
    std::vector<std::uint32_t> ring(polygon.begin(), polygon.end());
    while (ring.size() > 3) {
      bool clipped = false;
      for (std::size_t i = 0; i < ring.size() && !clipped; ++i) {
        const std::uint32_t a = ring[(i + ring.size() - 1) % ring.size()], b = ring[i], c = ring[(i + 1) % ring.size()];
        if (cross2(a, b, c) <= 0) continue;  // reflex corner
        bool empty = true;
        for (std::uint32_t p : ring)
          if (p != a && p != b && p != c && cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0) {
            empty = false;
            break;
          }
        if (!empty) continue;
        triangles.push_back({a, b, c});
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
        clipped = true;
      }
      if (!clipped)
        throw Invalid_mesh_error(source + ": face " + std::to_string(f) +
                                 " is a self-intersecting or degenerate polygon that cannot be triangulated");
    }
    triangles.push_back({ring[0], ring[1], ring[2]});
  }
  note(report, report.triangulated_polygons, "polygons with more than 3 corners triangulated");
  return triangles;
}

/// Zero-area faces make the cotangent Laplacian undefined: reject them, saying where.
void check_zero_area(const Polygon_soup& soup, const std::vector<Triangle>& triangles, const std::string& source) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const auto& t : triangles)
    for (std::uint32_t v : t)
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], soup.points[v][c]), hi[c] = std::max(hi[c], soup.points[v][c]);
  double diagonal2 = 0;
  for (int c = 0; c < 3; ++c) diagonal2 += (hi[c] - lo[c]) * (hi[c] - lo[c]);
  std::size_t zero = 0, first = 0;
  for (std::size_t f = 0; f < triangles.size(); ++f)
    if (!(triangle_area(soup, triangles[f]) > 1e-14 * diagonal2) && zero++ == 0) first = f;
  if (zero > 0)
    throw Invalid_mesh_error(source + ": " + std::to_string(zero) + " zero-area triangle" + (zero > 1 ? "s" : "") +
                             " (first: triangle " + std::to_string(first) + " with corners " +
                             face_text(soup, triangles[first]) +
                             "); remove or repair them before computing a spectrum");
}

void remove_duplicate_faces(std::vector<Triangle>& triangles, Mesh_report& report) {
  using Key = unsigned __int128;  // the sorted corners packed, compared in one instruction
  std::vector<std::pair<Key, std::uint32_t>> keyed(triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    Triangle t = triangles[f];
    std::sort(t.begin(), t.end());
    keyed[f] = {(Key(t[0]) << 64) | (Key(t[1]) << 32) | Key(t[2]), static_cast<std::uint32_t>(f)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<char> keep(triangles.size(), 1);
  for (std::size_t i = 1; i < keyed.size(); ++i)
    if (keyed[i].first == keyed[i - 1].first) keep[keyed[i].second] = 0, ++report.removed_duplicate_faces;
  if (report.removed_duplicate_faces == 0) return;
  std::size_t out = 0;
  for (std::size_t f = 0; f < triangles.size(); ++f)
    if (keep[f]) triangles[out++] = triangles[f];
  triangles.resize(out);
  note(report, report.removed_duplicate_faces, "duplicated faces removed");
}

/// Every undirected edge must lie in at most two triangles (else: error). Returns whether the
/// orientation is consistent, i.e. the two triangles of every interior edge traverse it in
/// opposite directions.
bool check_edges(const Polygon_soup& soup, const std::vector<Triangle>& triangles, const std::string& source) {
  std::vector<std::uint64_t> edges;  // (min << 32 | max) << 1 | direction
  edges.reserve(triangles.size() * 3);
  for (const auto& t : triangles)
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = t[c], b = t[(c + 1) % 3];
      edges.push_back((edge_key(a, b) << 1) | (a < b ? 0u : 1u));
    }
  std::sort(edges.begin(), edges.end());
  bool consistent = true;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && (edges[j] >> 1) == (edges[i] >> 1)) ++j;
    if (j - i > 2) {
      const std::uint32_t a = static_cast<std::uint32_t>(edges[i] >> 33), b = static_cast<std::uint32_t>((edges[i] >> 1) & 0xffffffffu);
      throw Invalid_mesh_error(source + ": non-manifold edge between vertices " + std::to_string(a) + " " +
                               point_text(soup.points[a]) + " and " + std::to_string(b) + " " +
                               point_text(soup.points[b]) + " (in " + std::to_string(j - i) + " faces)");
    }
    if (j - i == 2 && edges[i] == edges[i + 1]) consistent = false;
    i = j;
  }
  return consistent;
}

/// The first vertex whose faces do not form a single fan (faces joined through the edges at the
/// vertex), or SIZE_MAX. Independent of the orientation; every edge must be in at most 2 faces.
std::size_t first_non_manifold_vertex(std::size_t vertices, const std::vector<Triangle>& triangles) {
  // Corner 3f+c is the vertex triangles[f][c] in face f; the corners of a vertex in the two faces
  // of an edge at it belong to the same fan.
  std::vector<std::uint32_t> parent(3 * triangles.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto corner_of = [&](std::uint32_t f, std::uint32_t v) {
    const Triangle& t = triangles[f];
    return 3 * f + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(3 * triangles.size());
  for (std::uint32_t f = 0; f < triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) keyed.push_back({edge_key(triangles[f][c], triangles[f][(c + 1) % 3]), f});
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t i = 0; i + 1 < keyed.size(); ++i) {
    if (keyed[i].first != keyed[i + 1].first) continue;
    const std::uint32_t f = keyed[i].second, g = keyed[i + 1].second;
    for (std::uint32_t v : {static_cast<std::uint32_t>(keyed[i].first >> 32), static_cast<std::uint32_t>(keyed[i].first)})
      parent[find(corner_of(f, v))] = find(corner_of(g, v));
  }
  std::vector<std::uint32_t> fan(vertices, UINT32_MAX);
  for (std::uint32_t k = 0; k < parent.size(); ++k) {
    const std::uint32_t v = triangles[k / 3][k % 3], root = find(k);
    if (fan[v] == UINT32_MAX) fan[v] = root;
    else if (fan[v] != root) return v;
  }
  return SIZE_MAX;
}

/// CGAL orients the soup; if it has to split vertices to do so, a vertex is non-manifold or the
/// surface is not orientable (a Moebius strip is cut open): the fans at the vertices tell which.
void reorient(const Polygon_soup& soup, std::vector<Triangle>& triangles, const std::string& source,
              Mesh_report& report) {
  std::vector<Point_3> points;
  points.reserve(soup.points.size());
  for (const auto& p : soup.points) points.emplace_back(p[0], p[1], p[2]);
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(triangles.size());
  for (const auto& t : triangles) polygons.push_back({t[0], t[1], t[2]});
  const std::size_t point_count = points.size();
  const bool oriented = CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons);
  if (points.size() != point_count) {
    const std::size_t v = first_non_manifold_vertex(point_count, triangles);
    if (v != SIZE_MAX)
      throw Invalid_mesh_error(source + ": non-manifold vertex " + std::to_string(v) + " " + point_text(soup.points[v]) +
                               ": its faces form more than one fan");
    throw Invalid_mesh_error(source + ": the faces cannot be oriented consistently (non-orientable surface)");
  }
  if (!oriented || !CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons))
    throw Invalid_mesh_error(source + ": the faces cannot be oriented consistently (non-orientable surface)");
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle flipped = {static_cast<std::uint32_t>(polygons[f][0]), static_cast<std::uint32_t>(polygons[f][1]),
                              static_cast<std::uint32_t>(polygons[f][2])};
    if (flipped != triangles[f]) ++report.reoriented_faces;
    triangles[f] = flipped;
  }
  note(report, report.reoriented_faces, "faces reoriented for a consistent orientation");
}

/// Components through shared vertices; by default the one of largest area is kept.
void keep_components(const Polygon_soup& soup, std::vector<Triangle>& triangles, bool keep_all, Mesh_report& report) {
  std::vector<std::uint32_t> parent(soup.points.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : triangles)
    for (int c = 1; c < 3; ++c) {
      const std::uint32_t a = find(t[0]), b = find(t[c]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<double> area(soup.points.size(), 0.0);
  for (const auto& t : triangles) area[find(t[0])] += triangle_area(soup, t);
  std::uint32_t best = 0;
  for (std::uint32_t r = 0; r < area.size(); ++r) {
    if (area[r] > 0) ++report.components;
    if (area[r] > area[best]) best = r;
  }
  if (report.components <= 1 || keep_all) return;
  std::vector<char> in_kept(soup.points.size(), 0), in_dropped(soup.points.size(), 0);
  std::size_t out = 0;
  for (const auto& t : triangles) {
    const bool kept = find(t[0]) == best;
    for (std::uint32_t v : t) (kept ? in_kept : in_dropped)[v] = 1;
    if (kept) triangles[out++] = t;
  }
  triangles.resize(out);
  report.dropped_component_vertices = static_cast<std::size_t>(std::count(in_dropped.begin(), in_dropped.end(), 1));
  report.changes.push_back("kept the largest of " + std::to_string(report.components) + " components, dropped " +
                           std::to_string(report.dropped_component_vertices) + " vertices");
}

/// Points no kept triangle uses are removed (isolated vertices, merged duplicates, dropped
/// components); only the isolated ones are reported as such.
void remove_unreferenced_points(Polygon_soup& soup, std::vector<Triangle>& triangles, Mesh_report& report) {
  std::vector<std::uint32_t> new_index(soup.points.size(), UINT32_MAX);
  for (const auto& t : triangles)
    for (std::uint32_t v : t) new_index[v] = 0;
  std::size_t used = 0;
  for (std::size_t v = 0; v < soup.points.size(); ++v)
    if (new_index[v] == 0) {
      new_index[v] = static_cast<std::uint32_t>(used);
      soup.points[used++] = soup.points[v];
    }
  const std::size_t unused = soup.points.size() - used;
  report.removed_isolated_vertices = unused - report.dropped_component_vertices - report.merged_duplicate_points;
  note(report, report.removed_isolated_vertices, "isolated vertices removed");
  if (unused == 0) return;
  soup.points.resize(used);
  for (auto& t : triangles)
    for (auto& v : t) v = new_index[v];
}

/// Builds the halfedge structure of an oriented manifold triangle mesh directly: several times
/// faster than the general polygon-soup converter, which matters on TOSCA-size meshes.
/// A vertex whose faces form several fans is non-manifold: the halfedge structure cannot hold it,
/// which shows as two border halfedges leaving it or as a rotation around it that misses faces.
Mesh build_surface_mesh(const internal::Triangle_arrays& arrays, const std::string& source) {
  using Halfedge = Mesh::Halfedge_index;
  const std::size_t n = arrays.points.size(), m = arrays.triangles.size();
  // Directed edge 3f+c runs from corner c to corner c+1 of triangle f. Sorting them by
  // undirected key puts the two halves of an interior edge next to each other.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(3 * m);
  for (std::size_t f = 0; f < m; ++f)
    for (int c = 0; c < 3; ++c)
      keyed[3 * f + c] = {edge_key(arrays.triangles[f][c], arrays.triangles[f][(c + 1) % 3]),
                          static_cast<std::uint32_t>(3 * f + c)};
  std::sort(keyed.begin(), keyed.end());
  auto source_of = [&](std::uint32_t d) { return arrays.triangles[d / 3][d % 3]; };
  auto target_of = [&](std::uint32_t d) { return arrays.triangles[d / 3][(d % 3 + 1) % 3]; };

  Mesh mesh;
  mesh.reserve(static_cast<Mesh::size_type>(n), static_cast<Mesh::size_type>(keyed.size()),
               static_cast<Mesh::size_type>(m));
  for (const auto& p : arrays.points) mesh.add_vertex(Point_3(p[0], p[1], p[2]));
  std::vector<Halfedge> halfedge_of(3 * m);
  for (std::size_t i = 0; i < keyed.size();) {
    const std::uint32_t d = keyed[i].second;
    const Halfedge h = mesh.add_edge(Mesh::Vertex_index(source_of(d)), Mesh::Vertex_index(target_of(d)));
    halfedge_of[d] = h;
    if (i + 1 < keyed.size() && keyed[i + 1].first == keyed[i].first) {
      halfedge_of[keyed[i + 1].second] = mesh.opposite(h);
      i += 2;
    } else {
      i += 1;
    }
  }
  for (std::size_t f = 0; f < m; ++f) {
    const Mesh::Face_index face = mesh.add_face();
    const Halfedge* h = &halfedge_of[3 * f];
    for (int c = 0; c < 3; ++c) {
      mesh.set_face(h[c], face);
      mesh.set_next(h[c], h[(c + 1) % 3]);
      mesh.set_halfedge(mesh.target(h[c]), h[c]);
    }
    mesh.set_halfedge(face, h[0]);
  }
  // Border halfedges (no face): link each to the border halfedge leaving its target, and make it
  // its target's halfedge, as Surface_mesh expects for boundary vertices.
  auto non_manifold = [&](std::size_t v) {
    const auto& p = arrays.points[v];
    return Invalid_mesh_error(source + ": non-manifold vertex " + std::to_string(v) + " (" + std::to_string(p[0]) +
                              ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) +
                              "): its faces form more than one fan");
  };
  std::vector<Halfedge> border_out(n, Mesh::null_halfedge());
  for (Halfedge h : mesh.halfedges())
    if (mesh.face(h) == Mesh::null_face()) {
      const std::size_t v = static_cast<std::size_t>(mesh.source(h));
      if (border_out[v] != Mesh::null_halfedge()) throw non_manifold(v);
      border_out[v] = h;
    }
  for (Halfedge h : mesh.halfedges()) {
    if (mesh.face(h) != Mesh::null_face()) continue;
    mesh.set_next(h, border_out[static_cast<std::size_t>(mesh.target(h))]);
    mesh.set_halfedge(mesh.target(h), h);
  }
  std::vector<std::uint32_t> faces_at(n, 0);
  for (const auto& t : arrays.triangles)
    for (std::uint32_t v : t) ++faces_at[v];
  for (Mesh::Vertex_index v : mesh.vertices()) {
    std::uint32_t around = 0;
    const Halfedge start = mesh.halfedge(v);
    Halfedge h = start;
    do {
      if (mesh.face(h) != Mesh::null_face()) ++around;
      h = mesh.opposite(mesh.next(h));
    } while (h != start && around <= faces_at[static_cast<std::size_t>(v)]);
    if (around != faces_at[static_cast<std::size_t>(v)]) throw non_manifold(static_cast<std::size_t>(v));
  }
  return mesh;
}

}  // namespace

Polygon_soup read_polygon_soup(const std::string& path) {
  const Format format = format_of(path);
  const std::string content = read_file_content(path);
  if (format == Format::off) return Off_parser(path, content).parse();
  if (format == Format::ply) return Ply_parser(path, content).parse();
  return read_with_cgal(path, content, format);
}

Mesh mesh_from_polygon_soup(Polygon_soup soup, const std::string& source, bool keep_all_components,
                            Mesh_report* report_out) {
  Mesh_report report;
  report.source = source;
  report.input_vertices = soup.points.size();
  report.input_faces = soup.polygons.size();
  if (soup.points.empty()) throw Invalid_mesh_error(source + ": the mesh has no vertices");
  if (soup.polygons.empty()) throw Invalid_mesh_error(source + ": the mesh has no faces");
  if (soup.points.size() >= (std::size_t(1) << 31))
    throw Invalid_mesh_error(source + ": more than 2^31 vertices are not supported");

  for (std::size_t v = 0; v < soup.points.size(); ++v)
    for (double c : soup.points[v])
      if (!std::isfinite(c))
        throw Invalid_mesh_error(source + ": vertex " + std::to_string(v) + " has a non-finite coordinate");
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    if (soup.polygons[f].size() < 3)
      throw Invalid_mesh_error(source + ": face " + std::to_string(f) + " has fewer than 3 corners");
    for (std::size_t index : soup.polygons[f])
      if (index >= soup.points.size())
        throw Invalid_mesh_error(source + ": face " + std::to_string(f) + " refers to vertex " +
                                 std::to_string(index) + " of " + std::to_string(soup.points.size()));
  }

  merge_duplicate_points(soup, report);
  std::vector<Triangle> triangles = triangulate(soup, source, report);
  check_zero_area(soup, triangles, source);
  remove_duplicate_faces(triangles, report);
  bool consistent = check_edges(soup, triangles, source);
  if (!consistent) reorient(soup, triangles, source, report);
  keep_components(soup, triangles, keep_all_components, report);
  remove_unreferenced_points(soup, triangles, report);

  internal::Triangle_arrays arrays;
  arrays.points = std::move(soup.points);
  arrays.triangles = std::move(triangles);
  Mesh mesh = build_surface_mesh(arrays, source);
  if (report_out) *report_out = std::move(report);
  return mesh;
}

std::string mesh_name_from_path(const std::string& path) {
  std::string name = path.substr(path.find_last_of("/\\") == std::string::npos ? 0 : path.find_last_of("/\\") + 1);
  for (const char* suffix : {".xz", ".gz"})
    if (ends_with(name, suffix)) name.erase(name.size() - std::strlen(suffix));
  for (const char* suffix : {".off", ".ply", ".obj", ".stl", ".isod"})
    if (ends_with(name, suffix)) name.erase(name.size() - std::strlen(suffix));
  return name;
}

}  // namespace isomatch
