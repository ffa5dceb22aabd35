// Bindings of cpp/fabricdrape/lab/bending.hpp (radians).
#include "fabricdrape/lab/bending.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_lab_bending(py::module_& m) {
  py::class_<BendingTestOptions>(m, "BendingTestOptions", "Options of the pure-bending test.")
      .def(py::init<>())
      .def_readwrite("length_m", &BendingTestOptions::length_m, "strip length, m")
      .def_readwrite("width_m", &BendingTestOptions::width_m, "strip width, m")
      .def_readwrite("nx", &BendingTestOptions::nx, "nodes along the length")
      .def_readwrite("ny", &BendingTestOptions::ny, "nodes across")
      .def_readwrite("rotation", &BendingTestOptions::rotation, "end rotation aimed at, rad");
  py::class_<BendingTestResult>(m, "BendingTestResult", "Result of the pure-bending test.")
      .def_readonly("H_Nm", &BendingTestResult::H_Nm, "strip bending modulus, N*m")
      .def_readonly("moment_N", &BendingTestResult::moment_N, "end moment per width, N*m/m")
      .def_readonly("curvature_1_m", &BendingTestResult::curvature_1_m, "axial curvature, 1/m")
      .def_readonly("lateral_curvature_1_m", &BendingTestResult::lateral_curvature_1_m,
                    "curvature across, 1/m")
      .def_readonly("twist_1_m", &BendingTestResult::twist_1_m, "d2w/dxdy, 1/m")
      .def_readonly("newton_iterations", &BendingTestResult::newton_iterations)
      .def_readonly("residual", &BendingTestResult::residual);
  m.def("bending_test", &bending_test, py::arg("fabric"), py::arg("grain_angle_rad"),
        py::arg("options") = BendingTestOptions{}, "Virtual pure-bending test (bending.hpp).");
}
