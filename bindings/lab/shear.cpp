// Bindings of cpp/fabricdrape/lab/shear.hpp.
#include "fabricdrape/lab/shear.hpp"

#include <pybind11/pybind11.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_lab_shear(py::module_& m) {
  py::class_<ShearOptions>(m, "ShearOptions", "Options of the virtual shear test (SI).")
      .def(py::init<>())
      .def_readwrite("size_m", &ShearOptions::size_m, "side of the square patch, m")
      .def_readwrite("n", &ShearOptions::n, "nodes per side")
      .def_readwrite("gamma", &ShearOptions::gamma, "shear angle amplitude, rad");
  py::class_<ShearResult>(m, "ShearResult", "Result of the virtual shear test.")
      .def_readonly("Ds_N_per_m", &ShearResult::Ds_N_per_m, "shear modulus from energy, N/m")
      .def_readonly("Ds_reaction_N_per_m", &ShearResult::Ds_reaction_N_per_m,
                    "shear modulus from the grip reaction, N/m")
      .def_readonly("newton_iterations", &ShearResult::newton_iterations)
      .def_readonly("residual", &ShearResult::residual);
  m.def("shear_test", &shear_test, py::arg("fabric"), py::arg("options") = ShearOptions{},
        "Virtual simple-shear test (see shear.hpp).");
}
