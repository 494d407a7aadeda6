// isomatch._isomatch: the module, its exceptions and the helpers shared by the bindings.
#include "bindings.h"

#include <isomatch/exceptions.h>
#include <isomatch/threads.h>

namespace isomatch {
namespace python {

namespace {
PyObject* error_type = nullptr;
PyObject* input_error_type = nullptr;
PyObject* invalid_mesh_error_type = nullptr;
PyObject* solver_error_type = nullptr;
PyObject* parameter_error_type = nullptr;

/// A new exception class isomatch.<name> with the given bases, added to the module.
PyObject* add_exception(py::module_& m, const char* name, const py::tuple& bases, const char* doc) {
  PyObject* type = PyErr_NewExceptionWithDoc(("isomatch." + std::string(name)).c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;  // the module holds it for the life of the interpreter
}
}  // namespace

std::string path_argument(const py::handle& path) {
  return py::str(py::module_::import("os").attr("fspath")(path)).cast<std::string>();
}

py::array read_only_view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                         const py::handle& owner) {
  py::array view(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

void bind_exceptions(py::module_& m) {
  // The library's error classes, with the same hierarchy; the Python built-in bases let callers
  // catch bad input as ValueError and solver failures as RuntimeError.
  error_type = add_exception(m, "Error", py::make_tuple(py::handle(PyExc_Exception)), "Base class of isomatch's errors.");
  input_error_type = add_exception(m, "InputError", py::make_tuple(py::handle(error_type), py::handle(PyExc_ValueError)),
                                   "Unreadable, malformed or unsupported input (a mesh, descriptor or CSV file, an array).");
  invalid_mesh_error_type = add_exception(m, "InvalidMeshError", py::make_tuple(py::handle(input_error_type)),
                                          "A mesh that was read but cannot be processed (degenerate, non-manifold, ...).");
  solver_error_type = add_exception(m, "SolverError", py::make_tuple(py::handle(error_type), py::handle(PyExc_RuntimeError)),
                                    "An iterative solver failed to converge within its iteration cap.");
  parameter_error_type = add_exception(m, "ParameterError", py::make_tuple(py::handle(error_type), py::handle(PyExc_ValueError)),
                                       "A parameter out of its range, or parameters that do not match.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Invalid_mesh_error& e) {
      PyErr_SetString(invalid_mesh_error_type, e.what());
    } catch (const Input_error& e) {
      PyErr_SetString(input_error_type, e.what());
    } catch (const Solver_error& e) {
      PyErr_SetString(solver_error_type, e.what());
    } catch (const Parameter_error& e) {
      PyErr_SetString(parameter_error_type, e.what());
    } catch (const Error& e) {
      PyErr_SetString(error_type, e.what());
    }
  });
}

}  // namespace python
}  // namespace isomatch

PYBIND11_MODULE(_isomatch, m) {
  m.doc() = "The compiled part of isomatch; import the package `isomatch`, which re-exports it.";
  m.attr("__version__") = ISOMATCH_VERSION;
  isomatch::python::bind_exceptions(m);
  isomatch::python::bind_mesh(m);
  isomatch::python::bind_descriptors(m);
  m.def("set_thread_limit", &isomatch::set_thread_limit, pybind11::arg("limit"),
        "set_thread_limit(limit) caps the threads of isomatch's parallel work in this process at limit\n"
        "(0 lifts the cap). Several processes describing shapes on one machine (Dask worker processes,\n"
        "batch jobs) should each take their share: isomatch.distributed sets it to the worker's threads.\n"
        "Results do not depend on it.");
  m.def("thread_limit", &isomatch::thread_limit, "The cap of set_thread_limit(), 0 if none.");
}
