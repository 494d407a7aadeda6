// isomatch.Descriptor, describe, load_descriptor, dissimilarity, correspondence, Database and
// evaluate. The descriptor keywords are the entries of internal/descriptor_parameter_list.h, under
// their names and with their types and defaults, as the library, the tool and the manifest take
// them: the bindings hold no list of their own.
#include "bindings.h"

#include <isomatch/descriptor_database.h>
#include <isomatch/descriptors.h>
#include <isomatch/exceptions.h>
#include <isomatch/retrieval_evaluation.h>

#include <pybind11/stl.h>

#include <algorithm>
#include <filesystem>
#include <type_traits>

namespace isomatch {
namespace python {
namespace {

using Descriptor_pointer = std::shared_ptr<Shape_descriptor>;

// ----- descriptor parameters as keywords -----

/// The Python type of a parameter's values: bool, int, float, or str for an enumeration (its
/// enumerator names).
template <typename T>
constexpr const char* python_type() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_integral_v<T>) return "int";
  else if constexpr (std::is_floating_point_v<T>) return "float";
  else return "str";
}

template <typename T>
py::object python_value(T value) {
  if constexpr (std::is_same_v<T, bool>) return py::bool_(value);
  else if constexpr (std::is_integral_v<T>) return py::int_(value);
  else if constexpr (std::is_floating_point_v<T>) return py::float_(value);
  else return py::str(enumerator_name(value));
}

/// A keyword's value in the text form of Descriptor_parameters::to_string(), which the library's
/// parser then checks. A bool is not taken for a number (True reference points is a mistake),
/// a number is taken for a float, any integer (numpy's too) for an int.
/// @throws py::type_error naming the keyword for a value of another type
template <typename T>
std::string keyword_text(const py::handle& value, const char* name, const std::string& function) {
  const bool is_bool = py::isinstance<py::bool_>(value);
  const bool is_integer = !is_bool && PyIndex_Check(value.ptr());
  if constexpr (std::is_same_v<T, bool>) {
    if (is_bool) return value.cast<bool>() ? "1" : "0";
  } else if constexpr (std::is_integral_v<T>) {
    if (is_integer) return py::str(py::int_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
  } else if constexpr (std::is_floating_point_v<T>) {
    if (is_integer) return py::str(py::int_(py::reinterpret_borrow<py::object>(value))).cast<std::string>();
    if (py::isinstance<py::float_>(value)) return py::repr(value).cast<std::string>();
  } else {
    if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  }
  throw py::type_error(function + "(): " + name + " must be " + python_type<T>() + ", got " +
                       py::str(py::type::of(value).attr("__name__")).cast<std::string>());
}

/// One descriptor keyword: an entry of the parameter list.
struct Keyword {
  const char* name;
  const char* flag;  ///< the tool's option; where it is shorter than the name (refs, bins,
                     ///< sampling, epsilon) Python takes it too, as the command line does
  const char* type;  ///< python_type()
  const char* help;
  void (*set)(Descriptor_parameters&, const py::handle& value, const std::string& function);
  py::object (*get)(const Descriptor_parameters&);
};

/// The keywords, in the list's order (that of to_string() and the manifest).
const std::vector<Keyword>& keywords() {
  static const std::vector<Keyword> list = {
#define ISOMATCH_descriptor_parameter(name, type, default_value, minimum, maximum, flag, help, origin)   \
  {#name, flag, python_type<type>(), help,                                                                \
   [](Descriptor_parameters& p, const py::handle& value, const std::string& function) {                  \
     set_descriptor_parameter(p, #name, keyword_text<type>(value, #name, function));                      \
   },                                                                                                     \
   [](const Descriptor_parameters& p) { return python_value(p.name); }},
#include <isomatch/internal/descriptor_parameter_list.h>
#undef ISOMATCH_descriptor_parameter
  };
  return list;
}

/// The command line's shorter name of a keyword (its flag, dashes as underscores), or "" where the
/// flag is the name.
std::string short_keyword(const Keyword& k) {
  std::string flag = k.flag;
  std::replace(flag.begin(), flag.end(), '-', '_');
  return flag == k.name ? std::string() : flag;
}

py::dict parameters_dict(const Descriptor_parameters& parameters) {
  py::dict d;
  for (const Keyword& k : keywords()) d[k.name] = k.get(parameters);
  return d;
}

/// The Descriptor_parameters set by the keywords of `function`, the others at their defaults.
/// A value out of its parameter's range gets the library's message (ParameterError).
Descriptor_parameters parameters_from_keywords(const py::kwargs& kwargs, const std::string& function) {
  Descriptor_parameters parameters;
  std::vector<const Keyword*> given;
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    const auto k = std::find_if(keywords().begin(), keywords().end(),
                                [&](const Keyword& k) { return key == k.name || key == short_keyword(k); });
    if (k == keywords().end())
      throw py::type_error(function + "() got an unexpected keyword argument '" + key + "'");
    if (std::find(given.begin(), given.end(), &*k) != given.end())
      throw py::type_error(function + "() got both " + k->name + " and " + short_keyword(*k) + " (one parameter)");
    given.push_back(&*k);
    k->set(parameters, item.second, function);
  }
  validate_descriptor_parameters(parameters);
  return parameters;
}

std::string keywords_doc() {
  std::string doc = "Descriptor parameters (keywords: name: type = default, see isomatch.descriptor_parameters()):\n";
  const Descriptor_parameters defaults;
  for (const Keyword& k : keywords()) {
    const std::string short_name = short_keyword(k);
    doc += "  " + std::string(k.name) + ": " + k.type + " = " + py::repr(k.get(defaults)).cast<std::string>() +
           (short_name.empty() ? "" : " (or " + short_name + "=, as on the command line)") + "\n      " + k.help + "\n";
  }
  return doc;
}

// ----- descriptors -----

Matching_method method_argument(const std::string& method) { return parse_matching_method(method); }

Descriptor_pointer describe_mesh(const Python_mesh& mesh, const Descriptor_parameters& parameters) {
  py::gil_scoped_release release;
  auto descriptor = std::make_shared<Shape_descriptor>(
      describe_shape(mesh.mesh, parameters));
  descriptor->name = mesh.name;
  return descriptor;
}

/// A Descriptor, or a Mesh described with `parameters`.
Descriptor_pointer descriptor_argument(const py::handle& shape, const Descriptor_parameters& parameters) {
  if (py::isinstance<Shape_descriptor>(shape)) return shape.cast<Descriptor_pointer>();
  if (py::isinstance<Python_mesh>(shape)) return describe_mesh(shape.cast<const Python_mesh&>(), parameters);
  throw py::type_error("expected an isomatch.Descriptor or an isomatch.Mesh, got " +
                       py::str(py::type::of(shape)).cast<std::string>());
}

std::vector<Shape_descriptor> load_nonempty(const Descriptor_database& database) {
  std::vector<Shape_descriptor> descriptors = database.load_all();
  if (descriptors.empty()) throw Input_error(database.folder() + ": the database holds no descriptor");
  return descriptors;
}

py::array matrix_array(Eigen::MatrixXd matrix) {
  auto owner = std::make_unique<Eigen::MatrixXd>(std::move(matrix));
  const Eigen::MatrixXd* m = owner.get();
  py::capsule capsule(owner.release(), [](void* p) { delete static_cast<Eigen::MatrixXd*>(p); });
  return py::array(py::dtype::of<double>(), {static_cast<py::ssize_t>(m->rows()), static_cast<py::ssize_t>(m->cols())},
                   {static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(m->rows() * sizeof(double))},
                   m->data(), capsule);
}

/// Database.index(): index_meshes() on the files, one dict per file.
py::list index_entries(const Descriptor_database& d, const std::vector<py::object>& files, unsigned threads, bool strict) {
  std::vector<std::string> paths, names;
  for (const py::object& file : files) {
    paths.push_back(path_argument(file));
    names.push_back(mesh_name_from_path(paths.back()));
  }
  Index_options options;
  options.threads = threads;
  options.strict = strict;
  std::vector<Indexed_mesh> result;
  {
    py::gil_scoped_release release;
    result = index_meshes(d, paths, names, options);
  }
  py::list entries;
  for (const Indexed_mesh& mesh : result) {
    py::dict entry;
    entry["path"] = mesh.path;
    entry["name"] = mesh.name;
    entry["outcome"] = mesh.outcome == Indexed_mesh::Outcome::indexed ? "indexed"
                       : mesh.outcome == Indexed_mesh::Outcome::kept  ? "kept"
                                                                     : "failed";
    entry["error"] = mesh.error;
    entry["repairs"] = mesh.repairs;
    entry["seconds"] = mesh.seconds;
    entries.append(entry);
  }
  return entries;
}

/// Descriptor_parameters' defaults and the Descriptor class.
void bind_descriptor_class(py::module_& m) {
  m.def("descriptor_parameters", [] { return parameters_dict(Descriptor_parameters()); },
        "The descriptor parameters with their defaults, in the library's order (that of the database\n"
        "manifest's parameters line): the keywords of describe(), Database() and distributed.index().");

  py::class_<Shape_descriptor, Descriptor_pointer>(m, "Descriptor",
      "The descriptor of one shape (isomatch::Shape_descriptor): the PSSDs of its reference points, their\n"
      "geodesic distances and the samples. Arrays are read-only views into the descriptor.")
      .def_readwrite("name", &Shape_descriptor::name, "shape name (the mesh's file stem; the database file name)")
      .def_property_readonly("parameters", [](const Shape_descriptor& d) { return parameters_dict(d.parameters); },
                             "the descriptor parameters it was made with, by name")
      .def_property_readonly("pssd", [](const py::object& self) {
        const Shape_descriptor& d = self.cast<const Shape_descriptor&>();
        return read_only_view(d.pssd.data(), {d.pssd.rows(), d.pssd.cols()},
                              {static_cast<py::ssize_t>(d.pssd.cols() * sizeof(double)), sizeof(double)}, self);
      }, "(r, B + 4) float64: per reference point B histogram bins, b_max, b_max - b_min, mean squared\n"
         "normalized distance to Q, surface variation (paper §4.1)")
      .def_property_readonly("sorted_feature", [](const py::object& self) {
        const Shape_descriptor& d = self.cast<const Shape_descriptor&>();
        const py::ssize_t components = d.pssd.cols(), levels = components > 0 ? d.sorted_feature.size() / components : 0;
        return read_only_view(d.sorted_feature.data(), {components, levels},
                              {static_cast<py::ssize_t>(levels * sizeof(double)), sizeof(double)}, self);
      }, "(B + 4, r) float64: row c is PSSD component c's distribution over all samples of Q, its sorted\n"
         "values averaged over r equal shares (what method=\"sorted\" compares by L1); (B + 4, 0) for a\n"
         "descriptor read from a .isod file of format version 3 or older")
      .def_property_readonly("reference_geodesics", [](const py::object& self) {
        const Shape_descriptor& d = self.cast<const Shape_descriptor&>();
        const Eigen::MatrixXd& g = d.reference_geodesics;
        return read_only_view(g.data(), {g.rows(), g.cols()},
                              {sizeof(double), static_cast<py::ssize_t>(g.rows() * sizeof(double))}, self);
      }, "(r, r) float64: geodesic distances among the reference points divided by g_max")
      .def_property_readonly("samples", [](const py::object& self) {
        const Shape_descriptor& d = self.cast<const Shape_descriptor&>();
        return read_only_view(d.samples.empty() ? nullptr : d.samples.front().data(),
                              {static_cast<py::ssize_t>(d.samples.size()), 3}, {3 * sizeof(double), sizeof(double)}, self);
      }, "(|Q|, 3) float64: the sample positions in sampling order; the first r are the reference points")
      .def_readonly("anchors", &Shape_descriptor::anchors, "the first `anchors` samples are the anchors (§3.2)")
      .def_readonly("g_max", &Shape_descriptor::g_max, "largest geodesic distance among the samples (mesh units); 0 when the sampling computed none (a spectral distance sampled otherwise than by ours)")
      .def_readonly("area", &Shape_descriptor::area, "surface area (mesh units)")
      .def_property_readonly("eigenvalues", [](const py::object& self) {
        const Shape_descriptor& d = self.cast<const Shape_descriptor&>();
        return read_only_view(d.eigenvalues.data(), {static_cast<py::ssize_t>(d.eigenvalues.size())}, {sizeof(double)}, self);
      }, "the Laplace-Beltrami eigenvalues of the mesh computed on the way")
      .def_property_readonly("number_of_references", &Shape_descriptor::number_of_references)
      .def("save", [](const Shape_descriptor& d, const py::object& path, bool compact) {
        const std::string file = path_argument(path);
        py::gil_scoped_release release;
        write_descriptor(file, d, compact ? Isod_version::compact : Isod_version::full);
      }, py::arg("path"), py::kw_only(), py::arg("compact") = false,
      "Writes the descriptor as a .isod file, atomically (what `isomatch describe -o` writes; compact=True:\n"
      "what `describe --compact` writes, the compact layout of doc/isod_format.md).")
      .def("__repr__", [](const Shape_descriptor& d) {
        return "Descriptor('" + d.name + "', " + std::to_string(d.number_of_references()) + " reference points, " +
               std::to_string(d.samples.size()) + " samples)";
      });

}

/// describe, load_descriptor, dissimilarity, correspondence, evaluate: the functions on descriptors.
void bind_descriptor_functions(py::module_& m) {
  m.def("describe", [](const Python_mesh& mesh, const py::kwargs& kwargs) {
        return describe_mesh(mesh, parameters_from_keywords(kwargs, "describe"));
      }, py::arg("mesh"),
      ("Extracts the shape descriptor of a mesh: the whole pipeline of the paper\n"
       "(isomatch::describe_shape). Its name is the mesh's (the file stem, or '' for Mesh(vertices, faces)).\n"
       "Raises ParameterError for a parameter out of its range, SolverError, InvalidMeshError.\n\n" +
       keywords_doc()).c_str());

  m.def("mesh_name_from_path", &mesh_name_from_path, py::arg("path"),
        "The shape name of a mesh file, its stem: 'a/b/michael0.off.xz' -> 'michael0'.");

  m.def("load_descriptor", [](const py::object& path) {
        const std::string file = path_argument(path);
        py::gil_scoped_release release;
        return std::make_shared<Shape_descriptor>(read_descriptor(file));
      }, py::arg("path"), "Reads a .isod file. Raises InputError naming the file if it is missing or damaged.");

  m.def("dissimilarity", [](const Descriptor_pointer& a, const Descriptor_pointer& b, const std::string& method) {
        const Matching_method matching = method_argument(method);
        py::gil_scoped_release release;
        return dissimilarity(*a, *b, matching);
      }, py::arg("a"), py::arg("b"), py::arg("method") = "bgm",
      "The dissimilarity of two descriptors made with equal parameters: 'bgm' (bipartite matching of the\n"
      "PSSDs, delta*), 'fv' (Fiedler-ordered L1, delta_L*) (paper §4.2), 'sorted' (L1 of each PSSD component's\n"
      "distribution over all samples: a lower bound of bgm at an L1 distance's cost), 'shapedna' (the area-scaled\n"
      "eigenvalues 2..11, Euclidean) or 'combined' (geometric mean of bgm per reference point and the\n"
      "Euclidean distance of the Weyl-normalized eigenvalues lambda_{j+1} area / (4 pi j), j = 1..20)\n"
      "(isomatch::dissimilarity).\n"
      "Raises InputError if their parameters differ, ParameterError for another method.");

  m.def("correspondence", [](const Descriptor_pointer& a, const Descriptor_pointer& b) {
        Bipartite_matching matching;
        {
          py::gil_scoped_release release;
          matching = bipartite_matching_dissimilarity(*a, *b);
        }
        py::array_t<std::int64_t> result(static_cast<py::ssize_t>(matching.correspondence.size()));
        for (std::size_t i = 0; i < matching.correspondence.size(); ++i)
          result.mutable_at(i) = matching.correspondence[i] == Linear_assignment::unmatched
                                     ? -1 : static_cast<std::int64_t>(matching.correspondence[i]);
        return result;
      }, py::arg("a"), py::arg("b"),
      "pi*, the optimal bipartite matching of the reference points: entry i is the reference point of b\n"
      "matched to reference point i of a (row i of a.pssd), -1 if unmatched.");

}

/// Database.query and Database.distances.
void add_database_queries(py::class_<Descriptor_database>& database) {
  database
      .def("query", [](const Descriptor_database& d, const py::handle& shape, std::size_t top, const std::string& method,
                       unsigned threads, bool exact, std::size_t candidates) {
        const Matching_method matching = method_argument(method);
        const Descriptor_pointer query = descriptor_argument(shape, d.parameters());
        Search_options search;
        search.exact = exact;
        search.candidates = candidates;
        std::vector<Ranked_shape> ranking;
        {
          py::gil_scoped_release release;
          ranking = rank_database(*query, load_nonempty(d), matching, search, threads);
        }
        if (ranking.size() > top) ranking.resize(top);
        py::list result;
        for (const Ranked_shape& r : ranking) result.append(py::make_tuple(r.name, r.dissimilarity));
        return result;
      }, py::arg("shape"), py::arg("top") = 10, py::arg("method") = "bgm", py::arg("threads") = 1,
      py::arg("exact") = false, py::arg("candidates") = Search_options::default_candidates,
      "The `top` database shapes nearest to a Descriptor or a Mesh (described with the database's\n"
      "parameters), as (name, dissimilarity) pairs, best first (isomatch::rank_database; `isomatch query`).\n"
      "threads = 0 uses every core; the result does not depend on it.\n"
      "bgm and combined search in two stages unless exact=True: the `candidates` shapes nearest by FV\n"
      "and the Weyl spectrum combined, ranked by their exact dissimilarity; the values are exact,\n"
      "the set of shapes ranked is the prefilter's (`isomatch query --candidates K`, `--exact`). fv and\n"
      "shapedna always rank every shape. candidates >= len(database) gives the exhaustive ranking.")
      .def("distances", [](const Descriptor_database& d, const std::string& method, unsigned threads) {
        const Matching_method matching = method_argument(method);
        Eigen::MatrixXd matrix;
        {
          py::gil_scoped_release release;
          matrix = dissimilarity_matrix(load_nonempty(d), matching, threads);
        }
        return matrix_array(std::move(matrix));
      }, py::arg("method") = "bgm", py::arg("threads") = 1,
      "The (n, n) dissimilarity matrix of the database's shapes in the order of .names\n"
      "(isomatch::dissimilarity_matrix; `isomatch distances`).")
      .def("__repr__", [](const Descriptor_database& d) { return "Database('" + d.folder() + "')"; });
}

/// The Database class: a folder of descriptors, indexed, queried, compared.
void bind_database(py::module_& m) {
  auto database = py::class_<Descriptor_database>(m, "Database",
      ("A folder of .isod descriptors made with one set of parameters (isomatch::Descriptor_database),\n"
      "the folder `isomatch index` writes.\n\n"
      "Database(folder) opens the database in folder, or creates it with the default parameters;\n"
      "Database(folder, **parameters) creates it with these (or opens it if it has them: ParameterError\n"
      "if it holds descriptors made with others). compact=True: a database of compact .isod files\n"
      "(`isomatch index --compact`; ParameterError if the folder holds a database of full ones).\n\n" +
      keywords_doc()).c_str())
      .def(py::init([](const py::object& folder, bool compact, const py::kwargs& kwargs) {
             const std::string path = path_argument(folder);
             const Descriptor_parameters parameters = parameters_from_keywords(kwargs, "Database");
             const bool defaults = kwargs.empty();
             const Isod_version layout = compact ? Isod_version::compact : Isod_version::full;
             py::gil_scoped_release release;
             if (defaults && std::filesystem::exists(std::filesystem::path(path) / Descriptor_database::manifest_name)) {
               const Descriptor_database existing = Descriptor_database::open(path);
               if (!compact) return existing;
               return Descriptor_database::create(path, existing.parameters(), layout);  // refuses a full one
             }
             return Descriptor_database::create(path, parameters, layout);
           }), py::arg("folder"), py::kw_only(), py::arg("compact") = false)
      .def_property_readonly("compact", [](const Descriptor_database& d) { return d.isod_version() == Isod_version::compact; },
           "whether the database's .isod files have the compact layout")
      .def_property_readonly("folder", &Descriptor_database::folder)
      .def_property_readonly("parameters", [](const Descriptor_database& d) { return parameters_dict(d.parameters()); })
      .def_property_readonly("names", &Descriptor_database::names, "the shape names, sorted (the order of distances())")
      .def("__len__", [](const Descriptor_database& d) { return d.names().size(); })
      .def("__contains__", &Descriptor_database::contains, py::arg("name"))
      .def("contains_up_to_date", &Descriptor_database::contains_up_to_date, py::arg("name"), py::arg("mesh_path"),
           "Whether the descriptor of `name` exists, was written after mesh_path was last modified, and\n"
           "reads back: what a rerun of an index keeps instead of describing the mesh again.")
      .def("index", &index_entries, py::arg("paths"), py::kw_only(), py::arg("threads") = 0, py::arg("strict") = false,
      "Describes mesh files into the database as `isomatch index` does (isomatch::index_meshes()):\n"
      "shapes named by their file stems, up-to-date descriptors kept, `threads` meshes at once (0: all\n"
      "cores), a file that cannot be read or described reported, not raised. Returns one dict per\n"
      "path: path, name, outcome ('indexed', 'kept' or 'failed'), error (starting with the path),\n"
      "repairs (what validation repaired) and seconds.")
      .def("load", [](const Descriptor_database& d, const std::string& name) {
        py::gil_scoped_release release;
        return std::make_shared<Shape_descriptor>(d.load(name));
      }, py::arg("name"), "The descriptor of `name`.")
      .def("add", [](const Descriptor_database& d, const py::handle& shape, const py::object& name) {
        Descriptor_pointer descriptor = descriptor_argument(shape, d.parameters());
        if (!name.is_none()) {
          descriptor = std::make_shared<Shape_descriptor>(*descriptor);
          descriptor->name = name.cast<std::string>();
        }
        py::gil_scoped_release release;
        d.add(*descriptor);
        return descriptor;
      }, py::arg("shape"), py::arg("name") = py::none(),
      "Adds a Descriptor (made with the database's parameters), or a Mesh described with them, under its\n"
      "name or `name`; writes <folder>/<name>.isod atomically. Returns the descriptor added.");
  add_database_queries(database);
}

/// Retrieval measures of a dissimilarity matrix.
void bind_evaluation(py::module_& m) {
  m.def("evaluate", [](const py::array& matrix, const py::sequence& labels) {
        if (matrix.ndim() != 2) throw Input_error("evaluate: the dissimilarity matrix must be a 2-d array");
        const auto array = py::array_t<double, py::array::forcecast>::ensure(matrix);
        if (!array) throw Input_error("evaluate: the dissimilarity matrix must be a real array");
        const auto values = array.unchecked<2>();
        Eigen::MatrixXd dissimilarities(values.shape(0), values.shape(1));
        for (py::ssize_t i = 0; i < values.shape(0); ++i)
          for (py::ssize_t j = 0; j < values.shape(1); ++j) dissimilarities(i, j) = values(i, j);
        std::vector<std::string> classes;
        for (const auto& label : labels) classes.push_back(py::str(label));
        Retrieval_measures r;
        {
          py::gil_scoped_release release;
          r = evaluate_retrieval(dissimilarities, classes);
        }
        // The keys and layout of `isomatch evaluate --json`.
        return py::module_::import("json").attr("loads")(retrieval_json(r));
      }, py::arg("matrix"), py::arg("labels"),
      "Retrieval measures of an (n, n) dissimilarity matrix (row = query) against n class labels\n"
      "(isomatch::evaluate_retrieval), as `isomatch evaluate --json` gives them: NN, FT, ST, E, DCG, mAP,\n"
      "P50, P100 as fractions, the precision-recall curve, the numbers of queries.");
}

}  // namespace

void bind_descriptors(py::module_& m) {
  bind_descriptor_class(m);
  bind_descriptor_functions(m);
  bind_database(m);
  bind_evaluation(m);
}

}  // namespace python
}  // namespace isomatch
