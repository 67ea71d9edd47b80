// The library's error hierarchy (core/error.h) as Python exceptions. Each is also a
// standard Python exception (ValueError, OSError, RuntimeError), so callers can catch
// either; str(e) is the message the command line prints after "artimate: error: ".
#include "common.h"

#include "core/error.h"

namespace artimate::python {

namespace {

PyObject* new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("artimate.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!type) {
    throw py::error_already_set();
  }
  m.add_object(name, py::handle(type));
  return type;
}

/// Raises `type(message)` with attributes set on the instance.
void raise(PyObject* type, const std::string& message, const py::dict& attributes = {}) {
  py::object e = py::handle(type)(message);
  for (auto item : attributes) {
    py::setattr(e, item.first, item.second);
  }
  PyErr_SetObject(type, e.ptr());
}

} // namespace

void bind_errors(py::module_& m) {
  // Created once per interpreter and kept for the translator; module objects keep them alive.
  static PyObject* error = nullptr;
  static PyObject* input_error = nullptr;
  static PyObject* format_error = nullptr;
  static PyObject* io_error = nullptr;
  static PyObject* exists_error = nullptr;
  static PyObject* display_error = nullptr;
  static PyObject* solver_error = nullptr;
  static PyObject* topology_error = nullptr;

  error = new_exception(m, "Error", py::make_tuple(py::handle(PyExc_Exception)),
                        "Base class of the errors Artimate's library raises.");
  const py::handle base(error);
  input_error = new_exception(
      m, "InputError", py::make_tuple(base, py::handle(PyExc_ValueError)),
      "A value violates a documented precondition (C++ artimate::InputError).");
  format_error = new_exception(
      m, "FormatError", py::make_tuple(base, py::handle(PyExc_ValueError)),
      "A file's content does not follow its format. Attributes: file (str), line (int or "
      "None), byte_offset (int or None), detail (the message without the place).");
  io_error = new_exception(m, "IoError", py::make_tuple(base, py::handle(PyExc_OSError)),
                           "Reading or writing a file failed (C++ artimate::IoError).");
  exists_error = new_exception(
      m, "OutputExistsError",
      py::make_tuple(py::handle(io_error), py::handle(PyExc_FileExistsError)),
      "An output exists and replace=True was not given. Attribute: path.");
  display_error = new_exception(m, "DisplayError", py::make_tuple(py::handle(io_error)),
                                "No X display to render on (run under `xvfb-run -a`).");
  solver_error = new_exception(m, "SolverError",
                               py::make_tuple(base, py::handle(PyExc_RuntimeError)),
                               "A numerical solver failed (C++ artimate::SolverError).");
  topology_error = new_exception(
      m, "TopologyError", py::make_tuple(base, py::handle(PyExc_RuntimeError)),
      "A mesh or graph lacks the required topology (C++ artimate::TopologyError).");

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) {
        std::rethrow_exception(p);
      }
    } catch (const OutputExistsError& e) {
      py::dict a;
      a["path"] = e.path().string();
      raise(exists_error, e.path().string() + ": already exists (pass replace=True to replace it)", a);
    } catch (const DisplayError& e) {
      raise(display_error, e.what());
    } catch (const FormatError& e) {
      py::dict a;
      a["file"] = e.file().string();
      a["line"] = e.line() ? py::object(py::int_(*e.line())) : py::none();
      a["byte_offset"] = e.byte_offset() ? py::object(py::int_(*e.byte_offset())) : py::none();
      a["detail"] = e.detail();
      raise(format_error, e.what(), a);
    } catch (const IoError& e) {
      raise(io_error, e.what());
    } catch (const InputError& e) {
      raise(input_error, e.what());
    } catch (const SolverError& e) {
      raise(solver_error, e.what());
    } catch (const TopologyError& e) {
      raise(topology_error, e.what());
    }
  });
}

} // namespace artimate::python
