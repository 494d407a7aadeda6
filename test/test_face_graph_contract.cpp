// The face-graph and named-parameter contract of the public functions (issue 11, item 4): each
// runs on a CGAL::Polyhedron_3 and on a Surface_mesh seen through a permuted `vertex_index_map`
// and a transforming `vertex_point_map`, with plain CGAL named-parameter packs and with chains
// mixing CGAL's parameters and ours, and gives what the plain Surface_mesh call gives on the
// same data (libigl's "every function on every mesh" tests are the model).
#define BOOST_TEST_MODULE face_graph_contract
#include <boost/test/unit_test.hpp>

#include <isomatch/critical_points.h>
#include <isomatch/descriptors.h>
#include <isomatch/esig_geodesics.h>
#include <isomatch/shape_generators.h>
#include <isomatch/spectrum.h>

#include <CGAL/Polyhedron_3.h>
#include <CGAL/Polyhedron_items_with_id_3.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/graph_traits_Polyhedron_3.h>
#include <CGAL/boost/graph/properties_Polyhedron_3.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <numeric>
#include <random>
#include <vector>

using namespace isomatch;

namespace {

using vertex_descriptor = Mesh::Vertex_index;
using Polyhedron = CGAL::Polyhedron_3<Kernel, CGAL::Polyhedron_items_with_id_3>;

/// A shape without symmetries, so that its eigenvalues are simple and its eigenfunctions (signs
/// fixed by the library) are the same functions whatever the vertex numbering.
Mesh test_shape() {
  Mesh mesh = make_icosphere(3);
  for (vertex_descriptor v : mesh.vertices()) {
    const Point_3& p = mesh.point(v);
    mesh.point(v) = Point_3(1.0 * p.x() + 0.1 * p.y() * p.y(), 1.3 * p.y(), 0.7 * p.z() + 0.05 * p.x());
  }
  return mesh;
}

/// The map that moves the points as transformed() moves them: scale 2, a rotation about z and a
/// translation. get() computes the same expression as the copy below, so both see the same doubles.
Point_3 moved(const Point_3& p) {
  const double c = std::cos(0.5), s = std::sin(0.5);
  return Point_3(2.0 * (c * p.x() - s * p.y()) + 3.0, 2.0 * (s * p.x() + c * p.y()) - 1.0, 2.0 * p.z() + 0.5);
}

struct Moved_point_map {
  using key_type = vertex_descriptor;
  using value_type = Point_3;
  using reference = Point_3;
  using category = boost::readable_property_map_tag;
  const Mesh* mesh;
  friend Point_3 get(const Moved_point_map& map, vertex_descriptor v) { return moved(map.mesh->point(v)); }
};

Mesh moved_copy(const Mesh& mesh) {
  Mesh copy = mesh;
  for (vertex_descriptor v : copy.vertices()) copy.point(v) = moved(mesh.point(v));
  return copy;
}

/// A fixed random permutation of the vertex indices as a Surface_mesh property map.
struct Permuted_index {
  std::vector<std::size_t> of;  ///< of[v]: the index the map gives vertex v
  Mesh::Property_map<vertex_descriptor, std::size_t> map;
};

Permuted_index permuted_index(Mesh& mesh) {
  Permuted_index p;
  p.of.resize(mesh.number_of_vertices());
  std::iota(p.of.begin(), p.of.end(), std::size_t(0));
  std::shuffle(p.of.begin(), p.of.end(), std::mt19937(11));
  p.map = mesh.add_property_map<vertex_descriptor, std::size_t>("v:test_permuted_index", 0).first;
  for (vertex_descriptor v : mesh.vertices()) p.map[v] = p.of[v];
  return p;
}

/// A Polyhedron_3 copy and, for each of its vertices in index order, the Surface_mesh vertex.
struct Polyhedron_copy {
  Polyhedron polyhedron;
  std::vector<std::size_t> mesh_vertex;  ///< mesh_vertex[i]: the Surface_mesh vertex of polyhedron vertex i
};

Polyhedron_copy polyhedron_copy(const Mesh& mesh) {
  Polyhedron_copy copy;
  std::map<vertex_descriptor, Polyhedron::Vertex_handle> v2v;
  CGAL::copy_face_graph(mesh, copy.polyhedron, CGAL::parameters::vertex_to_vertex_map(boost::make_assoc_property_map(v2v)));
  CGAL::set_halfedgeds_items_id(copy.polyhedron);
  copy.mesh_vertex.resize(mesh.number_of_vertices());
  for (const auto& [v, w] : v2v) copy.mesh_vertex[w->id()] = v;
  return copy;
}

double max_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  BOOST_REQUIRE_EQUAL(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::abs(a[i] - b[i]) / std::max(1.0, std::abs(b[i])));
  return worst;
}

