// From a polygon soup to a validated triangle Surface_mesh (see mesh_io.h): the checks and
// lossless repairs, in the order mesh_from_polygon_soup applies them.
#include <isomatch/mesh_io.h>

#include <isomatch/internal/mesh_readers.h>
#include <isomatch/internal/triangle_arrays.h>
#include <isomatch/internal/union_find.h>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <sstream>

namespace isomatch {
namespace {

/// `polygon` is a container of corner indices (a soup's polygon, a triangle's three corners).
template <typename Corners>
double polygon_area(const Polygon_soup& soup, const Corners& polygon) {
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

using Keyed_edges = std::vector<std::pair<std::uint64_t, std::uint32_t>>;

/// Sorts (key, payload) pairs into the order std::sort gives them (by key, then payload) in
/// linear time, for keys that begin with a smallest vertex (`key >> vertex_shift`, the rest of
/// the key below it): a counting sort by that vertex, then a sort of each vertex's few entries
/// (insertion; std::sort for the rare vertex of high degree, where insertion is quadratic). The
/// edge and face sorts of reading a mesh had been a fifth of `isomatch info` on michael0 (315,084
/// directed edges).
template <typename Key>
void sort_by_smallest_vertex(std::vector<std::pair<Key, std::uint32_t>>& keyed, int vertex_shift) {
  auto vertex = [vertex_shift](const std::pair<Key, std::uint32_t>& e) {
    return static_cast<std::size_t>(e.first >> vertex_shift);
  };
  std::size_t largest = 0;
  for (const auto& e : keyed) largest = std::max(largest, vertex(e));
  std::vector<std::size_t> start(largest + 2, 0);
  for (const auto& e : keyed) ++start[vertex(e) + 1];
  for (std::size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<std::pair<Key, std::uint32_t>> sorted(keyed.size());
  std::vector<std::size_t> next(start.begin(), start.end() - 1);
  for (const auto& e : keyed) sorted[next[vertex(e)]++] = e;
  constexpr std::size_t insertion_limit = 32;
  for (std::size_t v = 0; v + 1 < start.size(); ++v) {
    if (start[v + 1] - start[v] > insertion_limit) {
      std::sort(sorted.begin() + static_cast<std::ptrdiff_t>(start[v]),
                sorted.begin() + static_cast<std::ptrdiff_t>(start[v + 1]));
      continue;
    }
    for (std::size_t i = start[v] + 1; i < start[v + 1]; ++i)
      for (std::size_t j = i; j > start[v] && sorted[j] < sorted[j - 1]; --j) std::swap(sorted[j], sorted[j - 1]);
  }
  keyed.swap(sorted);
}

/// Every directed edge of the triangles, from corner c to corner c + 1 of triangle f, as
/// (edge_key, 3f + c), sorted: the faces of an undirected edge next to each other, in the order
/// of their index. One list for the edge check, the fan check and the halfedge build.
Keyed_edges sorted_directed_edges(const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  Keyed_edges keyed(3 * triangles.size());
  for (std::size_t f = 0; f < triangles.size(); ++f)
    for (int c = 0; c < 3; ++c)
      keyed[3 * f + c] = {edge_key(triangles[f][c], triangles[f][(c + 1) % 3]), static_cast<std::uint32_t>(3 * f + c)};
  sort_by_smallest_vertex(keyed, 32);
  return keyed;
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

double triangle_area(const Polygon_soup& soup, const Triangle& t) { return polygon_area(soup, t); }

/// A hash of a point's coordinates in which -0.0 and 0.0 agree (they compare equal).
std::uint64_t point_hash(const std::array<double, 3>& p) {
  std::uint64_t h = 0;
  for (double c : p) {
    const double normalized = c + 0.0;  // -0.0 + 0.0 is 0.0
    std::uint64_t bits;
    std::memcpy(&bits, &normalized, sizeof bits);
    h = (h ^ bits) * 0x9E3779B97F4A7C15ull;  // Fibonacci hashing; the top bits index the table
    h ^= h >> 29;
  }
  return h;
}

/// Exact duplicates of a point are one vertex (STL files and some exporters repeat them): each
/// point becomes the first point equal to it, found in a hash table (open addressing, at most
/// half full). A sort of the points had been a sixth of the validation of a TOSCA mesh.
void merge_duplicate_points(Polygon_soup& soup, Mesh_report& report) {
  const std::size_t n = soup.points.size();
  int bits = 1;
  while ((std::size_t(1) << bits) < 2 * n) ++bits;
  const std::size_t mask = (std::size_t(1) << bits) - 1;
  std::vector<std::uint32_t> table(mask + 1, UINT32_MAX);
  std::vector<std::uint32_t> canonical(n);
  std::size_t merged = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::array<double, 3>& p = soup.points[v];
    std::size_t slot = static_cast<std::size_t>(point_hash(p) >> (64 - bits));
    while (table[slot] != UINT32_MAX && soup.points[table[slot]] != p) slot = (slot + 1) & mask;
    if (table[slot] == UINT32_MAX) {
      table[slot] = v;
      canonical[v] = v;
    } else {
      canonical[v] = table[slot];
      ++merged;
    }
  }
  if (merged == 0) return;
  for (auto& polygon : soup.polygons)
    for (auto& index : polygon) index = canonical[index];
  report.merged_duplicate_points = merged;
  note(report, merged, "duplicated points merged");
}

/// Polygons with more than three corners are split by ear clipping in the plane of their Newell
/// normal (quadrilaterals along the shorter diagonal); a corner used twice is a zero-area face.
std::vector<Triangle> triangulate(const Polygon_soup& soup, const std::string& source, bool strict,
                                  Mesh_report& report) {
  std::vector<Triangle> triangles;
  triangles.reserve(soup.polygons.size());
  std::vector<std::size_t> without_repeats;
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    const std::vector<std::size_t>* corners = &soup.polygons[f];
    // Most soups are triangles with three different corners: taken as they are, without the
    // sorted copy below (a heap allocation per face).
    if (corners->size() == 3 && (*corners)[0] != (*corners)[1] && (*corners)[1] != (*corners)[2] &&
        (*corners)[0] != (*corners)[2]) {
      triangles.push_back({static_cast<std::uint32_t>((*corners)[0]), static_cast<std::uint32_t>((*corners)[1]),
                           static_cast<std::uint32_t>((*corners)[2])});
      continue;
    }
    std::vector<std::size_t> sorted = *corners;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      if (strict)
        throw Invalid_mesh_error(source + ": face " + std::to_string(f) +
                                 " is degenerate (zero area: it uses one vertex twice)");
      // A corner repeated in a row (an edge of length zero, often a merged duplicate point) is
      // dropped; a polygon that still repeats a corner, or keeps fewer than 3, has no well-defined
      // surface and is removed.
      without_repeats.clear();
      for (std::size_t i = 0; i < corners->size(); ++i)
        if ((*corners)[i] != (*corners)[(i + 1) % corners->size()]) without_repeats.push_back((*corners)[i]);
      sorted = without_repeats;
      std::sort(sorted.begin(), sorted.end());
      if (without_repeats.size() < 3 || std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
        ++report.removed_degenerate_faces;
        report.repaired_area_change += polygon_area(soup, *corners);
        continue;
      }
      corners = &without_repeats;
    }
    const auto& polygon = *corners;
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

/// The squared diagonal of the bounding box of the triangles' corners.
double squared_diagonal(const Polygon_soup& soup, const std::vector<Triangle>& triangles) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (const auto& t : triangles)
    for (std::uint32_t v : t)
      for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], soup.points[v][c]), hi[c] = std::max(hi[c], soup.points[v][c]);
  double diagonal2 = 0;
  for (int c = 0; c < 3; ++c) diagonal2 += (hi[c] - lo[c]) * (hi[c] - lo[c]);
  return diagonal2;
}

double squared_length(const Polygon_soup& soup, std::uint32_t a, std::uint32_t b) {
  double d = 0;
  for (int c = 0; c < 3; ++c) d += (soup.points[a][c] - soup.points[b][c]) * (soup.points[a][c] - soup.points[b][c]);
  return d;
}

/// A zero-area triangle (area at most 1e-14 of the squared bounding-box diagonal: the
/// cotangent Laplacian is undefined on it), or a needle (an edge shorter than 2^-23 of the
/// diagonal, the resolution of float coordinates: its cotangent weight, about 1/length, is
/// rounding noise). Returns the shortest edge's corner index (0, 1, 2: edge c to c+1), or -1.
int degenerate_edge(const Polygon_soup& soup, const Triangle& t, double diagonal2) {
  constexpr double needle_length2 = (1.0 / (1 << 23)) * (1.0 / (1 << 23));
  double shortest = HUGE_VAL;
  int edge = 0;
  for (int c = 0; c < 3; ++c) {
    const double l2 = squared_length(soup, t[c], t[(c + 1) % 3]);
    if (l2 < shortest) shortest = l2, edge = c;
  }
  return triangle_area(soup, t) > 1e-14 * diagonal2 && shortest > needle_length2 * diagonal2 ? -1 : edge;
}

/// Removes zero-area and needle triangles by collapsing their shortest edge into its endpoint of
/// smaller index (which keeps its position), in rounds until none is left: the collapsed
/// triangle and its neighbour across the edge vanish, and the surface around stays a surface
/// (a collapse that pinches it shows as a non-manifold edge or vertex, cut or split next).
/// The collapsed vertex moves by the edge's length: zero or float noise for a needle, at most half
/// the longest edge for a flat triangle whose third corner lies inside the opposite edge.
void collapse_degenerate_triangles(const Polygon_soup& soup, std::vector<Triangle>& triangles, Mesh_report& report) {
  const double diagonal2 = squared_diagonal(soup, triangles);
  std::vector<std::uint32_t> merged_into;  // filled at the first degenerate triangle
  auto find = [&](std::uint32_t x) {
    while (merged_into[x] != x) x = merged_into[x] = merged_into[merged_into[x]];
    return x;
  };
  double area_before = 0;
  for (int round = 0; round < 64; ++round) {
    bool collapsed = false;
    for (const Triangle& t : triangles) {
      const int edge = degenerate_edge(soup, t, diagonal2);
      if (edge < 0) continue;
      if (merged_into.empty()) {
        merged_into.resize(soup.points.size());
        std::iota(merged_into.begin(), merged_into.end(), 0u);
        for (const Triangle& u : triangles) area_before += triangle_area(soup, u);
      }
      const std::uint32_t a = find(t[edge]), b = find(t[(edge + 1) % 3]);
      if (a == b) continue;
      merged_into[std::max(a, b)] = std::min(a, b);
      ++report.collapsed_edges;
      collapsed = true;
    }
    if (!collapsed) break;
    std::size_t out = 0;
    for (Triangle t : triangles) {
      for (auto& v : t) v = find(v);
      if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) triangles[out++] = t;
      else ++report.removed_degenerate_faces;
    }
    triangles.resize(out);
  }
  if (!merged_into.empty()) {
    double area_after = 0;
    for (const Triangle& t : triangles) area_after += triangle_area(soup, t);
    report.repaired_area_change += std::fabs(area_after - area_before);
  }
  if (report.removed_degenerate_faces > 0)
    report.changes.push_back(std::to_string(report.removed_degenerate_faces) +
                             " zero-area or needle faces removed (" + std::to_string(report.collapsed_edges) +
                             " edges collapsed)");
}

