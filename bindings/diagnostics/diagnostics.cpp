// Bindings of the dependency self-checks (cpp/fabricdrape/diagnostics/).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"
#include "fabricdrape/diagnostics/cvode_check.hpp"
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
  py::class_<OscillatorCheck>(m, "OscillatorCheck")
      .def_readonly("x_m", &OscillatorCheck::x_m)
      .def_readonly("expected_x_m", &OscillatorCheck::expected_x_m)
      .def_readonly("max_abs_error_m", &OscillatorCheck::max_abs_error_m)
      .def_readonly("stats", &OscillatorCheck::stats)
      .def_readonly("sundials_version", &OscillatorCheck::sundials_version);
  m.def("check_cvode_oscillator", &check_cvode_oscillator, py::arg("omega_rad_s"),
        py::arg("t_end_s"), py::arg("rtol") = 1e-8,
        "Harmonic oscillator by CVODE against x0 cos(omega t).");
  m.def("sundials_version", &sundials_version, "Version of the linked SUNDIALS.");
}
