// Declarations shared by the translation units of the Python module isomatch._isomatch (split so
// that its parts compile in parallel). The bindings are thin: each Python function converts its
// arguments, releases the GIL, calls one library function and converts the result.
#ifndef ISOMATCH_PYTHON_BINDINGS_H
#define ISOMATCH_PYTHON_BINDINGS_H

#include <isomatch/mesh.h>
#include <isomatch/mesh_io.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace isomatch {
namespace python {

namespace py = pybind11;

/// isomatch.Mesh: a validated mesh, the report of its validation and its faces as an array.
struct Python_mesh {
  std::string name;  ///< the file stem for a mesh read from a file (the descriptor's name), else empty
  Mesh mesh;
  Mesh_report report;
  std::vector<std::int64_t> faces;  ///< m x 3 vertex indices, row-major
};

/// Fills the faces of a validated mesh; `name` as Python_mesh::name.
std::shared_ptr<Python_mesh> finish_mesh(std::string name, Mesh mesh, Mesh_report report);

/// A path argument: str or os.PathLike.
std::string path_argument(const py::handle& path);

/// A read-only numpy view of `size` values of `data` (shape, strides in bytes) that keeps `owner`
/// alive.
py::array read_only_view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                         const py::handle& owner);

void bind_exceptions(py::module_& m);
void bind_mesh(py::module_& m);
void bind_descriptors(py::module_& m);

}  // namespace python
}  // namespace isomatch

#endif  // ISOMATCH_PYTHON_BINDINGS_H
