#define BOOST_TEST_MODULE critical_points
#include <boost/test/unit_test.hpp>

#include <isomatch/critical_points.h>
#include <isomatch/internal/persistence_pairing.h>
#include <isomatch/mesh_io.h>
#include <isomatch/shape_generators.h>
#include <isomatch/spectrum.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

namespace {

using isomatch::Critical_point_options;
using isomatch::Critical_point_simplification;
using isomatch::Critical_points;
using isomatch::Critical_type;
using isomatch::Mesh;
namespace internal = isomatch::internal;

// A mesh with its arrays and links computed once, as the pipeline's stages hold them.
struct Prepared {
  Mesh mesh;
  internal::Triangle_arrays arrays;
  internal::Vertex_links links;
  long genus = 0;
  bool closed = false;

  explicit Prepared(Mesh m) : mesh(std::move(m)) {
    arrays = internal::to_triangle_arrays(mesh, isomatch::parameters::default_values());
    links = internal::vertex_links(arrays);
    const internal::Mesh_topology topology = internal::mesh_topology(arrays);
    genus = topology.genus;
    closed = topology.boundary_loops == 0;
  }
  std::size_t size() const { return arrays.number_of_vertices(); }

  Critical_points classify(const std::vector<double>& f, Critical_point_simplification s, double ratio = 0.2) const {
    Critical_point_options options;
    options.critical_point_simplification = s;
    options.epsilon_ratio = ratio;
    return isomatch::classify_critical_points(arrays, links, f.data(), options);
  }
  isomatch::Euler_relation euler(const Critical_points& c) const { return isomatch::euler_relation(arrays, links, c); }

  std::vector<double> field(const std::function<double(double, double, double)>& g) const {
    std::vector<double> f(size());
    for (std::size_t v = 0; v < size(); ++v) f[v] = g(arrays.points[v][0], arrays.points[v][1], arrays.points[v][2]);
    return f;
  }
  std::vector<double> random_field(std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    std::vector<double> f(size());
    for (double& x : f) x = uniform(rng);
    return f;
  }
  // Few distinct values: most edges are ties, which only the symbolic perturbation resolves.
  std::vector<double> tied_field(std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> level(0, 2);
    std::vector<double> f(size());
    for (double& x : f) x = level(rng);
    return f;
  }
  std::uint32_t nearest_vertex(double x, double y, double z) const {
    std::uint32_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t v = 0; v < size(); ++v) {
      const auto& p = arrays.points[v];
      const double d = (p[0] - x) * (p[0] - x) + (p[1] - y) * (p[1] - y) + (p[2] - z) * (p[2] - z);
      if (d < best_d) best_d = d, best = static_cast<std::uint32_t>(v);
    }
    return best;
  }
};

// The invariants every classification must satisfy, whatever the rule.
void check_consistent(const Critical_points& c) {
  std::size_t minima = 0, maxima = 0, saddles = 0;
  for (std::size_t v = 0; v < c.number_of_vertices(); ++v) {
    BOOST_TEST_REQUIRE(c.saddle_multiplicity[v] >= 0);
    BOOST_TEST_REQUIRE((c.type[v] == Critical_type::saddle) == (c.saddle_multiplicity[v] > 0));
    minima += c.type[v] == Critical_type::minimum;
    maxima += c.type[v] == Critical_type::maximum;
    saddles += static_cast<std::size_t>(c.saddle_multiplicity[v]);
  }
  BOOST_TEST(c.minima == minima);
  BOOST_TEST(c.maxima == maxima);
  BOOST_TEST(c.saddles == saddles);
}

void check_euler(const Prepared& m, const Critical_points& c) {
  check_consistent(c);
  const isomatch::Euler_relation e = m.euler(c);
  BOOST_TEST(e.holds(), "2*" << e.interior_sum << " + " << e.boundary_sum << " != 2*" << e.euler_characteristic);
  if (m.closed) {
    BOOST_TEST(e.boundary_sum == 0);
    BOOST_TEST(e.critical_sum() == 2 - 2 * m.genus);
  }
}

std::vector<double> negated(std::vector<double> f) {
  for (double& x : f) x = -x;
  return f;
}

