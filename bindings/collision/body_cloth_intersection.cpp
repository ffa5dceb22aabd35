// Python bindings of collision/body_cloth_intersection (no logic here).
#include "fabricdrape/collision/body_cloth_intersection.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_body_cloth_intersection(py::module_& m) {
  m.def("body_cloth_intersections", &body_cloth_intersections, py::arg("body_V"),
        py::arg("body_F"), py::arg("cloth_V"), py::arg("cloth_F"),
        "Intersecting (body triangle, cloth triangle) pairs of a body mesh and the cloth, both "
        "#V x 3 in m in one frame (CGAL exact predicates; touching counts).");
}
