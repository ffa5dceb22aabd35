// Bindings of cpp/fabricdrape/contact/obstacle_shape.hpp.
#include "fabricdrape/contact/obstacle_shape.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_obstacle_shape(py::module_& m) {
  py::class_<Sphere>(m, "Sphere", "Sphere of radius_m about its frame origin.")
      .def(py::init([](double r) { return Sphere{r}; }), py::arg("radius_m"))
      .def_readonly("radius_m", &Sphere::radius_m);
  py::class_<Plane>(m, "Plane", "Half-space y <= 0 of its frame (a floor).")
      .def(py::init<>());
  py::class_<Capsule>(m, "Capsule", "Capsule along the local y axis.")
      .def(py::init([](double r, double h) { return Capsule{r, h}; }), py::arg("radius_m"),
           py::arg("half_length_m"))
      .def_readonly("radius_m", &Capsule::radius_m)
      .def_readonly("half_length_m", &Capsule::half_length_m);
  py::class_<Box>(m, "Box", "Box with half extents (m) along its frame axes.")
      .def(py::init([](const Eigen::Vector3d& e) { return Box{e}; }), py::arg("half_extents_m"))
      .def_readonly("half_extents_m", &Box::half_extents_m);
  py::class_<Cylinder>(m, "Cylinder", "Cylinder with a sharp rim, axis local y (table top).")
      .def(py::init([](double r, double h) { return Cylinder{r, h}; }), py::arg("radius_m"),
           py::arg("half_height_m"))
      .def_readonly("radius_m", &Cylinder::radius_m)
      .def_readonly("half_height_m", &Cylinder::half_height_m);
  py::class_<MeshShape>(m, "MeshShape",
                        "Triangle-mesh body (shape frame, m): signed distance of a closed, oriented\n"
                        "mesh, or for any other mesh a thin shell: unsigned distance - band_m.\n"
                        "Inside-out closed meshes are flipped (warnings) unless flip_inside_out=False.")
      .def(py::init([](const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, double band_m,
                       bool flip) { return MeshShape(V, F, MeshShapeOptions{band_m, flip}); }),
           py::arg("V"), py::arg("F"), py::arg("band_m") = kDefaultShellBand_m,
           py::arg("flip_inside_out") = true, py::call_guard<py::gil_scoped_release>(),
           "V: #V x 3, m; F: #F x 3. Raises InvalidInput for bad meshes or band_m <= 0.")
      .def_property_readonly("solid", &MeshShape::solid, "True: signed distance; False: shell")
      .def_property_readonly("band_m", &MeshShape::band_m, "shell half thickness, m (0 if solid)")
      .def_property_readonly("flipped", &MeshShape::flipped, "faces were re-wound (inside-out)")
      .def_property_readonly("warnings", &MeshShape::warnings, "notes on the mesh")
      .def_property_readonly("check", &MeshShape::check, "MeshCheck of the mesh in use")
      .def_property_readonly("tree", &MeshShape::tree, "the TriangleMeshTree (V, F in use)")
      .def("distance_m", &MeshShape::distance_m, py::arg("p_S"), "phi at p_S (shape frame), m");
  py::class_<Pose>(m, "Pose", "Rigid placement p_W = R_WS p_S + p_WS.")
      .def(py::init([](const Eigen::Matrix3d& R, const Eigen::Vector3d& p) { return Pose{R, p}; }),
           py::arg("R_WS") = Eigen::Matrix3d::Identity(), py::arg("p_WS") = Eigen::Vector3d::Zero())
      .def_readonly("R_WS", &Pose::R_WS)
      .def_readonly("p_WS", &Pose::p_WS);
  py::class_<PosedObstacle>(m, "PosedObstacle", "A shape at a pose with a rigid velocity.")
      .def(py::init<ShapeGeometry, Pose, Eigen::Vector3d, Eigen::Vector3d>(), py::arg("shape"),
           py::arg("pose"), py::arg("linear_velocity_m_s") = Eigen::Vector3d::Zero(),
           py::arg("angular_velocity_rad_s") = Eigen::Vector3d::Zero())
      .def("distance_m", &PosedObstacle::distance_m, py::arg("p_W"), "signed distance, m")
      .def_property_readonly("pose", &PosedObstacle::pose, "the shape frame in the world")
      .def_property_readonly("linear_velocity_m_s", &PosedObstacle::linear_velocity_m_s,
                             "world velocity of the shape origin, m/s")
      .def_property_readonly("angular_velocity_rad_s", &PosedObstacle::angular_velocity_rad_s,
                             "world angular velocity, rad/s");
}