/// Zero-area faces make the cotangent Laplacian undefined: reject them, saying where.
void check_zero_area(const Polygon_soup& soup, const std::vector<Triangle>& triangles, const std::string& source) {
  const double diagonal2 = squared_diagonal(soup, triangles);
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
  sort_by_smallest_vertex(keyed, 64);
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

struct Edge_check {
  bool consistent = true;          ///< the two triangles of every interior edge traverse it in opposite directions
  std::size_t non_manifold = 0;    ///< edges in more than two triangles
};

/// Every undirected edge must lie in at most two triangles (else: an error when `strict`, counted
/// otherwise), and whether the orientation is consistent. `edges` is sorted_directed_edges(triangles).
Edge_check check_edges(const Polygon_soup& soup, const std::vector<Triangle>& triangles, const Keyed_edges& edges,
                       const std::string& source, bool strict) {
  // Whether directed edge 3f + c runs from the smaller vertex to the larger one.
  auto ascending = [&](std::uint32_t d) { return triangles[d / 3][d % 3] < triangles[d / 3][(d % 3 + 1) % 3]; };
  Edge_check check;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if (j - i > 2 && !strict) {
      ++check.non_manifold;
    } else if (j - i > 2) {
      const std::uint32_t a = static_cast<std::uint32_t>(edges[i].first >> 32),
                          b = static_cast<std::uint32_t>(edges[i].first & 0xffffffffu);
      throw Invalid_mesh_error(source + ": non-manifold edge between vertices " + std::to_string(a) + " " +
                               point_text(soup.points[a]) + " and " + std::to_string(b) + " " +
                               point_text(soup.points[b]) + " (in " + std::to_string(j - i) + " faces)");
    }
    if (j - i == 2 && ascending(edges[i].second) == ascending(edges[i + 1].second)) check.consistent = false;
    i = j;
  }
  return check;
}

