// Bindings of cpp/fabricdrape/lab/twisting.hpp.
#include "fabricdrape/lab/twisting.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_lab_twisting(py::module_& m) {
  py::class_<TwistingOptions>(m, "TwistingOptions", "Options of the twisting test (SI).")
      .def(py::init<>())
      .def_readwrite("size_m", &TwistingOptions::size_m, "side of the square patch, m")
      .def_readwrite("n", &TwistingOptions::n, "nodes per side (odd)")
      .def_readwrite("twist", &TwistingOptions::twist, "twist aimed at, rad");
  py::class_<TwistingResult>(m, "TwistingResult", "Result of the twisting test.")
      .def_readonly("Hs_Nm", &TwistingResult::Hs_Nm, "twisting modulus, N*m")
      .def_readonly("corner_force_N", &TwistingResult::corner_force_N, "corner force, N")
      .def_readonly("twist_1_m", &TwistingResult::twist_1_m, "d2w/dxdy, 1/m")
      .def_readonly("newton_iterations", &TwistingResult::newton_iterations)
      .def_readonly("residual", &TwistingResult::residual);
  m.def("twisting_test", &twisting_test, py::arg("fabric"),
        py::arg("options") = TwistingOptions{}, "Virtual twisting test (twisting.hpp).");
}
