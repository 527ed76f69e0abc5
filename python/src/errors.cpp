// keelson's failures as Python exceptions (DESIGN.md, "Command line and file contracts"):
//   keelson.Error           base of both, with `exit_code` (the command's code for the same
//   failure) keelson.InputError      (Error, ValueError): bad input, exit code 2; `file`, `line`,
//   `field`
//                           where the library located it in a file (None otherwise)
//   keelson.NumericalError  (Error, ArithmeticError): a well-posed request the numerics could not
//                           satisfy (no trim, no stabilising Riccati solution), exit code 1
// Other C++ exceptions keep pybind11's mapping (std::bad_alloc: MemoryError, others:
// RuntimeError).
#include <string>

#include "bindings.hpp"
#include "keelson/common/error.hpp"
#include "keelson/modeling/yaml_reader.hpp"

namespace py = pybind11;

namespace keelson::python {
namespace {

// Classes created once and kept for the life of the process (a static py::object would be
// released after the interpreter is finalised).
PyObject* g_input_error = nullptr;
PyObject* g_numerical_error = nullptr;

PyObject* new_class(py::module_& m, const char* name, py::tuple bases, const char* doc,
                    int exit_code) {
  const std::string qualified = std::string("keelson.") + name;
  PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (cls == nullptr) throw py::error_already_set();
  py::handle h(cls);
  h.attr("exit_code") = exit_code;
  m.add_object(name, h);  // takes a reference of its own; `cls`, ours, is never released
  return cls;
}

// Raises `cls(message)` with the attributes file, line, field (None where absent).
void raise(PyObject* cls, const char* message, const modeling::YamlError* place) {
  py::object e = py::reinterpret_borrow<py::object>(cls)(message);
  e.attr("file") = place ? py::object(py::str(place->origin())) : py::none();
  e.attr("line") = place && place->line() > 0 ? py::object(py::int_(place->line())) : py::none();
  e.attr("field") =
      place && !place->field().empty() ? py::object(py::str(place->field())) : py::none();
  PyErr_SetObject(cls, e.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  PyObject* base = new_class(m, "Error", py::make_tuple(py::handle(PyExc_Exception)),
                             "Base of keelson's exceptions; `exit_code` is the keelson command's "
                             "exit code for the same failure.",
                             1);
  g_input_error = new_class(
      m, "InputError", py::make_tuple(py::handle(base), py::handle(PyExc_ValueError)),
      "Bad input (a malformed file, an unknown name, an out-of-range value, an ill-posed "
      "problem): the message names the cause and the fix. `file`, `line` (1-based) and `field` "
      "(a dotted path such as 'mass.m') locate it in an input file where the library knows them, "
      "None otherwise. Exit code 2 in the command.",
      kExitBadInput);
  g_numerical_error = new_class(
      m, "NumericalError", py::make_tuple(py::handle(base), py::handle(PyExc_ArithmeticError)),
      "A well-posed request the numerics could not satisfy (no trim at the operating point, no "
      "stabilising Riccati solution, a solver that did not converge). Exit code 1 in the command.",
      kExitNumerical);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const modeling::YamlError& e) {
      raise(g_input_error, e.what(), &e);
    } catch (const InputError& e) {
      raise(g_input_error, e.what(), nullptr);
    } catch (const NumericalError& e) {
      raise(g_numerical_error, e.what(), nullptr);
    }
  });
}

}  // namespace keelson::python
