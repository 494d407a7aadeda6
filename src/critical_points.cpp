#include <isomatch/critical_points.h>
#include <isomatch/internal/persistence_pairing.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

namespace isomatch {
namespace {

// Classifies v from the sign (+1 above, -1 below, 0 neutral) of each link vertex: the rule of
// §3.1 when no sign is 0, the literal one of §3.2 otherwise. Boundary links are paths, counted as
// on the doubled surface (see classify_critical_points in the header).
template <typename Sign>
void classify_vertex(const internal::Vertex_links& links, std::uint32_t v, Sign sign, Critical_type& type,
                     int& multiplicity) {
  const std::uint32_t* ring = links.ring.data() + links.offsets[v];
  const std::size_t degree = links.offsets[v + 1] - links.offsets[v];
  const bool boundary = links.is_boundary[v] != 0;
  bool has_above = false, has_below = false;
  int mixed = 0;
  int previous = sign(ring[boundary ? 0 : degree - 1]);
  for (std::size_t k = 0; k < degree; ++k) {
    const int s = sign(ring[k]);
    has_above = has_above || s > 0;
    has_below = has_below || s < 0;
    if (s * previous < 0) ++mixed;
    previous = s;
  }
  multiplicity = 0;
  if (!has_above) {
    type = Critical_type::maximum;
  } else if (!has_below) {
    type = Critical_type::minimum;
  } else {
    // Mixed link of size 2 + 2m, on the doubled surface (twice the path's count) at the boundary.
    const int doubled = boundary ? 2 * mixed : mixed;
    if (doubled >= 4 && doubled % 2 == 0) multiplicity = (doubled - 2) / 2;
    type = multiplicity > 0 ? Critical_type::saddle : Critical_type::regular;
  }
}

void check_links(const internal::Triangle_arrays& mesh, const internal::Vertex_links& links, const char* what) {
  const std::size_t n = mesh.number_of_vertices();
  if (links.offsets.size() != n + 1 || links.is_boundary.size() != n || links.ring.size() != links.offsets[n])
    throw Input_error(std::string(what) + ": the vertex links do not belong to the mesh (" + std::to_string(n) +
                      " vertices)");
}

}  // namespace

Critical_points classify_critical_points(const internal::Triangle_arrays& mesh, const internal::Vertex_links& links,
                                         const double* f, const Critical_point_options& options) {
  check_links(mesh, links, "critical points");
  if (!(options.epsilon_ratio >= 0) || !std::isfinite(options.epsilon_ratio))
    throw Parameter_error("critical points: epsilon_ratio must be a finite non-negative number, got " +
                          std::to_string(options.epsilon_ratio));
  const std::size_t n = mesh.number_of_vertices();
  for (std::size_t v = 0; v < n; ++v)
    if (!std::isfinite(f[v]))
      throw Input_error("critical points: the field value of vertex " + std::to_string(v) + " is not finite");

  double max_variation = 0;
  for (std::uint32_t v = 0; v < n; ++v)
    for (std::uint32_t k = links.offsets[v]; k < links.offsets[v + 1]; ++k)
      max_variation = std::max(max_variation, std::abs(f[links.ring[k]] - f[v]));

  Critical_points result;
  result.critical_point_simplification = options.critical_point_simplification;
  result.epsilon = options.critical_point_simplification == Critical_point_simplification::none ? 0.0
                                                                                  : options.epsilon_ratio * max_variation;
  const double epsilon = result.epsilon;
  result.type.resize(n);
  result.saddle_multiplicity.resize(n);

  const bool literal = options.critical_point_simplification == Critical_point_simplification::paper_epsilon && epsilon > 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    if (literal) {
      classify_vertex(
          links, v,
          [&](std::uint32_t u) {
            const double d = f[u] - f[v];
            return d > epsilon ? 1 : (d < -epsilon ? -1 : 0);
          },
          result.type[v], result.saddle_multiplicity[v]);
    } else {
      classify_vertex(
          links, v, [&](std::uint32_t u) { return internal::perturbed_less(f, v, u) ? 1 : -1; }, result.type[v],
          result.saddle_multiplicity[v]);
    }
  }

