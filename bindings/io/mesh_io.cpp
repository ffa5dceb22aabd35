// Bindings of cpp/fabricdrape/io/{triangle_mesh,mesh_io,mesh_check}.hpp.
#include "fabricdrape/io/mesh_io.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"
#include "fabricdrape/io/mesh_check.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_mesh_io(py::module_& m) {
  py::class_<TriangleMesh>(m, "TriangleMesh", "A triangle mesh merged from a file's meshes.")
      .def(py::init<>())
      .def_readwrite("V", &TriangleMesh::V, "#V x 3 vertex positions (m or file units)")
      .def_readwrite("F", &TriangleMesh::F, "#F x 3 vertex indices")
      .def_readwrite("mesh_names", &TriangleMesh::mesh_names, "names of the merged meshes")
      .def_readwrite("face_mesh", &TriangleMesh::face_mesh, "#F index into mesh_names");

  m.def(
      "read_mesh",
      [](const std::string& path, const std::vector<std::string>& mesh_names, bool keep_order) {
        return read_mesh(path, ReadOptions{mesh_names, keep_order});
      },
      py::arg("path"), py::arg("mesh_names") = std::vector<std::string>{},
      py::arg("keep_order") = false,
      "Read all triangles of a mesh file (assimp), node transforms applied, in file units.\n"
      "mesh_names: keep only these meshes/nodes. keep_order: keep the file's vertex order\n"
      "(exact for PLY; OBJ/STL give first-use order). Raises InvalidInput naming the file.");

  m.def(
      "write_mesh",
      [](const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
         const Eigen::MatrixX3d& normals, const Eigen::VectorXd& scalar,
         const std::string& scalar_name, const Eigen::MatrixX3d& colors, bool binary) {
        write_mesh(path, V, F, WriteOptions{normals, scalar, scalar_name, colors, binary});
      },
      py::arg("path"), py::arg("V"), py::arg("F"), py::arg("normals") = Eigen::MatrixX3d(),
      py::arg("scalar") = Eigen::VectorXd(), py::arg("scalar_name") = "quality",
      py::arg("colors") = Eigen::MatrixX3d(), py::arg("binary") = true,
      "Write V (#V x 3), F (#F x 3) as .obj/.ply/.stl/.glb (by extension), vertex order kept.\n"
      "Optional #V x 3 normals, #V scalar (PLY only), #V x 3 colors in [0, 1].");

  py::class_<MeshCheck>(m, "MeshCheck", "Topology and orientation counts of a triangle mesh.")
      .def_readonly("num_vertices", &MeshCheck::num_vertices)
      .def_readonly("num_faces", &MeshCheck::num_faces)
      .def_readonly("num_edges", &MeshCheck::num_edges)
      .def_readonly("boundary_edges", &MeshCheck::boundary_edges, "edges with one face")
      .def_readonly("non_manifold_edges", &MeshCheck::non_manifold_edges, "edges with >= 3 faces")
      .def_readonly("inconsistent_edges", &MeshCheck::inconsistent_edges,
                    "2-face edges traversed in the same direction by both")
      .def_readonly("degenerate_faces", &MeshCheck::degenerate_faces, "zero-area faces")
      .def_readonly("unreferenced_vertices", &MeshCheck::unreferenced_vertices)
      .def_readonly("connected_components", &MeshCheck::connected_components)
      .def_readonly("watertight", &MeshCheck::watertight)
      .def_readonly("closed_and_oriented", &MeshCheck::closed_and_oriented)
      .def_readonly("area", &MeshCheck::area, "(units of V)^2")
      .def_readonly("signed_volume", &MeshCheck::signed_volume, "(units of V)^3, > 0 outward");

  m.def("check_mesh", &check_mesh, py::arg("V"), py::arg("F"),
        "Topology/orientation diagnostics of V (#V x 3), F (#F x 3).");
}
