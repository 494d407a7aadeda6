// isomatch.Mesh, read_mesh, spectrum, critical_points and build_esig.
#include "bindings.h"

#include <isomatch/critical_points.h>
#include <isomatch/descriptors.h>
#include <isomatch/esig_geodesics.h>
#include <isomatch/exceptions.h>
#include <isomatch/spectrum.h>

#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <sstream>
#include <vector>

namespace isomatch {
namespace python {
namespace {

static_assert(sizeof(Point_3) == 3 * sizeof(double), "Mesh.vertices views the points as an (n, 3) array");

}  // namespace

std::shared_ptr<Python_mesh> finish_mesh(std::string name, Mesh mesh, Mesh_report report) {
  auto result = std::make_shared<Python_mesh>();
  result->name = std::move(name);
  result->mesh = std::move(mesh);
  result->report = std::move(report);
  if (result->mesh.has_garbage()) result->mesh.collect_garbage();
  result->faces.reserve(3 * result->mesh.number_of_faces());
  for (const auto f : result->mesh.faces())
    for (const auto v : result->mesh.vertices_around_face(result->mesh.halfedge(f)))
      result->faces.push_back(static_cast<std::int64_t>(v.idx()));
  return result;
}

namespace {

/// Mesh(vertices, faces): the arrays as a polygon soup, validated as a mesh file is.
std::shared_ptr<Python_mesh> mesh_from_arrays(const py::array& vertices, const py::array& faces, bool keep_all_components,
                                              bool strict) {
  const std::string source = "Mesh(vertices, faces)";
  if (vertices.ndim() != 2 || vertices.shape(1) != 3)
    throw Input_error(source + ": vertices must be an (n, 3) array, got shape " +
                      py::str(py::tuple(py::cast(std::vector<py::ssize_t>(vertices.shape(), vertices.shape() + vertices.ndim())))).cast<std::string>());
  if (vertices.dtype().kind() != 'f' || vertices.dtype().itemsize() != 8)
    throw Input_error(source + ": vertices must be float64, got " + py::str(vertices.dtype()).cast<std::string>());
  if (faces.ndim() != 2 || faces.shape(1) != 3)
    throw Input_error(source + ": faces must be an (m, 3) array of vertex indices, got shape " +
                      py::str(py::tuple(py::cast(std::vector<py::ssize_t>(faces.shape(), faces.shape() + faces.ndim())))).cast<std::string>());
  if (faces.dtype().kind() != 'i' && faces.dtype().kind() != 'u')
    throw Input_error(source + ": faces must be an integer array, got " + py::str(faces.dtype()).cast<std::string>());
  const auto v = py::array_t<double, py::array::forcecast>::ensure(vertices).unchecked<2>();
  const auto f = py::array_t<std::int64_t, py::array::forcecast>::ensure(faces).unchecked<2>();
  Polygon_soup soup;
  soup.points.resize(static_cast<std::size_t>(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i) soup.points[i] = {v(i, 0), v(i, 1), v(i, 2)};
  soup.polygons.resize(static_cast<std::size_t>(f.shape(0)));
  for (py::ssize_t i = 0; i < f.shape(0); ++i)
    for (py::ssize_t c = 0; c < 3; ++c) {
      if (f(i, c) < 0)
        throw Input_error(source + ": face " + std::to_string(i) + " has the negative vertex index " + std::to_string(f(i, c)));
      soup.polygons[i].push_back(static_cast<std::size_t>(f(i, c)));
    }
  py::gil_scoped_release release;
  Mesh_report report;
  Mesh mesh = mesh_from_polygon_soup(std::move(soup), source, keep_all_components, &report, strict);
  return finish_mesh("", std::move(mesh), std::move(report));
}

/// isomatch.Esig.
struct Python_esig {
  Esig_graph graph;
};

/// MeshReport and Mesh.
void bind_mesh_classes(py::module_& m) {
  py::class_<Mesh_report>(m, "MeshReport", "What reading and validating a mesh found and changed (isomatch::Mesh_report).")
      .def_readonly("source", &Mesh_report::source, "file name, or 'Mesh(vertices, faces)'")
      .def_readonly("input_vertices", &Mesh_report::input_vertices)
      .def_readonly("input_faces", &Mesh_report::input_faces)
      .def_readonly("triangulated_polygons", &Mesh_report::triangulated_polygons)
      .def_readonly("merged_duplicate_points", &Mesh_report::merged_duplicate_points)
      .def_readonly("removed_duplicate_faces", &Mesh_report::removed_duplicate_faces)
      .def_readonly("removed_isolated_vertices", &Mesh_report::removed_isolated_vertices)
      .def_readonly("reoriented_faces", &Mesh_report::reoriented_faces)
      .def_readonly("components", &Mesh_report::components)
      .def_readonly("dropped_component_vertices", &Mesh_report::dropped_component_vertices)
      .def_readonly("reconstructed_from_points", &Mesh_report::reconstructed_from_points,
                    "points of a cloud whose surface was reconstructed (0 for a mesh)")
      .def_readonly("strict", &Mesh_report::strict, "read with strict=True: defects were refused, not repaired")
      .def_readonly("removed_degenerate_faces", &Mesh_report::removed_degenerate_faces,
                    "zero-area or needle faces removed")
      .def_readonly("collapsed_edges", &Mesh_report::collapsed_edges, "shortest edges of degenerate faces collapsed")
      .def_readonly("cut_non_manifold_edges", &Mesh_report::cut_non_manifold_edges,
                    "edges in more than two faces, cut into manifold sheets")
      .def_readonly("split_non_manifold_vertices", &Mesh_report::split_non_manifold_vertices,
                    "vertex copies added to split non-manifold vertices and cut non-manifold edges")
      .def_readonly("repaired_area_change", &Mesh_report::repaired_area_change,
                    "|area after - area before| of the degenerate-face removal")
      .def_readonly("changes", &Mesh_report::changes, "one human-readable line per change made")
      .def("__repr__", [](const Mesh_report& r) {
        std::ostringstream s;
        s << "MeshReport(source='" << r.source << "', input_vertices=" << r.input_vertices
          << ", input_faces=" << r.input_faces << ", changes=" << r.changes.size() << ")";
        return s.str();
      });

  py::class_<Python_mesh, std::shared_ptr<Python_mesh>>(m, "Mesh",
      "A validated triangle mesh: triangles only, oriented, manifold, no isolated vertex and, unless\n"
      "keep_all_components, the connected component of largest area.")
      .def(py::init(&mesh_from_arrays), py::arg("vertices"), py::arg("faces"), py::arg("keep_all_components") = false,
           py::arg("strict") = false,
           "vertices: (n, 3) float64 array; faces: (m, 3) integer array of vertex indices. Validated and\n"
           "repaired as a mesh file is (duplicates merged, orientation made consistent, non-manifold\n"
           "vertices split, zero-area faces collapsed, ...; see .report); strict=True refuses the defects\n"
           "that would be repaired (InvalidMeshError) instead.\n"
           "Raises InputError for arrays of the wrong shape or dtype, negative or out-of-range indices or\n"
           "non-finite coordinates, InvalidMeshError for a mesh that cannot be processed.")
      .def_property_readonly("vertices", [](const py::object& self) {
        const Python_mesh& m = self.cast<const Python_mesh&>();
        const auto n = static_cast<py::ssize_t>(m.mesh.number_of_vertices());
        const double* data = n > 0 ? reinterpret_cast<const double*>(&m.mesh.point(*m.mesh.vertices().begin())) : nullptr;
        return read_only_view(data, {n, 3}, {3 * sizeof(double), sizeof(double)}, self);
      }, "(n, 3) float64, a read-only view of the mesh's points")
      .def_property_readonly("faces", [](const py::object& self) {
        const Python_mesh& m = self.cast<const Python_mesh&>();
        py::array_t<std::int64_t> view({static_cast<py::ssize_t>(m.faces.size() / 3), py::ssize_t(3)},
                                       {3 * sizeof(std::int64_t), sizeof(std::int64_t)}, m.faces.data(), self);
        view.attr("setflags")(py::arg("write") = false);
        return view;
      }, "(m, 3) int64 vertex indices of the triangles, read-only")
      .def_property_readonly("report", [](const Python_mesh& m) { return m.report; }, "the MeshReport of the validation")
      .def_readonly("name", &Python_mesh::name, "the file stem of a mesh read from a file (its descriptor's name), else ''")
      .def("__repr__", [](const Python_mesh& m) {
        return "Mesh(" + std::to_string(m.mesh.number_of_vertices()) + " vertices, " +
               std::to_string(m.mesh.number_of_faces()) + " faces)";
      });

}

/// read_mesh, read_point_cloud and spectrum: from files to eigenpairs.
void bind_reading_and_spectrum(py::module_& m) {
  m.def("read_mesh", [](const py::object& path, bool keep_all_components, bool strict) {
        const std::string file = path_argument(path);
        py::gil_scoped_release release;
        Mesh_report report;
        Mesh mesh = read_mesh(file, &report, parameters::keep_all_components(keep_all_components).strict(strict));
        return finish_mesh(mesh_name_from_path(file), std::move(mesh), std::move(report));
      }, py::arg("path"), py::arg("keep_all_components") = false, py::arg("strict") = false,
      "Reads and validates an OFF, PLY, OBJ or STL file or a point cloud (.xyz, .pts, PLY without\n"
      "faces: its surface is reconstructed), optionally .xz or .gz compressed; repairs what can be\n"
      "repaired (see .report), or with strict=True refuses it. Raises InputError (or InvalidMeshError)\n"
      "naming the file and the problem.");

  m.def("read_point_cloud", [](const py::object& path) {
        const std::string file = path_argument(path);
        std::vector<std::array<double, 3>> points;
        {
          py::gil_scoped_release release;
          points = read_point_cloud(file);
        }
        py::array_t<double> array({static_cast<py::ssize_t>(points.size()), py::ssize_t(3)});
        auto out = array.mutable_unchecked<2>();
        for (std::size_t i = 0; i < points.size(); ++i)
          for (int c = 0; c < 3; ++c) out(static_cast<py::ssize_t>(i), c) = points[i][c];
        return array;
      }, py::arg("path"),
      "The points of a point cloud (.xyz, .pts, PLY without faces) or the vertices of a mesh file, as an\n"
      "(n, 3) float64 array. Raises InputError naming the file and the problem.");

  m.def("spectrum", [](const Python_mesh& mesh, int k, bool lumped) {
        auto spectrum = std::make_unique<Spectrum>();
        {
          py::gil_scoped_release release;
          *spectrum = laplace_beltrami_spectrum(
              mesh.mesh, parameters::number_of_eigenfunctions(k).lumped_mass(lumped));
        }
        const Spectrum* s = spectrum.get();
        py::capsule owner(spectrum.release(), [](void* p) { delete static_cast<Spectrum*>(p); });
        // Views into the Spectrum, which the capsule owns: no copy of the eigenfunctions.
        const auto count = static_cast<py::ssize_t>(s->eigenvalues.size());
        const auto rows = static_cast<py::ssize_t>(s->eigenfunctions.rows());
        const auto columns = static_cast<py::ssize_t>(s->eigenfunctions.cols());
        const auto size = static_cast<py::ssize_t>(sizeof(double));
        py::array eigenvalues(py::dtype::of<double>(), std::vector<py::ssize_t>{count}, std::vector<py::ssize_t>{size},
                              s->eigenvalues.data(), owner);
        py::array eigenfunctions(py::dtype::of<double>(), std::vector<py::ssize_t>{rows, columns},
                                 std::vector<py::ssize_t>{size, rows * size}, s->eigenfunctions.data(), owner);
        return py::make_tuple(eigenvalues, eigenfunctions);
      }, py::arg("mesh"), py::arg("k") = 11, py::arg("lumped") = false,
      "The k smallest eigenpairs of the Laplace-Beltrami operator (cotangent stiffness, consistent or,\n"
      "with lumped, diagonal linear-FEM mass; isomatch::laplace_beltrami_spectrum with\n"
      "number_of_eigenfunctions = k): eigenvalues (k,) ascending from 0, eigenfunctions (n, k)\n"
      "B-orthonormal, column i for eigenvalue i. Keywords and defaults are those of `isomatch spectrum`\n"
      "(--k 11, --lumped). Raises ParameterError for k out of range, SolverError if the iteration does\n"
      "not converge.");

}

/// CriticalPoints and critical_points.
void bind_critical_points(py::module_& m) {
  py::class_<Critical_points>(m, "CriticalPoints", "The classification of every vertex for one field (isomatch::Critical_points).")
      .def_property_readonly("types", [](const Critical_points& c) {
        py::array_t<std::int8_t> types(static_cast<py::ssize_t>(c.type.size()));
        std::copy(c.type.begin(), c.type.end(), reinterpret_cast<Critical_type*>(types.mutable_data()));
        return types;
      }, "(n,) int8 per vertex: 0 regular, 1 minimum, 2 maximum, 3 saddle")
      .def_property_readonly("minima", &Critical_points::minimum_vertices, "vertices that are minima, increasing")
      .def_property_readonly("maxima", &Critical_points::maximum_vertices, "vertices that are maxima, increasing")
      .def_property_readonly("saddles", &Critical_points::saddle_vertices, "saddle vertices, each once, increasing")
      .def_readonly("number_of_saddles", &Critical_points::saddles, "saddles counted with multiplicity (Euler relation)")
      .def_readonly("epsilon", &Critical_points::epsilon, "the threshold used, in units of the field")
      .def("__repr__", [](const Critical_points& c) {
        return "CriticalPoints(" + std::to_string(c.minima) + " minima, " + std::to_string(c.maxima) + " maxima, " +
               std::to_string(c.saddles) + " saddles)";
      });

  m.def("critical_points", [](const Python_mesh& mesh, const py::array& f, double epsilon_ratio) {
        if (f.ndim() != 1)
          throw Input_error("critical points: the field must be a 1-d array with one value per vertex, got " +
                            std::to_string(f.ndim()) + " dimensions");
        if (f.dtype().kind() != 'f' && f.dtype().kind() != 'i' && f.dtype().kind() != 'u')
          throw Input_error("critical points: the field must be a real array, got " + py::str(f.dtype()).cast<std::string>());
        const auto values = py::array_t<double, py::array::forcecast>::ensure(f);
        std::vector<double> field(values.data(), values.data() + values.size());
        py::gil_scoped_release release;
        return classify_critical_points(mesh.mesh, field, parameters::epsilon_ratio(epsilon_ratio));
      }, py::arg("mesh"), py::arg("f"), py::arg("epsilon_ratio") = Critical_point_options().epsilon_ratio,
      "Minima, maxima and saddles of the per-vertex field f (e.g. a column of spectrum()'s\n"
      "eigenfunctions), simplified by persistence with epsilon = epsilon_ratio * the largest edge\n"
      "variation of f (isomatch::classify_critical_points). Raises InputError if f does not have one\n"
      "finite value per vertex, ParameterError for a negative epsilon_ratio.");

}

/// Esig and build_esig.
void bind_esig(py::module_& m) {
  py::class_<Python_esig>(m, "Esig",
      "The extended surface intersection graph of a mesh (isomatch::Esig_graph): geodesic distances\n"
      "as shortest paths among points spread on the surface.")
      .def_property_readonly("number_of_nodes", [](const Python_esig& e) { return e.graph.number_of_nodes(); })
      .def_property_readonly("number_of_edges", [](const Python_esig& e) { return e.graph.number_of_edges(); })
      .def("geodesic_distances", [](const Python_esig& e, const std::vector<std::int64_t>& sources) {
        const auto n = static_cast<py::ssize_t>(e.graph.number_of_mesh_vertices());
        for (const std::int64_t s : sources)
          if (s < 0 || s >= n)
            throw Parameter_error("geodesic distances: source vertex " + std::to_string(s) + " is not a vertex of the mesh (" +
                                  std::to_string(n) + " vertices)");
        py::array_t<double> result({static_cast<py::ssize_t>(sources.size()), n});
        double* out = result.mutable_data();
        py::gil_scoped_release release;
        for (std::size_t k = 0; k < sources.size(); ++k) {
          const std::vector<double> d = vertex_geodesic_distances(e.graph, static_cast<std::uint32_t>(sources[k]));
          std::copy(d.begin(), d.end(), out + k * static_cast<std::size_t>(n));
        }
        return result;
      }, py::arg("sources"),
      "(len(sources), n) float64: the geodesic distance from each source mesh vertex to every mesh\n"
      "vertex (isomatch::vertex_geodesic_distances).");

  const Descriptor_parameters defaults;
  m.def("build_esig", [](const Python_mesh& mesh, std::size_t esig_surface_points, bool esig_use_mesh_vertices,
                         int esig_neighbors, std::uint64_t random_seed) {
        py::gil_scoped_release release;
        return Python_esig{build_esig(mesh.mesh, parameters::esig_surface_points(esig_surface_points)
                                                     .esig_use_mesh_vertices(esig_use_mesh_vertices)
                                                     .esig_neighbors(esig_neighbors)
                                                     .random_seed(random_seed))};
      }, py::arg("mesh"), py::arg("esig_surface_points") = defaults.esig_surface_points,
      py::arg("esig_use_mesh_vertices") = defaults.esig_use_mesh_vertices,
      py::arg("esig_neighbors") = defaults.esig_neighbors, py::arg("random_seed") = defaults.random_seed,
      "The eSIG of a mesh (isomatch::build_esig), by default the graph the descriptor pipeline builds\n"
      "(the pipeline keeps only each vertex's nearest node; here every vertex keeps the links that\n"
      "geodesic_distances() from a vertex needs). Raises ParameterError for settings out of range.");
}

}  // namespace

void bind_mesh(py::module_& m) {
  bind_mesh_classes(m);
  bind_reading_and_spectrum(m);
  bind_critical_points(m);
  bind_esig(m);
}

}  // namespace python
}  // namespace isomatch
