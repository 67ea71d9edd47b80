// The `artimate._artimate` extension: the library's readers, jobs and results for Python.
// The package's __init__.py re-exports it and adds the pure-Python conveniences.
#include "common.h"

#include <pybind11/stl.h>

namespace artimate::python {

PythonProgress::PythonProgress(py::object callback) : callback_(std::move(callback)) {
  if (!callback_.is_none() && !PyCallable_Check(callback_.ptr())) {
    throw py::type_error("progress: expected a callable (stage: str, fraction: float) or None");
  }
}

ProgressCallback PythonProgress::callback() const {
  if (callback_.is_none()) {
    return {};
  }
  // The callable is owned by this object, which outlives the released section: the copies
  // the library makes hold a borrowed pointer only, so they never touch reference counts
  // without the GIL.
  PyObject* raw = callback_.ptr();
  std::shared_ptr<std::exception_ptr> error = error_;
  return [raw, error](std::string_view stage, double fraction) {
    py::gil_scoped_acquire gil;
    if (*error) {
      throw CallbackRaised{}; // a worker reports after the callback already raised
    }
    try {
      const py::handle callable(raw);
      callable(py::str(stage.data(), stage.size()), fraction);
    } catch (py::error_already_set&) {
      *error = std::current_exception();
      throw CallbackRaised{};
    }
  };
}

py::object to_python(const nlohmann::json& j) {
  // Never freed: a static py::object would be released after the interpreter is gone.
  static const py::handle loads =
      py::object(py::module_::import("json").attr("loads")).release();
  return loads(j.dump());
}

py::array readonly_view(const double* data, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(double);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= shape[i];
  }
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

void bad_argument(const std::string& argument, const std::string& message) {
  throw py::value_error(argument + ": " + message);
}

} // namespace artimate::python

PYBIND11_MODULE(_artimate, m) {
  namespace ap = artimate::python;
  m.doc() = "Artimate: EMA recordings to rigged, animated tongue and jaw models (C++ library bindings).";
  m.attr("__version__") = ARTIMATE_VERSION;
  ap::bind_errors(m);
  ap::bind_ema(m);
  ap::bind_mesh(m);
  ap::bind_bundle(m);
}