const Prepared& sphere() {
  static const Prepared m(isomatch::make_icosphere(3));
  return m;
}
const Prepared& torus() {
  static const Prepared m(isomatch::make_torus(2.0, 0.7, 48, 20));
  return m;
}
const Prepared& rectangle() {
  static const Prepared m(isomatch::make_rectangle(1.0, 1.0, 20, 20));
  return m;
}
const Prepared& slit_ring() {
  static const Prepared m(isomatch::make_slit_ring(0.5, 1.5, 6, 40, 0.01));
  return m;
}
std::vector<const Prepared*> all_meshes() { return {&sphere(), &torus(), &rectangle(), &slit_ring()}; }

// Smooth fields of several frequencies, chosen without symmetries that would tie edges.
std::vector<std::vector<double>> smooth_fields(const Prepared& m) {
  return {m.field([](double x, double y, double z) { return x + 0.31 * y + 0.17 * z; }),
          m.field([](double x, double y, double z) { return x * y + 0.2 * z; }),
          m.field([](double x, double y, double z) { return std::sin(3.1 * x) * std::cos(2.3 * y) + 0.4 * z; }),
          m.field([](double x, double y, double z) { return std::sin(7.3 * x + 1.1 * z) + std::cos(6.1 * y - 0.7 * x); }),
          m.field([](double x, double y, double z) { return x * x - 0.8 * y * y + 0.3 * z * z * z + 0.05 * x; })};
}

const std::vector<double> ratios = {0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.0, 2.0, 5.0, 20.0, 1e3, 1e12};

}  // namespace

// Printing for Boost.Test's messages on failed comparisons of types and vectors of types.
namespace isomatch {
std::ostream& operator<<(std::ostream& out, Critical_type t) { return out << static_cast<int>(t); }
std::ostream& operator<<(std::ostream& out, Critical_point_simplification s) { return out << static_cast<int>(s); }
}  // namespace isomatch

BOOST_AUTO_TEST_SUITE(exact_classification)

BOOST_AUTO_TEST_CASE(euler_relation_random_fields) {
  for (const Prepared* m : all_meshes())
    for (std::uint64_t seed = 1; seed <= 25; ++seed) {
      check_euler(*m, m->classify(m->random_field(seed), Critical_point_simplification::none));
      check_euler(*m, m->classify(m->tied_field(seed), Critical_point_simplification::none));
    }
}

BOOST_AUTO_TEST_CASE(euler_relation_smooth_fields) {
  for (const Prepared* m : all_meshes())
    for (const auto& f : smooth_fields(*m)) check_euler(*m, m->classify(f, Critical_point_simplification::none));
}

BOOST_AUTO_TEST_CASE(random_fields_have_saddles_of_higher_multiplicity) {
  // The Euler checks above would be weak if multiplicities never exceeded 1.
  int highest = 0;
  for (std::uint64_t seed = 1; seed <= 25; ++seed) {
    const Critical_points c = sphere().classify(sphere().random_field(seed), Critical_point_simplification::none);
    for (int m : c.saddle_multiplicity) highest = std::max(highest, m);
  }
  BOOST_TEST(highest >= 2);
}

BOOST_AUTO_TEST_CASE(sphere_height) {
  const Prepared& m = sphere();
  const Critical_points c = m.classify(m.field([](double, double, double z) { return z; }),
                                       Critical_point_simplification::none);
  BOOST_TEST(c.minima == 1u);
  BOOST_TEST(c.maxima == 1u);
  BOOST_TEST(c.saddles == 0u);
  BOOST_TEST(c.minimum_vertices().front() == m.nearest_vertex(0, 0, -1));
  BOOST_TEST(c.maximum_vertices().front() == m.nearest_vertex(0, 0, 1));
}