  if (options.critical_point_simplification == Critical_point_simplification::persistence && epsilon > 0) {
    internal::Persistence_pairs pairs = internal::persistence_pairs(links, f);
    std::vector<internal::Persistence_pair> cancel;
    for (const auto* list : {&pairs.minima, &pairs.maxima})
      for (const internal::Persistence_pair& p : *list)
        if (p.persistence < epsilon) cancel.push_back(p);
    // A fixed order, so that the pairs cancelled at a smaller epsilon are a prefix of those at a
    // larger one and the greedy multiplicity check cannot make the result grow with epsilon.
    std::sort(cancel.begin(), cancel.end(), [](const internal::Persistence_pair& a, const internal::Persistence_pair& b) {
      return std::tie(a.persistence, a.saddle, a.extremum) < std::tie(b.persistence, b.saddle, b.extremum);
    });
    for (const internal::Persistence_pair& p : cancel) {
      if (links.is_boundary[p.extremum] != links.is_boundary[p.saddle]) continue;
      int& multiplicity = result.saddle_multiplicity[p.saddle];
      if (multiplicity == 0) continue;
      result.type[p.extremum] = Critical_type::regular;
      if (--multiplicity == 0) result.type[p.saddle] = Critical_type::regular;
    }
  }

  for (std::size_t v = 0; v < n; ++v) {
    switch (result.type[v]) {
      case Critical_type::minimum: ++result.minima; break;
      case Critical_type::maximum: ++result.maxima; break;
      case Critical_type::saddle: result.saddles += static_cast<std::size_t>(result.saddle_multiplicity[v]); break;
      case Critical_type::regular: break;
    }
  }
  return result;
}

Euler_relation euler_relation(const internal::Triangle_arrays& mesh, const internal::Vertex_links& links,
                              const Critical_points& critical) {
  check_links(mesh, links, "Euler relation");
  const std::size_t n = mesh.number_of_vertices();
  if (critical.number_of_vertices() != n || critical.saddle_multiplicity.size() != n)
    throw Input_error("Euler relation: the classification has " + std::to_string(critical.number_of_vertices()) +
                      " vertices but the mesh has " + std::to_string(n));
  Euler_relation relation;
  for (std::size_t v = 0; v < n; ++v) {
    long index = 0;
    switch (critical.type[v]) {
      case Critical_type::minimum:
      case Critical_type::maximum: index = 1; break;
      case Critical_type::saddle: index = -critical.saddle_multiplicity[v]; break;
      case Critical_type::regular: break;
    }
    (links.is_boundary[v] ? relation.boundary_sum : relation.interior_sum) += index;
  }
  // The ring of a vertex lists each of its neighbours once, so it holds every edge twice.
  const long edges = static_cast<long>(links.ring.size() / 2);
  relation.euler_characteristic = static_cast<long>(n) - edges + static_cast<long>(mesh.number_of_faces());
  return relation;
}

std::string critical_type_map_name(int field_index) {
  return field_index < 0 ? std::string("v:isomatch_critical_type")
                         : "v:isomatch_critical_type_" + std::to_string(field_index);
}

Mesh::Property_map<Mesh::Vertex_index, std::int8_t> store_critical_types(Mesh& mesh, const Critical_points& critical,
                                                                         int field_index) {
  if (mesh.has_garbage() || mesh.number_of_vertices() != critical.number_of_vertices())
    throw Parameter_error("store_critical_types: the classification does not belong to this mesh (" +
                          std::to_string(mesh.number_of_vertices()) + " vertices, " +
                          std::to_string(critical.number_of_vertices()) + " types, or the mesh has removed vertices)");
  auto map = mesh.add_property_map<Mesh::Vertex_index, std::int8_t>(critical_type_map_name(field_index), 0).first;
  store_critical_types(mesh, critical, map);
  return map;
}

}  // namespace isomatch
