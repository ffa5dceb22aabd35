// Bindings of cpp/fabricdrape/cloth/cloth_mesh.hpp.
#include "fabricdrape/cloth/cloth_mesh.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_cloth_mesh(py::module_& m) {
  py::class_<Panel>(m, "Panel", "A pattern piece and its grainline.")
      .def(py::init<std::string, double>(), py::arg("name"), py::arg("grain_angle_rad") = 0.0)
      .def_readonly("name", &Panel::name)
      .def_readonly("grain_angle_rad", &Panel::grain_angle_rad);

  py::class_<ClothMesh>(m, "ClothMesh", "Immutable cloth rest geometry and topology.")
      .def(py::init<int, Eigen::MatrixX3i, ClothMesh::Corners, std::vector<int>,
                    std::vector<Panel>, Eigen::MatrixX2d>(),
           py::arg("num_nodes"), py::arg("triangles"), py::arg("rest_material_m"),
           py::arg("triangle_panel"), py::arg("panels"),
           py::arg("pattern_uv_m") = Eigen::MatrixX2d())
      .def_property_readonly("num_nodes", &ClothMesh::num_nodes)
      .def_property_readonly("num_triangles", &ClothMesh::num_triangles)
      .def_property_readonly("num_edges", &ClothMesh::num_edges)
      .def_property_readonly("triangles", &ClothMesh::triangles, "#F x 3 node indices")
      .def_property_readonly("rest_material_m", &ClothMesh::rest_material_m,
                             "#F x 6 rest (warp, weft) corner coordinates, m")
      .def_property_readonly("triangle_panel", &ClothMesh::triangle_panel)
      .def_property_readonly("panels", &ClothMesh::panels)
      .def_property_readonly("pattern_uv_m", &ClothMesh::pattern_uv_m, "#V x 2, m")
      .def_property_readonly("rest_area_m2", &ClothMesh::rest_area_m2, "#F, m^2")
      .def_property_readonly("edges", &ClothMesh::edges, "#E x 2")
      .def("lumped_masses_kg", &ClothMesh::lumped_masses_kg, py::arg("rho_kg_m2_per_panel"));

  m.def("make_rectangle", &make_rectangle, py::arg("size_x_m"), py::arg("size_y_m"),
        py::arg("nx"), py::arg("ny"), py::arg("grain_angle_rad") = 0.0,
        py::arg("alternating_diagonals") = true,
        "Rectangular single-panel cloth (alternating diagonals unless told otherwise).");
  m.def("horizontal_sheet", &horizontal_sheet, py::arg("pattern_uv_m"), py::arg("height_m"),
        "#V x 3 positions of a horizontal sheet at height_m (+Y up), m.");
}
