// Bindings of cpp/fabricdrape/lab/bending_length.hpp (radians).
#include "fabricdrape/lab/bending_length.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_lab_bending_length(py::module_& m) {
  py::class_<BendingLengthResult>(m, "BendingLengthResult", "Result of the ASTM D1388 test.")
      .def_readonly("bending_length_m", &BendingLengthResult::bending_length_m, "m")
      .def_readonly("overhang_m", &BendingLengthResult::overhang_m, "m")
      .def_readonly("chord_angle_rad", &BendingLengthResult::chord_angle_rad, "rad")
      .def_readonly("cantilever_solves", &BendingLengthResult::cantilever_solves);
  m.def("bending_length_test", &bending_length_test, py::arg("fabric"),
        py::arg("grain_angle_rad"), py::arg("options") = CantileverOptions{},
        py::arg("angle_tol_rad") = 1e-5, "ASTM D1388 bending length (bending_length.hpp).");
}
