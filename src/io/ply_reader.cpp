// PLY files: ASCII, binary little and big endian.
#include <isomatch/internal/mesh_readers.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <sstream>

namespace isomatch {
namespace internal {
namespace {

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
    while (m_cursor < m_end && is_space(*m_cursor)) ++m_cursor;
  }
  /// The next ASCII number token.
  std::pair<const char*, const char*> token() {
    skip_space();
    const char* start = m_cursor;
    while (m_cursor < m_end && !is_space(*m_cursor)) ++m_cursor;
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

}  // namespace

Polygon_soup read_ply(const std::string& path, const std::string& content) {
  return Ply_parser(path, content).parse();
}

}  // namespace internal
}  // namespace isomatch