BOOST_AUTO_TEST_CASE(torus_height_along_a_horizontal_direction) {
  // Height along a direction perpendicular to the torus axis (z): the standing torus of Morse
  // theory, one minimum, one maximum and two saddles at the inner equator.
  const Prepared& m = torus();
  for (double angle : {0.0, 0.3, 1.0}) {
    const double cx = std::cos(angle), cy = std::sin(angle);
    const Critical_points c = m.classify(m.field([&](double x, double y, double) { return cx * x + cy * y; }),
                                         Critical_point_simplification::none);
    BOOST_TEST(c.minima == 1u);
    BOOST_TEST(c.maxima == 1u);
    BOOST_TEST(c.saddles == 2u);
    check_euler(m, c);
    const auto saddles = c.saddle_vertices();
    BOOST_TEST_REQUIRE(saddles.size() == 2u);
    for (std::uint32_t s : saddles) {
      // On the inner equator: at the distance R - r = 1.3 from the axis, in the plane z = 0,
      // within one grid step (2 pi 1.3 / 48 < 0.18) of the direction of the height.
      const auto& p = m.arrays.points[s];
      BOOST_TEST(std::abs(std::hypot(p[0], p[1]) - 1.3) < 1e-9);
      BOOST_TEST(std::abs(p[2]) < 1e-9);
      BOOST_TEST(std::abs(-cy * p[0] + cx * p[1]) < 0.18);
    }
  }
}

BOOST_AUTO_TEST_CASE(monkey_saddle_has_multiplicity_two) {
  const int n = 11;
  const Prepared m(isomatch::make_monkey_saddle(n));
  const std::uint32_t origin = static_cast<std::uint32_t>((n - 1) / 2 * (n + 1));
  BOOST_TEST_REQUIRE(m.arrays.points[origin][0] == 0.0);
  BOOST_TEST_REQUIRE(m.arrays.points[origin][1] == 0.0);
  const Critical_points c = m.classify(m.field([](double, double, double z) { return z; }),
                                       Critical_point_simplification::none);
  BOOST_TEST(c.type[origin] == Critical_type::saddle);
  BOOST_TEST(c.saddle_multiplicity[origin] == 2);
  check_euler(m, c);
  // The interior has no other critical point: z = x^3 - 3xy^2 has a non-zero gradient off the origin.
  for (std::size_t v = 0; v < m.size(); ++v)
    if (!m.links.is_boundary[v] && v != origin) BOOST_TEST(c.type[v] == Critical_type::regular);
}

BOOST_AUTO_TEST_CASE(ties_are_broken_by_vertex_index) {
  for (const Prepared* m : all_meshes()) {
    const std::vector<double> constant(m->size(), 3.5);
    std::vector<double> index(m->size());
    for (std::size_t v = 0; v < m->size(); ++v) index[v] = static_cast<double>(v);
    const Critical_points c = m->classify(constant, Critical_point_simplification::none);
    const Critical_points d = m->classify(index, Critical_point_simplification::none);
    check_euler(*m, c);
    BOOST_TEST(c.type == d.type);
    BOOST_TEST(c.saddle_multiplicity == d.saddle_multiplicity);
    BOOST_TEST(c.type[0] == Critical_type::minimum);
    BOOST_TEST(c.type[m->size() - 1] == Critical_type::maximum);
  }
}