/// The first vertex whose faces do not form a single fan (faces joined through the edges at the
/// vertex), or SIZE_MAX. Independent of the orientation; every edge must be in at most 2 faces.
/// `keyed` is sorted_directed_edges(triangles).
std::size_t first_non_manifold_vertex(std::size_t vertices, const std::vector<Triangle>& triangles,
                                      const Keyed_edges& keyed) {
  // Corner 3f+c is the vertex triangles[f][c] in face f; the corners of a vertex in the two faces
  // of an edge at it belong to the same fan.
  internal::Union_find fans(3 * triangles.size());
  auto corner_of = [&](std::uint32_t f, std::uint32_t v) {
    const Triangle& t = triangles[f];
    return 3 * f + (t[0] == v ? 0u : t[1] == v ? 1u : 2u);
  };
  for (std::size_t i = 0; i + 1 < keyed.size(); ++i) {
    if (keyed[i].first != keyed[i + 1].first) continue;
    const std::uint32_t f = keyed[i].second / 3, g = keyed[i + 1].second / 3;
    for (std::uint32_t v : {static_cast<std::uint32_t>(keyed[i].first >> 32), static_cast<std::uint32_t>(keyed[i].first)})
      fans.unite(corner_of(f, v), corner_of(g, v));
  }
  std::vector<std::uint32_t> fan(vertices, UINT32_MAX);
  for (std::uint32_t k = 0; k < fans.size(); ++k) {
    const std::uint32_t v = triangles[k / 3][k % 3], root = fans.find(k);
    if (fan[v] == UINT32_MAX) fan[v] = root;
    else if (fan[v] != root) return v;
  }
  return SIZE_MAX;
}

