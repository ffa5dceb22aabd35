// Python bindings of collision/self_intersection (no logic here).
#include "fabricdrape/collision/self_intersection.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_self_intersection(py::module_& m) {
  m.def("self_intersecting_triangle_pairs", &self_intersecting_triangle_pairs, py::arg("V"),
        py::arg("F"),
        "Intersecting triangle pairs (f, g), f < g, of F (#F x 3) over V (#V x 3, m); pairs "
        "sharing an edge are excluded, pairs sharing a node count when they cross beyond it "
        "(CGAL exact predicates).");
  m.def("count_self_intersections",
        py::overload_cast<const Eigen::MatrixX3d&, const Eigen::MatrixX3i&>(
            &count_self_intersections),
        py::arg("V"), py::arg("F"),
        "Number of intersecting triangle pairs (see self_intersecting_triangle_pairs).");
}
