// C++ errors -> Python exceptions. InvalidInput becomes fabricdrape.InvalidInputError, a
// ValueError; SimulationError becomes fabricdrape.SimulationError, a RuntimeError.
#include "fabricdrape/common/error.hpp"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;

void define_error(py::module_& m) {
  py::register_exception<fabricdrape::InvalidInput>(m, "InvalidInputError", PyExc_ValueError);
  py::register_exception<fabricdrape::SimulationError>(m, "SimulationError", PyExc_RuntimeError);
  py::class_<fabricdrape::Violation>(m, "Violation", "One broken rule: field, value, rule.")
      .def_readonly("field", &fabricdrape::Violation::field)
      .def_readonly("value", &fabricdrape::Violation::value)
      .def_readonly("rule", &fabricdrape::Violation::rule)
      .def("message", &fabricdrape::Violation::message, "'field = value: rule'");
}