/// CGAL orients the soup; if it has to split vertices to do so, a vertex is non-manifold, an
/// edge is in more than two faces, or the surface is not orientable (a Moebius strip is cut
/// open). Unless `strict`, the split vertices (one copy per fan, the faces at a non-manifold edge
/// in separate sheets) are the repair; a non-orientable surface is refused either way.
void reorient(Polygon_soup& soup, std::vector<Triangle>& triangles, const Keyed_edges& edges, const std::string& source,
              bool strict, std::size_t non_manifold_edges, Mesh_report& report) {
  std::vector<Point_3> points;
  points.reserve(soup.points.size());
  for (const auto& p : soup.points) points.emplace_back(p[0], p[1], p[2]);
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(triangles.size());
  for (const auto& t : triangles) polygons.push_back({t[0], t[1], t[2]});
  const std::size_t point_count = points.size();
  const bool oriented = CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons);
  const bool split = points.size() != point_count;
  if (split) {
    const std::size_t v = non_manifold_edges > 0 ? SIZE_MAX : first_non_manifold_vertex(point_count, triangles, edges);
    if (v != SIZE_MAX && strict)
      throw Invalid_mesh_error(source + ": non-manifold vertex " + std::to_string(v) + " " + point_text(soup.points[v]) +
                               ": its faces form more than one fan");
    if (v == SIZE_MAX && non_manifold_edges == 0)
      throw Invalid_mesh_error(source + ": the faces cannot be oriented consistently (non-orientable surface)");
    report.split_non_manifold_vertices = points.size() - point_count;
    for (std::size_t i = point_count; i < points.size(); ++i)
      soup.points.push_back({points[i].x(), points[i].y(), points[i].z()});
  }
  if ((!oriented && !split) || !CGAL::Polygon_mesh_processing::is_polygon_soup_a_polygon_mesh(polygons))
    throw Invalid_mesh_error(source + ": the faces cannot be oriented consistently (non-orientable surface)");
  for (std::size_t f = 0; f < triangles.size(); ++f) {
    const Triangle flipped = {static_cast<std::uint32_t>(polygons[f][0]), static_cast<std::uint32_t>(polygons[f][1]),
                              static_cast<std::uint32_t>(polygons[f][2])};
    if (flipped != triangles[f]) ++report.reoriented_faces;
    triangles[f] = flipped;
  }
  note(report, report.reoriented_faces, "faces reoriented for a consistent orientation");
  note(report, non_manifold_edges, "non-manifold edges (in more than two faces) cut into manifold sheets");
  note(report, report.split_non_manifold_vertices,
       "vertex copies added to split non-manifold vertices into one vertex per fan");
}

