// Bindings of cpp/fabricdrape/lab/tensile.hpp (radians, as in C++; fabricdrape.lab takes degrees).
#include "fabricdrape/lab/tensile.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_lab_tensile(py::module_& m) {
  py::class_<TensileOptions>(m, "TensileOptions", "Options of the virtual tensile test (SI).")
      .def(py::init<>())
      .def_readwrite("length_m", &TensileOptions::length_m, "strip length, m")
      .def_readwrite("width_m", &TensileOptions::width_m, "strip width, m")
      .def_readwrite("nx", &TensileOptions::nx, "nodes along the length")
      .def_readwrite("ny", &TensileOptions::ny, "nodes across")
      .def_readwrite("strain", &TensileOptions::strain, "engineering strain amplitude");
  py::class_<TensileResult>(m, "TensileResult", "Result of the virtual tensile test.")
      .def_readonly("D_N_per_m", &TensileResult::D_N_per_m, "strip tensile modulus, N/m")
      .def_readonly("nu", &TensileResult::nu, "strip Poisson ratio")
      .def_readonly("shear_coupling", &TensileResult::shear_coupling,
                    "lateral slide of the pulled end per unit strain")
      .def_readonly("newton_iterations", &TensileResult::newton_iterations)
      .def_readonly("residual", &TensileResult::residual);
  m.def("tensile_test", &tensile_test, py::arg("fabric"), py::arg("grain_angle_rad"),
        py::arg("options") = TensileOptions{}, "Virtual strip tensile test (see tensile.hpp).");
}
