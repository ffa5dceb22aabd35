// Bindings of cpp/fabricdrape/lab/cantilever.hpp (radians).
#include "fabricdrape/lab/cantilever.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_lab_cantilever(py::module_& m) {
  py::class_<CantileverOptions>(m, "CantileverOptions", "Options of the cantilever (SI).")
      .def(py::init<>())
      .def_readwrite("width_m", &CantileverOptions::width_m, "strip width, m (0: overhang/5)")
      .def_readwrite("n_length", &CantileverOptions::n_length, "elements along the overhang")
      .def_readwrite("n_width", &CantileverOptions::n_width, "elements across")
      .def_readwrite("load_steps", &CantileverOptions::load_steps, "gravity increments (0: auto)")
      .def_readwrite("g_m_s2", &CantileverOptions::g_m_s2, "gravity, m/s^2");
  py::class_<CantileverResult>(m, "CantileverResult", "Result of the cantilever.")
      .def_readonly("tip_drop_m", &CantileverResult::tip_drop_m, "tip fall below the clamp, m")
      .def_readonly("tip_reach_m", &CantileverResult::tip_reach_m, "tip distance from clamp, m")
      .def_readonly("chord_angle_rad", &CantileverResult::chord_angle_rad, "clamp-tip line, rad")
      .def_readonly("newton_iterations", &CantileverResult::newton_iterations)
      .def_readonly("load_steps", &CantileverResult::load_steps)
      .def_readonly("residual", &CantileverResult::residual);
  m.def("cantilever_test", &cantilever_test, py::arg("fabric"), py::arg("overhang_m"),
        py::arg("grain_angle_rad"), py::arg("options") = CantileverOptions{},
        "Self-weight cantilever at rest (cantilever.hpp).");
}
