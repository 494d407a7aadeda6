// Point clouds as text: .xyz and .pts, one point per line (x y z, then optional columns such as a
// normal, an intensity or a colour, the same number on every line); a .pts file may start with a
// line holding only the number of points.
#include <isomatch/internal/mesh_readers.h>

#include <algorithm>
#include <charconv>
#include <cmath>

namespace isomatch {
namespace internal {

Polygon_soup read_xyz(const std::string& path, const std::string& content) {
  Polygon_soup soup;
  const char* cursor = content.data();
  const char* const end = content.data() + content.size();
  std::size_t line = 0, columns = 0;
  long long declared = -1;
  std::vector<double> values;
  auto fail = [&](const std::string& what) -> void {
    throw Input_error(path + ": line " + std::to_string(line) + ": " + what);
  };
  while (cursor < end) {
    const char* stop = cursor;
    while (stop < end && *stop != '\n') ++stop;
    ++line;
    values.clear();
    const char* p = cursor;
    cursor = stop < end ? stop + 1 : end;
    while (true) {
      while (p < stop && is_space(*p)) ++p;
      if (p >= stop || *p == '#') break;
      double value = 0;
      const char* start = *p == '+' ? p + 1 : p;
      auto [next, error] = std::from_chars(start, stop, value);
      if (error != std::errc() || (next < stop && !is_space(*next)))
        fail("expected a number, found '" + std::string(p, std::find_if(p, stop, is_space)).substr(0, 32) + "'");
      values.push_back(value);
      p = next;
    }
    if (values.empty()) continue;
    // The range check comes first: converting inf, NaN or a value beyond 2^53 to an integer is
    // undefined behaviour.
    if (soup.points.empty() && declared < 0 && values.size() == 1 && values[0] >= 0 && values[0] < 0x1p53 &&
        values[0] == std::floor(values[0])) {
      declared = static_cast<long long>(values[0]);  // the point count of a .pts header
      continue;
    }
    if (values.size() < 3) fail("a point needs x y z, the line holds " + std::to_string(values.size()) + " numbers");
    if (columns == 0) columns = values.size();
    if (values.size() != columns)
      fail(std::to_string(values.size()) + " numbers, the first point has " + std::to_string(columns));
    soup.points.push_back({values[0], values[1], values[2]});
  }
  if (declared >= 0 && static_cast<std::size_t>(declared) != soup.points.size())
    throw Input_error(path + ": the header declares " + std::to_string(declared) + " points, the file holds " +
                      std::to_string(soup.points.size()));
  return soup;
}

}  // namespace internal
}  // namespace isomatch