BOOST_AUTO_TEST_CASE(boundary_rule_on_a_rectangle) {
  const Prepared& m = rectangle();  // [0,1]^2, 20 x 20 quads, vertex (i, j) has index 21 j + i
  auto vertex = [](int i, int j) { return static_cast<std::uint32_t>(21 * j + i); };

  // A linear field: the lowest corner is a minimum and the highest a maximum, nothing else.
  const Critical_points linear = m.classify(m.field([](double x, double y, double) { return x + 0.3 * y; }),
                                            Critical_point_simplification::none);
  BOOST_TEST(linear.minimum_vertices() == std::vector<std::uint32_t>{vertex(0, 0)});
  BOOST_TEST(linear.maximum_vertices() == std::vector<std::uint32_t>{vertex(20, 20)});
  BOOST_TEST(linear.saddles == 0u);
  check_euler(m, linear);

  // f = -(x - 1/2)^2 + y/10 has no interior critical point. Along the boundary: minima at the
  // two lower corners, a maximum at (1/2, 1) (its interior neighbours are lower) and a saddle at
  // (1/2, 0), where f restricted to the boundary is maximal but the interior neighbours are
  // higher: sign changes below/above/below along its link path, a simple saddle of the doubled
  // surface. Doubled Euler relation: 2 * 0 + (2 + 1 - 1) = 2 chi(disk).
  const Critical_points c = m.classify(
      m.field([](double x, double y, double) { return -(x - 0.5) * (x - 0.5) + 0.1 * y; }),
      Critical_point_simplification::none);
  BOOST_TEST(c.minimum_vertices() == (std::vector<std::uint32_t>{vertex(0, 0), vertex(20, 0)}));
  BOOST_TEST(c.maximum_vertices() == std::vector<std::uint32_t>{vertex(10, 20)});
  BOOST_TEST(c.saddle_vertices() == std::vector<std::uint32_t>{vertex(10, 0)});
  BOOST_TEST(c.saddle_multiplicity[vertex(10, 0)] == 1);
  const isomatch::Euler_relation e = m.euler(c);
  BOOST_TEST(e.interior_sum == 0);
  BOOST_TEST(e.boundary_sum == 2);
  BOOST_TEST(e.euler_characteristic == 1);
  BOOST_TEST(e.holds());
}

BOOST_AUTO_TEST_CASE(classification_of_minus_f_swaps_minima_and_maxima) {
  // Continuous random values tie with probability 0, so -f is ordered exactly in reverse: the
  // classification (and its simplification) must not depend on the sign of a field, as the
  // sign of an eigenfunction is arbitrary.
  for (const Prepared* m : all_meshes())
    for (std::uint64_t seed = 1; seed <= 5; ++seed)
      for (auto s : {Critical_point_simplification::none, Critical_point_simplification::persistence,
                     Critical_point_simplification::paper_epsilon})
        for (double ratio : {0.2, 1.0, 5.0}) {
          const std::vector<double> f = m->random_field(seed);
          const Critical_points c = m->classify(f, s, ratio);
          const Critical_points d = m->classify(negated(f), s, ratio);
          BOOST_TEST(c.saddle_multiplicity == d.saddle_multiplicity);
          if (s == Critical_point_simplification::paper_epsilon) continue;  // all-neutral links: "maximum" for both
          for (std::size_t v = 0; v < m->size(); ++v) {
            const Critical_type swapped = c.type[v] == Critical_type::minimum   ? Critical_type::maximum
                                          : c.type[v] == Critical_type::maximum ? Critical_type::minimum
                                                                                : c.type[v];
            BOOST_TEST_REQUIRE(d.type[v] == swapped);
          }
        }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(persistence_simplification)

BOOST_AUTO_TEST_CASE(pairs_join_extrema_to_saddles) {
  // Every pair of the sweeps starts at an exact extremum of its kind and ends at an exact saddle;
  // all extrema but one per component (here one) are paired.
  for (const Prepared* m : all_meshes())
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const std::vector<double> f = m->random_field(seed);
      const Critical_points c = m->classify(f, Critical_point_simplification::none);
      const internal::Persistence_pairs pairs = internal::persistence_pairs(m->links, f.data());
      BOOST_TEST(pairs.minima.size() == c.minima - 1);
      BOOST_TEST(pairs.maxima.size() == c.maxima - 1);
      for (const auto& p : pairs.minima) {
        BOOST_TEST_REQUIRE(c.type[p.extremum] == Critical_type::minimum);
        BOOST_TEST_REQUIRE(c.type[p.saddle] == Critical_type::saddle);
        BOOST_TEST_REQUIRE(p.persistence == f[p.saddle] - f[p.extremum]);
      }
      for (const auto& p : pairs.maxima) {
        BOOST_TEST_REQUIRE(c.type[p.extremum] == Critical_type::maximum);
        BOOST_TEST_REQUIRE(c.type[p.saddle] == Critical_type::saddle);
        BOOST_TEST_REQUIRE(p.persistence == f[p.extremum] - f[p.saddle]);
      }
    }
}