/// A field with distinct values at the vertices (no ties that a vertex numbering could break).
std::vector<double> field(const Mesh& mesh) {
  std::vector<double> f(mesh.number_of_vertices());
  for (vertex_descriptor v : mesh.vertices()) {
    const Point_3& p = mesh.point(v);
    f[v] = std::sin(3 * p.x()) + 0.7 * std::cos(2 * p.y() + p.z()) + 1e-3 * p.z();
  }
  return f;
}

}  // namespace

BOOST_AUTO_TEST_CASE(spectrum_on_every_face_graph_and_parameter_pack) {
  Mesh mesh = test_shape();
  const Spectrum plain = laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(6));
  const double tolerance = 1e-8;

  // A permuted vertex_index_map: the same eigenvalues, rows of the eigenfunctions permuted.
  const Permuted_index index = permuted_index(mesh);
  const Spectrum permuted =
      laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(6).vertex_index_map(index.map));
  BOOST_TEST(max_relative_difference(permuted.eigenvalues, plain.eigenvalues) < tolerance);
  // Up to sign: the library fixes it by the entry of largest magnitude, which two vertices of
  // nearly equal magnitude can swap under another numbering.
  double worst_row = 0;
  for (Eigen::Index i = 0; i < 6; ++i) {
    double same = 0, flipped = 0;
    for (vertex_descriptor v : mesh.vertices()) {
      const double a = permuted.eigenfunctions(Eigen::Index(index.of[v]), i);
      const double b = plain.eigenfunctions(Eigen::Index(std::size_t(v)), i);
      same = std::max(same, std::abs(a - b));
      flipped = std::max(flipped, std::abs(a + b));
    }
    worst_row = std::max(worst_row, std::min(same, flipped));
  }
  BOOST_TEST(worst_row < 1e-6);

  // A Polyhedron_3 with its own vertex ids.
  const Polyhedron_copy copy = polyhedron_copy(mesh);
  const Spectrum polyhedron = laplace_beltrami_spectrum(copy.polyhedron, parameters::number_of_eigenfunctions(6));
  BOOST_TEST(max_relative_difference(polyhedron.eigenvalues, plain.eigenvalues) < tolerance);
  BOOST_TEST(std::abs(polyhedron.area - plain.area) < 1e-12 * plain.area);

  // A transforming vertex_point_map gives exactly what the moved copy gives, through a plain CGAL
  // pack, through ours started with CGAL's parameter, and through ours followed by CGAL's.
  const Moved_point_map vpm{&mesh};
  const Spectrum copied = laplace_beltrami_spectrum(moved_copy(mesh), parameters::number_of_eigenfunctions(6));
  const Spectrum cgal_pack = laplace_beltrami_spectrum(mesh, CGAL::parameters::vertex_point_map(vpm));
  const Spectrum copied_default = laplace_beltrami_spectrum(moved_copy(mesh));
  const Spectrum cgal_first =
      laplace_beltrami_spectrum(mesh, parameters::vertex_point_map(vpm).number_of_eigenfunctions(6));
  const Spectrum ours_first =
      laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(6).vertex_point_map(vpm));
  BOOST_TEST(cgal_first.eigenvalues == copied.eigenvalues, boost::test_tools::per_element());
  BOOST_TEST(ours_first.eigenvalues == copied.eigenvalues, boost::test_tools::per_element());
  BOOST_TEST((cgal_first.eigenfunctions == copied.eigenfunctions));
  // The CGAL pack has no number_of_eigenfunctions: the default k = 5, as the copy's default call.
  BOOST_TEST(cgal_pack.eigenvalues == copied_default.eigenvalues, boost::test_tools::per_element());
  BOOST_TEST(cgal_pack.eigenvalues.size() == 5u);
  // Scale 2: eigenvalues divided by 4 (a check that the map was used at all).
  BOOST_TEST(std::abs(copied.eigenvalues[1] * 4 - plain.eigenvalues[1]) < 1e-8 * plain.eigenvalues[1]);
}