/// Components through shared vertices; by default the one of largest area is kept.
void keep_components(const Polygon_soup& soup, std::vector<Triangle>& triangles, bool keep_all, Mesh_report& report) {
  internal::Union_find components(soup.points.size());
  for (const auto& t : triangles)
    for (int c = 1; c < 3; ++c) components.unite(t[0], t[c]);
  std::vector<double> area(soup.points.size(), 0.0);
  for (const auto& t : triangles) area[components.find(t[0])] += triangle_area(soup, t);
  std::uint32_t best = 0;
  for (std::uint32_t r = 0; r < area.size(); ++r) {
    if (area[r] > 0) ++report.components;
    if (area[r] > area[best]) best = r;
  }
  if (report.components <= 1 || keep_all) return;
  std::vector<char> in_kept(soup.points.size(), 0), in_dropped(soup.points.size(), 0);
  std::size_t out = 0;
  for (const auto& t : triangles) {
    const bool kept = components.find(t[0]) == best;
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
  report.removed_isolated_vertices =
      unused - report.dropped_component_vertices - report.merged_duplicate_points - report.collapsed_edges;
  note(report, report.removed_isolated_vertices, "isolated vertices removed");
  if (unused == 0) return;
  soup.points.resize(used);
  for (auto& t : triangles)
    for (auto& v : t) v = new_index[v];
}

void link_border_and_check_fans(const internal::Triangle_arrays& arrays, const std::string& source, Mesh& mesh);

/// Builds the halfedge structure of an oriented manifold triangle mesh directly: several times
/// faster than the general polygon-soup converter, which matters on TOSCA-size meshes.
/// A vertex whose faces form several fans is non-manifold: the halfedge structure cannot hold it,
/// which shows as two border halfedges leaving it or as a rotation around it that misses faces.
Mesh build_surface_mesh(const internal::Triangle_arrays& arrays, const std::string& source) {
  using Halfedge = Mesh::Halfedge_index;
  const std::size_t n = arrays.points.size(), m = arrays.triangles.size();
  // Directed edge 3f+c runs from corner c to corner c+1 of triangle f; the two halves of an
  // interior edge are next to each other.
  const Keyed_edges keyed = sorted_directed_edges(arrays.triangles);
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
  link_border_and_check_fans(arrays, source, mesh);
  return mesh;
}

/// Border halfedges (no face): each is linked to the border halfedge leaving its target and
/// made its target's halfedge, as Surface_mesh expects for boundary vertices; then every vertex's
/// rotation must meet all its faces (one fan).
void link_border_and_check_fans(const internal::Triangle_arrays& arrays, const std::string& source, Mesh& mesh) {
  using Halfedge = Mesh::Halfedge_index;
  const std::size_t n = arrays.points.size();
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
}

/// The validated and repaired triangles of a soup. `fans_checked` tells whether validation
/// itself has shown every vertex to be a single fan (a repairing reading of a soup it did not
/// have to reorient); otherwise only building the halfedges shows it (a strict reading's
/// non-manifold vertices are found there, and a reoriented soup is checked again there).
internal::Triangle_arrays validated_triangles(Polygon_soup soup, const std::string& source, bool keep_all_components,
                                              bool strict, Mesh_report& report, bool& fans_checked) {
  report.source = source;
  report.strict = strict;
  report.input_vertices = soup.points.size();
  report.input_faces = soup.polygons.size();
  if (soup.points.empty()) throw Invalid_mesh_error(source + ": the mesh has no vertices");
  if (soup.points.size() >= (std::size_t(1) << 31))
    throw Invalid_mesh_error(source + ": more than 2^31 vertices are not supported");

  for (std::size_t v = 0; v < soup.points.size(); ++v)
    for (double c : soup.points[v])
      if (!std::isfinite(c))
        throw Invalid_mesh_error(source + ": vertex " + std::to_string(v) + " has a non-finite coordinate");
  if (soup.polygons.empty()) {
    // A point cloud: its surface, then the mesh pipeline (doc/design.md §1.1).
    if (soup.points.size() >= 4) soup.polygons = internal::reconstruct_surface(soup.points);
    if (soup.polygons.empty())
      throw Invalid_mesh_error(source + ": the mesh has no faces, and its " + std::to_string(soup.points.size()) +
                               " points span no surface");
    report.reconstructed_from_points = soup.points.size();
    report.changes.push_back("surface reconstructed from " + std::to_string(soup.points.size()) +
                             " points (advancing front): " + std::to_string(soup.polygons.size()) + " triangles");
  }
  for (std::size_t f = 0; f < soup.polygons.size(); ++f) {
    if (soup.polygons[f].size() < 3)
      throw Invalid_mesh_error(source + ": face " + std::to_string(f) + " has fewer than 3 corners");
    for (std::size_t index : soup.polygons[f])
      if (index >= soup.points.size())
        throw Invalid_mesh_error(source + ": face " + std::to_string(f) + " refers to vertex " +
                                 std::to_string(index) + " of " + std::to_string(soup.points.size()));
  }

  merge_duplicate_points(soup, report);
  std::vector<Triangle> triangles = triangulate(soup, source, strict, report);
  fans_checked = false;
  if (!strict) collapse_degenerate_triangles(soup, triangles, report);
  check_zero_area(soup, triangles, source);  // after the repair: none is left, unless its rounds ran out
  remove_duplicate_faces(triangles, report);
  {
    const Keyed_edges directed = sorted_directed_edges(triangles);
    const Edge_check edges = check_edges(soup, triangles, directed, source, strict);
    report.cut_non_manifold_edges = edges.non_manifold;
    // A strict reading finds non-manifold vertices while building the halfedges; a repairing one
    // looks before, to split them with the soup orientation.
    if (!edges.consistent || edges.non_manifold > 0 ||
        (!strict && first_non_manifold_vertex(soup.points.size(), triangles, directed) != SIZE_MAX))
      reorient(soup, triangles, directed, source, strict, edges.non_manifold, report);
    else
      fans_checked = !strict;  // removing components or unused points below keeps every fan
  }
  keep_components(soup, triangles, keep_all_components, report);
  remove_unreferenced_points(soup, triangles, report);
  if (triangles.empty())
    throw Invalid_mesh_error(source + ": no face is left after removing the zero-area ones (the surface has no area)");

  internal::Triangle_arrays arrays;
  arrays.points = std::move(soup.points);
  arrays.triangles = std::move(triangles);
  return arrays;
}

}  // namespace

Mesh mesh_from_polygon_soup(Polygon_soup soup, const std::string& source, bool keep_all_components,
                            Mesh_report* report_out, bool strict) {
  Mesh_report report;
  bool fans_checked = false;
  const internal::Triangle_arrays arrays =
      validated_triangles(std::move(soup), source, keep_all_components, strict, report, fans_checked);
  Mesh mesh = build_surface_mesh(arrays, source);
  if (report_out) *report_out = std::move(report);
  return mesh;
}

namespace internal {

Triangle_arrays triangle_arrays_from_polygon_soup(Polygon_soup soup, const std::string& source,
                                                  bool keep_all_components, Mesh_report* report_out, bool strict) {
  Mesh_report report;
  bool fans_checked = false;
  Triangle_arrays arrays =
      validated_triangles(std::move(soup), source, keep_all_components, strict, report, fans_checked);
  // The halfedges are built only where they are the check (they throw mesh_from_polygon_soup's
  // error); to_triangle_arrays() of the mesh would give these arrays back unchanged.
  if (!fans_checked) build_surface_mesh(arrays, source);
  if (report_out) *report_out = std::move(report);
  return arrays;
}

}  // namespace internal

}  // namespace isomatch