BOOST_AUTO_TEST_CASE(monotone_in_epsilon_and_exact_at_zero) {
  for (const Prepared* m : all_meshes()) {
    std::vector<std::vector<double>> fields = smooth_fields(*m);
    for (std::uint64_t seed = 1; seed <= 10; ++seed) fields.push_back(m->random_field(seed));
    for (std::uint64_t seed = 1; seed <= 3; ++seed) fields.push_back(m->tied_field(seed));
    for (const auto& f : fields) {
      const Critical_points exact = m->classify(f, Critical_point_simplification::none);
      const Critical_points zero = m->classify(f, Critical_point_simplification::persistence, 0.0);
      BOOST_TEST(zero.type == exact.type);
      BOOST_TEST(zero.saddle_multiplicity == exact.saddle_multiplicity);
      Critical_points previous = exact;
      for (double ratio : ratios) {
        const Critical_points c = m->classify(f, Critical_point_simplification::persistence, ratio);
        check_euler(*m, c);
        BOOST_TEST(c.minima <= previous.minima);
        BOOST_TEST(c.maxima <= previous.maxima);
        BOOST_TEST(c.saddles <= previous.saddles);
        // Stronger than the counts: a vertex keeps its type or becomes regular.
        for (std::size_t v = 0; v < m->size(); ++v) {
          BOOST_TEST_REQUIRE((c.type[v] == previous.type[v] || c.type[v] == Critical_type::regular));
          BOOST_TEST_REQUIRE(c.saddle_multiplicity[v] <= previous.saddle_multiplicity[v]);
        }
        previous = c;
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(large_epsilon_leaves_the_topological_minimum) {
  // On a closed surface every non-essential pair cancels: one minimum, one maximum, 2g saddles.
  // This also checks that a saddle never runs out of multiplicity on a closed mesh.
  for (const Prepared* m : {&sphere(), &torus()}) {
    std::vector<std::vector<double>> fields = smooth_fields(*m);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) fields.push_back(m->random_field(seed));
    for (const auto& f : fields) {
      const Critical_points c = m->classify(f, Critical_point_simplification::persistence, 1e12);
      BOOST_TEST(c.minima == 1u);
      BOOST_TEST(c.maxima == 1u);
      BOOST_TEST(c.saddles == static_cast<std::size_t>(2 * m->genus));
    }
  }
}

BOOST_AUTO_TEST_CASE(simplification_is_scale_invariant) {
  // epsilon is relative to the largest edge variation, so a f (a > 0) gives the same result;
  // a = 4 and 1/8 scale exactly in floating point.
  for (const Prepared* m : all_meshes())
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const std::vector<double> f = m->random_field(seed);
      for (double a : {4.0, 0.125}) {
        std::vector<double> g = f;
        for (double& x : g) x *= a;
        for (auto s : {Critical_point_simplification::persistence, Critical_point_simplification::paper_epsilon}) {
          const Critical_points c = m->classify(f, s, 0.3), d = m->classify(g, s, 0.3);
          BOOST_TEST(c.type == d.type);
          BOOST_TEST(c.saddle_multiplicity == d.saddle_multiplicity);
          BOOST_TEST(d.epsilon == a * c.epsilon);
        }
      }
    }
}

BOOST_AUTO_TEST_CASE(saddle_budget_with_boundary) {
  // f = g(x) - g(y) on [-1,1]^2 with g(t) = sin^2(pi t / 1.2): a saddle at the origin between two
  // minima (0, +-0.6) and two maxima (+-0.6, 0). The boundary keeps the two lower regions apart
  // (f >= 0 on the line y = 0) and the two upper regions too (f <= 0 on x = 0), so the sweep of
  // f and the sweep of -f both end a pair at the origin, a simple saddle: only one of the two
  // can cancel, the other extremum stays.
  Mesh mesh = isomatch::make_rectangle(2.0, 2.0, 24, 24);
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    mesh.point(v) = isomatch::Point_3(p.x() - 1.0, p.y() - 1.0, 0.0);
  }
  const Prepared m(std::move(mesh));
  const double pi = std::acos(-1.0);
  auto g = [pi](double t) { return std::pow(std::sin(pi * t / 1.2), 2); };
  const std::vector<double> f = m.field([&](double x, double y, double) { return g(x) - g(y); });
  const std::uint32_t origin = m.nearest_vertex(0, 0, 0);

  const Critical_points exact = m.classify(f, Critical_point_simplification::none);
  BOOST_TEST_REQUIRE(exact.type[origin] == Critical_type::saddle);
  BOOST_TEST_REQUIRE(exact.saddle_multiplicity[origin] == 1);
  const internal::Persistence_pairs pairs = internal::persistence_pairs(m.links, f.data());
  int ending_at_origin = 0;
  for (const auto* list : {&pairs.minima, &pairs.maxima})
    for (const auto& p : *list)
      if (p.saddle == origin) {
        ++ending_at_origin;
        BOOST_TEST(!m.links.is_boundary[p.extremum]);
      }
  BOOST_TEST_REQUIRE(ending_at_origin == 2);

  const Critical_points c = m.classify(f, Critical_point_simplification::persistence, 1e12);
  check_euler(m, c);
  BOOST_TEST(c.type[origin] == Critical_type::regular);
  std::size_t interior_extrema = 0;
  for (std::uint32_t v : {m.nearest_vertex(0, 0.6, 0), m.nearest_vertex(0, -0.6, 0), m.nearest_vertex(0.6, 0, 0),
                          m.nearest_vertex(-0.6, 0, 0)})
    interior_extrema += c.type[v] != Critical_type::regular;
  // The four extrema: one is the global minimum or maximum of its sweep (never paired), one
  // cancels with the origin, and the one whose pair found no multiplicity left stays.
  BOOST_TEST(interior_extrema >= 2u);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(paper_epsilon_rule)

// An octahedron: apex 0, equator 1..4 in rotation order around it, bottom 5.
Prepared octahedron() {
  Mesh mesh;
  std::vector<Mesh::Vertex_index> v;
  for (auto p : {isomatch::Point_3(0, 0, 1), isomatch::Point_3(1, 0, 0), isomatch::Point_3(0, 1, 0),
                 isomatch::Point_3(-1, 0, 0), isomatch::Point_3(0, -1, 0), isomatch::Point_3(0, 0, -1)})
    v.push_back(mesh.add_vertex(p));
  for (int k = 0; k < 4; ++k) {
    mesh.add_face(v[0], v[1 + k], v[1 + (k + 1) % 4]);
    mesh.add_face(v[5], v[1 + (k + 1) % 4], v[1 + k]);
  }
  return Prepared(std::move(mesh));
}

BOOST_AUTO_TEST_CASE(literal_rule_by_hand) {
  const Prepared m = octahedron();
  // Apex 0 sees 1, -0.1, 1, -1 around it: four sign changes, a simple saddle. The largest edge
  // variation is 2 (between 1 and -1), so ratio 0.25 gives epsilon = 0.5 and makes vertex 2
  // (-0.1) neutral: only the pairs (1, -1) and (-1, 1) still cross, and the apex is regular.
  const std::vector<double> f = {0.0, 1.0, -0.1, 1.0, -1.0, 0.0};
  const Critical_points exact = m.classify(f, Critical_point_simplification::none);
  BOOST_TEST(exact.type[0] == Critical_type::saddle);
  BOOST_TEST(exact.saddle_multiplicity[0] == 1);
  const Critical_points literal = m.classify(f, Critical_point_simplification::paper_epsilon, 0.25);
  BOOST_TEST(literal.epsilon == 0.5);
  BOOST_TEST(literal.type[0] == Critical_type::regular);
  // Vertex 2 (-0.1) sees 0, 1, 0, 1: differences 0.1 (neutral) and 1.1 (above), no neighbour
  // below: a minimum.
  BOOST_TEST(literal.type[2] == Critical_type::minimum);
  // With epsilon at the largest variation every neighbour is neutral: every vertex is a
  // "maximum" (the upper link is tested first), the rule's failure mode on fine meshes.
  const Critical_points flat = m.classify(f, Critical_point_simplification::paper_epsilon, 1.0);
  BOOST_TEST(flat.maxima == 6u);
  BOOST_TEST(flat.minima == 0u);
}

BOOST_AUTO_TEST_CASE(literal_rule_at_zero_is_exact_and_adds_maxima_when_large) {
  for (const Prepared* m : all_meshes())
    for (const auto& f : smooth_fields(*m)) {
      const Critical_points exact = m->classify(f, Critical_point_simplification::none);
      const Critical_points zero = m->classify(f, Critical_point_simplification::paper_epsilon, 0.0);
      BOOST_TEST(zero.type == exact.type);
      const Critical_points large = m->classify(f, Critical_point_simplification::paper_epsilon, 1.0);
      BOOST_TEST(large.maxima == m->size());
      for (double ratio : ratios) check_consistent(m->classify(f, Critical_point_simplification::paper_epsilon, ratio));
    }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(front_end)

BOOST_AUTO_TEST_CASE(named_parameters_and_defaults) {
  const Prepared& m = torus();
  const std::vector<double> f = m.random_field(7);
  namespace params = isomatch::parameters;
  const Critical_points by_default = isomatch::classify_critical_points(m.mesh, f);
  const Critical_points core = m.classify(f, Critical_point_simplification::persistence, 0.2);
  BOOST_TEST(by_default.type == core.type);
  BOOST_TEST(by_default.critical_point_simplification == Critical_point_simplification::persistence);
  const Critical_points literal = isomatch::classify_critical_points(
      m.mesh, f, params::critical_point_simplification(Critical_point_simplification::paper_epsilon).epsilon_ratio(0.1));
  BOOST_TEST(literal.type == m.classify(f, Critical_point_simplification::paper_epsilon, 0.1).type);
  const Critical_points exact =
      isomatch::classify_critical_points(m.mesh, f, params::critical_point_simplification(Critical_point_simplification::none));
  BOOST_TEST(exact.epsilon == 0.0);
  BOOST_TEST(isomatch::euler_relation(m.mesh, exact).holds());
  BOOST_TEST(isomatch::euler_relation(m.mesh, exact).critical_sum() == 0);
}

BOOST_AUTO_TEST_CASE(errors_name_the_problem) {
  const Prepared& m = sphere();
  std::vector<double> f = m.random_field(1);
  BOOST_CHECK_THROW(isomatch::classify_critical_points(m.mesh, std::vector<double>(f.begin(), f.end() - 1)),
                    isomatch::Input_error);
  BOOST_CHECK_THROW(isomatch::classify_critical_points(m.mesh, f, isomatch::parameters::epsilon_ratio(-0.1)),
                    isomatch::Parameter_error);
  BOOST_CHECK_THROW(isomatch::classify_critical_points(
                        m.mesh, f, isomatch::parameters::epsilon_ratio(std::numeric_limits<double>::infinity())),
                    isomatch::Parameter_error);
  BOOST_CHECK_THROW(isomatch::classify_critical_points(torus().arrays, m.links, f.data()), isomatch::Input_error);
  f[5] = std::numeric_limits<double>::quiet_NaN();
  BOOST_CHECK_THROW(isomatch::classify_critical_points(m.mesh, f), isomatch::Input_error);
  const Critical_points c = m.classify(m.random_field(1), Critical_point_simplification::none);
  BOOST_CHECK_THROW(isomatch::euler_relation(torus().arrays, torus().links, c), isomatch::Input_error);
  Mesh other = torus().mesh;
  BOOST_CHECK_THROW(isomatch::store_critical_types(other, c), isomatch::Parameter_error);
}

BOOST_AUTO_TEST_CASE(store_critical_types_in_property_maps) {
  Mesh mesh = sphere().mesh;
  const Critical_points c = sphere().classify(sphere().random_field(3), Critical_point_simplification::none);
  const Critical_points d = sphere().classify(sphere().random_field(4), Critical_point_simplification::persistence);
  isomatch::store_critical_types(mesh, c);
  isomatch::store_critical_types(mesh, d, 2);
  isomatch::store_critical_types(mesh, c, 2);  // overwrites
  BOOST_TEST(isomatch::critical_type_map_name() == "v:isomatch_critical_type");
  BOOST_TEST(isomatch::critical_type_map_name(2) == "v:isomatch_critical_type_2");
  for (const std::string name : {"v:isomatch_critical_type", "v:isomatch_critical_type_2"}) {
    auto found = mesh.property_map<Mesh::Vertex_index, std::int8_t>(name);
    BOOST_TEST_REQUIRE(found.second);
    for (auto v : mesh.vertices()) BOOST_TEST_REQUIRE(found.first[v] == static_cast<std::int8_t>(c.type[v.idx()]));
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(eigenfunctions)

BOOST_AUTO_TEST_CASE(euler_relation_of_laplace_beltrami_eigenfunctions) {
  // Eigenfunctions are smooth but may be degenerate (repeated eigenvalues on the sphere give
  // symmetric functions with tied edges): the relation must hold for each, exact and simplified.
  for (const Prepared* m : all_meshes()) {
    const isomatch::Spectrum spectrum =
        isomatch::laplace_beltrami_spectrum(m->mesh, isomatch::parameters::number_of_eigenfunctions(12));
    for (Eigen::Index k = 1; k < spectrum.eigenfunctions.cols(); ++k) {
      const Eigen::VectorXd column = spectrum.eigenfunctions.col(k);
      const std::vector<double> f(column.data(), column.data() + column.size());
      check_euler(*m, m->classify(f, Critical_point_simplification::none));
      for (double ratio : {0.2, 1.0, 1e12}) check_euler(*m, m->classify(f, Critical_point_simplification::persistence, ratio));
    }
  }
}

BOOST_AUTO_TEST_CASE(second_eigenfunction_of_the_sphere_is_a_height) {
  // lambda_2 = lambda_3 = lambda_4 on the sphere, each a linear function: one minimum, one
  // maximum, no saddle after the simplification (exactly, up to the mesh's small asymmetries).
  const isomatch::Spectrum spectrum =
      isomatch::laplace_beltrami_spectrum(sphere().mesh, isomatch::parameters::number_of_eigenfunctions(4));
  for (Eigen::Index k = 1; k < 4; ++k) {
    const Eigen::VectorXd column = spectrum.eigenfunctions.col(k);
    const std::vector<double> f(column.data(), column.data() + column.size());
    const Critical_points c = sphere().classify(f, Critical_point_simplification::persistence);
    BOOST_TEST(c.minima == 1u);
    BOOST_TEST(c.maxima == 1u);
    BOOST_TEST(c.saddles == 0u);
  }
}

BOOST_AUTO_TEST_CASE(tosca_eigenfunctions) {
  // Real meshes: a closed one (wolf0, genus 0) and one with two boundary loops (cat0). The
  // relation holds exactly for eigenfunctions 2..5, and the default simplification removes
  // critical points without adding any.
  const std::filesystem::path folder = std::filesystem::path(ISOMATCH_SHARED_DATA) / "tosca";
  for (const char* name : {"wolf0.off.xz", "cat0.off.xz"}) {
    const std::filesystem::path path = folder / name;
    if (!std::filesystem::exists(path)) {
      BOOST_TEST_MESSAGE("skipped: " << path << " not found (set ISOMATCH_SHARED_DATA)");
      continue;
    }
    const Prepared m(isomatch::read_mesh(path.string()));
    const isomatch::Spectrum spectrum =
        isomatch::laplace_beltrami_spectrum(m.mesh, isomatch::parameters::number_of_eigenfunctions(5));
    for (Eigen::Index k = 1; k < 5; ++k) {
      const Eigen::VectorXd column = spectrum.eigenfunctions.col(k);
      const std::vector<double> f(column.data(), column.data() + column.size());
      const Critical_points exact = m.classify(f, Critical_point_simplification::none);
      const Critical_points simplified = m.classify(f, Critical_point_simplification::persistence);
      check_euler(m, exact);
      check_euler(m, simplified);
      BOOST_TEST(simplified.minima + simplified.maxima <= exact.minima + exact.maxima);
      BOOST_TEST(simplified.minima >= 1u);
      BOOST_TEST(simplified.maxima >= 1u);
    }
  }
}

BOOST_AUTO_TEST_SUITE_END()