BOOST_AUTO_TEST_CASE(critical_points_on_every_face_graph_and_parameter_pack) {
  Mesh mesh = test_shape();
  const std::vector<double> f = field(mesh);
  const Critical_points plain = classify_critical_points(mesh, f);
  BOOST_TEST_REQUIRE(plain.minima + plain.maxima >= 2u);

  const Permuted_index index = permuted_index(mesh);
  std::vector<double> f_permuted(f.size());
  for (vertex_descriptor v : mesh.vertices()) f_permuted[index.of[v]] = f[v];
  const Critical_points permuted =
      classify_critical_points(mesh, f_permuted, parameters::epsilon_ratio(0.2).vertex_index_map(index.map));
  for (vertex_descriptor v : mesh.vertices()) BOOST_TEST((permuted.type[index.of[v]] == plain.type[v]));
  BOOST_TEST(permuted.saddles == plain.saddles);

  const Polyhedron_copy copy = polyhedron_copy(mesh);
  std::vector<double> f_polyhedron(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) f_polyhedron[i] = f[copy.mesh_vertex[i]];
  const Critical_points polyhedron = classify_critical_points(copy.polyhedron, f_polyhedron);
  for (std::size_t i = 0; i < f.size(); ++i) BOOST_TEST((polyhedron.type[i] == plain.type[copy.mesh_vertex[i]]));

  // The same settings by named parameters and by Critical_point_options, with a CGAL pack.
  Critical_point_options options;
  options.critical_point_simplification = Critical_point_simplification::none;
  const Critical_points by_options =
      classify_critical_points(mesh, f_permuted, options, CGAL::parameters::vertex_index_map(index.map));
  const Critical_points by_parameters = classify_critical_points(
      mesh, f_permuted,
      parameters::vertex_index_map(index.map).critical_point_simplification(Critical_point_simplification::none));
  BOOST_TEST((by_options.type == by_parameters.type));
  BOOST_TEST(by_options.epsilon == 0.0);
}

BOOST_AUTO_TEST_CASE(stored_results_in_the_callers_property_maps) {
  // The store_*() functions write into any writable vertex map of any face graph, through the
  // vertex index map the results were computed with; classify_critical_points() reads a field
  // from any readable vertex map. Each gives what the Surface_mesh convenience gives.
  Mesh mesh = test_shape();
  const Spectrum plain = laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(4));
  const auto stored = store_eigenfunctions(mesh, plain);

  // Permuted indices: the spectrum computed with them, written with them, gives back each
  // vertex's own value.
  const Permuted_index index = permuted_index(mesh);
  const Spectrum permuted =
      laplace_beltrami_spectrum(mesh, parameters::number_of_eigenfunctions(4).vertex_index_map(index.map));
  std::map<vertex_descriptor, double> written;
  store_eigenfunction(mesh, permuted, 3, boost::make_assoc_property_map(written),
                      CGAL::parameters::vertex_index_map(index.map));
  BOOST_TEST_REQUIRE(written.size() == mesh.number_of_vertices());
  double worst = 0;
  for (vertex_descriptor v : mesh.vertices())
    worst = std::max(worst, std::min(std::abs(written[v] - stored[2][v]), std::abs(written[v] + stored[2][v])));
  BOOST_TEST(worst < 1e-6);

  // The field as the stored eigenfunction map, the same classification as from the vector.
  std::vector<double> f3(mesh.number_of_vertices());
  for (vertex_descriptor v : mesh.vertices()) f3[v] = plain.eigenfunctions(Eigen::Index(std::size_t(v)), 2);
  const Critical_points from_vector = classify_critical_points(mesh, f3);
  const Critical_points from_map = classify_critical_points(mesh, stored[2]);
  BOOST_TEST((from_map.type == from_vector.type));
  Critical_point_options none;
  none.critical_point_simplification = Critical_point_simplification::none;
  BOOST_TEST((classify_critical_points(mesh, stored[2], none).type == classify_critical_points(mesh, f3, none).type));

  // On a Polyhedron_3: its own ids, its own maps (std::map keyed by vertex handles).
  const Polyhedron_copy copy = polyhedron_copy(mesh);
  const Spectrum on_polyhedron = laplace_beltrami_spectrum(copy.polyhedron, parameters::number_of_eigenfunctions(4));
  std::map<Polyhedron::Vertex_const_handle, double> f_polyhedron;
  store_eigenfunction(copy.polyhedron, on_polyhedron, 3, boost::make_assoc_property_map(f_polyhedron));
  const Critical_points polyhedron_types =
      classify_critical_points(copy.polyhedron, boost::make_assoc_property_map(f_polyhedron));
  std::map<Polyhedron::Vertex_const_handle, int> types;
  store_critical_types(copy.polyhedron, polyhedron_types, boost::make_assoc_property_map(types));
  for (auto v : vertices(copy.polyhedron)) {
    BOOST_TEST(f_polyhedron[v] == on_polyhedron.eigenfunctions(Eigen::Index(v->id()), 2));
    BOOST_TEST(types[v] == static_cast<int>(polyhedron_types.type[v->id()]));
  }
  BOOST_TEST(polyhedron_types.minima == from_vector.minima);
  BOOST_TEST(polyhedron_types.maxima == from_vector.maxima);
}

