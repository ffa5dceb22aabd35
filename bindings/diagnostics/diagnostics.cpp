// Bindings of the dependency self-checks (cpp/fabricdrape/diagnostics/).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"
#include "fabricdrape/diagnostics/simbody_check.hpp"
#include "fabricdrape/integrate/sundials_info.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_diagnostics(py::module_& m) {
  py::class_<PendulumCheck>(m, "PendulumCheck")
      .def_readonly("angular_acceleration_rad_s2", &PendulumCheck::angular_acceleration_rad_s2)
      .def_readonly("expected_rad_s2", &PendulumCheck::expected_rad_s2)
      .def_readonly("simbody_version", &PendulumCheck::simbody_version);
  m.def("check_simbody_pendulum", &check_simbody_pendulum, py::arg("length_m"),
        py::arg("angle_rad"), py::arg("mass_kg") = 1.0,
        "Simbody pendulum realized to Acceleration; compare with -g/L sin(angle).");
  m.def("sundials_version", &sundials_version, "Version of the linked SUNDIALS.");
}
