#pragma once
// Shared by the binding files: registration functions, progress callbacks that cross the
// GIL, and conversions (JSON, arrays) the bindings need more than once.

#include "core/progress.h"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <exception>
#include <memory>
#include <string>

namespace artimate::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_ema(py::module_& m);
void bind_mesh(py::module_& m);
void bind_bundle(py::module_& m);

/// Thrown through the library when a Python progress callback raised; the binding that
/// made the callback rethrows the Python error once it holds the GIL again.
struct CallbackRaised : std::exception {
  const char* what() const noexcept override { return "the progress callback raised"; }
};

/// A Python callable (or None) as a ProgressCallback that may be called from any thread
/// while the GIL is released. Construct and destroy with the GIL held; call run() around the
/// released section so that an exception raised by the callback reaches Python.
class PythonProgress {
public:
  explicit PythonProgress(py::object callback);
  ProgressCallback callback() const;
  /// Runs `work` with the GIL released; rethrows the callback's Python error, if any.
  template <class F>
  auto run(F&& work) {
    try {
      py::gil_scoped_release release;
      return work();
    } catch (const CallbackRaised&) {
      std::rethrow_exception(*error_);
    }
  }

private:
  py::object callback_;
  std::shared_ptr<std::exception_ptr> error_ = std::make_shared<std::exception_ptr>();
};

/// nlohmann JSON → Python (dict, list, str, float, int, bool, None).
py::object to_python(const nlohmann::json& j);

/// A read-only NumPy view of `data` with `shape` (C order), kept alive by `owner`.
py::array readonly_view(const double* data, std::vector<py::ssize_t> shape, py::handle owner);

/// Raises ValueError "<argument>: <message>".
[[noreturn]] void bad_argument(const std::string& argument, const std::string& message);

} // namespace artimate::python