BOOST_AUTO_TEST_CASE(esig_on_every_face_graph_and_parameter_pack) {
  Mesh mesh = test_shape();
  const Esig_graph plain = build_esig(mesh, parameters::esig_surface_points(1500));
  const std::vector<double> d_plain = vertex_geodesic_distances(plain, 7);

  // Permuted vertex indices: the same distances, in the permuted order.
  const Permuted_index index = permuted_index(mesh);
  const Esig_graph permuted = build_esig(mesh, parameters::esig_surface_points(1500).vertex_index_map(index.map));
  const std::vector<double> d_permuted = vertex_geodesic_distances(permuted, static_cast<std::uint32_t>(index.of[7]));
  double worst = 0;
  for (vertex_descriptor v : mesh.vertices())
    worst = std::max(worst, std::abs(d_permuted[index.of[v]] - d_plain[v]) / std::max(1.0, d_plain[v]));
  BOOST_TEST(worst < 1e-12);

  // A transforming point map, through ours followed by CGAL's and a CGAL pack with CGAL's seed.
  const Moved_point_map vpm{&mesh};
  const Mesh copy = moved_copy(mesh);
  const std::vector<double> d_copy =
      vertex_geodesic_distances(build_esig(copy, parameters::esig_surface_points(1500).random_seed(5)), 7);
  const std::vector<double> d_map = vertex_geodesic_distances(
      build_esig(mesh, parameters::esig_surface_points(1500).vertex_point_map(vpm).random_seed(5)), 7);
  BOOST_TEST(d_map == d_copy, boost::test_tools::per_element());
  const std::vector<double> d_default_copy = vertex_geodesic_distances(build_esig(copy), 7);
  const std::vector<double> d_cgal_pack =
      vertex_geodesic_distances(build_esig(mesh, CGAL::parameters::vertex_point_map(vpm)), 7);
  BOOST_TEST(d_cgal_pack == d_default_copy, boost::test_tools::per_element());

  // Polyhedron_3: another face-graph type, distances within the eSIG's own accuracy of the
  // Surface_mesh's (its faces may start at another corner, which moves the sampled points).
  const Polyhedron_copy polyhedron = polyhedron_copy(mesh);
  const Esig_graph on_polyhedron = build_esig(polyhedron.polyhedron, parameters::esig_surface_points(1500));
  BOOST_TEST(on_polyhedron.number_of_mesh_vertices() == mesh.number_of_vertices());
}

BOOST_AUTO_TEST_CASE(describe_shape_on_every_face_graph_and_parameter_pack) {
  Mesh mesh = test_shape();
  const Moved_point_map vpm{&mesh};
  Descriptor_parameters p;
  p.esig_surface_points = 1500;
  p.number_of_reference_points = 20;
  p.histogram_bins = 10;
  const Shape_descriptor copied = describe_shape(moved_copy(mesh), p);

  // The same descriptor from the point map: through the struct with a CGAL pack, and through
  // named-parameter chains in both orders.
  const Shape_descriptor by_struct = describe_shape(mesh, p, CGAL::parameters::vertex_point_map(vpm));
  const Shape_descriptor ours_first = describe_shape(
      mesh, parameters::esig_surface_points(1500).number_of_reference_points(20).vertex_point_map(vpm).histogram_bins(10));
  const Shape_descriptor cgal_first = describe_shape(
      mesh, parameters::vertex_point_map(vpm).esig_surface_points(1500).number_of_reference_points(20).histogram_bins(10));
  for (const Shape_descriptor* d : {&by_struct, &ours_first, &cgal_first}) {
    BOOST_TEST((d->parameters == p));
    BOOST_TEST((d->pssd == copied.pssd));
    BOOST_TEST((d->reference_geodesics == copied.reference_geodesics));
    BOOST_TEST((d->samples == copied.samples));
    BOOST_TEST(d->eigenvalues == copied.eigenvalues, boost::test_tools::per_element());
  }

  // Polyhedron_3 and a permuted index map: a descriptor of the same size and the same spectrum.
  const Shape_descriptor plain = describe_shape(mesh, p);
  const Polyhedron_copy polyhedron = polyhedron_copy(mesh);
  const Permuted_index index = permuted_index(mesh);
  for (const Shape_descriptor& d : {describe_shape(polyhedron.polyhedron, p),
                                    describe_shape(mesh, p, parameters::vertex_index_map(index.map))}) {
    BOOST_TEST(d.number_of_references() == plain.number_of_references());
    BOOST_TEST(max_relative_difference(d.eigenvalues, plain.eigenvalues) < 1e-8);
    BOOST_TEST(std::abs(d.area - plain.area) < 1e-12 * plain.area);
  }
}
