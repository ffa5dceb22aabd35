// Bindings of cpp/fabricdrape/sim/articulated_body.hpp and joint_motion.hpp.
#include "fabricdrape/sim/articulated_body.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_articulated_body(py::module_& m) {
  py::class_<JointKeyframe>(m, "JointKeyframe",
                            "Gimbal angles (rad, body-fixed X-Y-Z) of a joint reached at t_s (s).")
      .def(py::init([](double t, const Eigen::Vector3d& a) { return JointKeyframe{t, a}; }),
           py::arg("t_s"), py::arg("angles_rad"))
      .def_readwrite("t_s", &JointKeyframe::t_s)
      .def_readwrite("angles_rad", &JointKeyframe::angles_rad);
  py::class_<JointMotionTable>(m, "JointMotionTable",
                               "Smoothstep-blended keyframe table (C1; held before/after).")
      .def(py::init<std::vector<JointKeyframe>, const std::string&>(), py::arg("keyframes"),
           py::arg("context") = "motion")
      .def("angles_rad", &JointMotionTable::angles_rad, py::arg("t_s"))
      .def("rates_rad_s", &JointMotionTable::rates_rad_s, py::arg("t_s"))
      .def_property_readonly("moving", &JointMotionTable::moving);
  py::class_<ArticulatedSegment>(m, "ArticulatedSegment",
                                 "Rigid segment: joint centre joint_m (reference frame R, m) = frame\n"
                                 "origin; shape in the segment frame at X_SG; motion: keyframes.")
      .def(py::init([](std::string name, std::string parent, const Eigen::Vector3d& joint,
                       ShapeGeometry shape, Pose X_SG, std::vector<JointKeyframe> motion) {
             return ArticulatedSegment{std::move(name), std::move(parent), joint, std::move(shape),
                                       X_SG, std::move(motion)};
           }),
           py::arg("name"), py::arg("parent"), py::arg("joint_m"), py::arg("shape"),
           py::arg("X_SG") = Pose{}, py::arg("motion") = std::vector<JointKeyframe>{})
      .def_readwrite("name", &ArticulatedSegment::name)
      .def_readwrite("parent", &ArticulatedSegment::parent)
      .def_readwrite("joint_m", &ArticulatedSegment::joint_m)
      .def_readwrite("shape", &ArticulatedSegment::shape)
      .def_readwrite("X_SG", &ArticulatedSegment::X_SG)
      .def_readwrite("motion", &ArticulatedSegment::motion);
  py::class_<ArticulatedBodySpec>(m, "ArticulatedBodySpec",
                                  "Segments (parents first) and the pose X_WR of the reference frame.")
      .def(py::init([](std::string name, Pose X_WR, std::vector<ArticulatedSegment> segs) {
             return ArticulatedBodySpec{std::move(name), X_WR, std::move(segs)};
           }),
           py::arg("name"), py::arg("X_WR"), py::arg("segments"))
      .def_readwrite("name", &ArticulatedBodySpec::name)
      .def_readwrite("X_WR", &ArticulatedBodySpec::X_WR)
      .def_readwrite("segments", &ArticulatedBodySpec::segments);
  py::class_<ArticulatedBody>(m, "ArticulatedBody", "What add_articulated_body added.")
      .def_readonly("segment_names", &ArticulatedBody::segment_names)
      .def_readonly("obstacle_indices", &ArticulatedBody::obstacle_indices,
                    "index into Scene obstacles / Drape.obstacles(), per segment");
  m.def("check_articulated_body", &check_articulated_body, py::arg("spec"),
        "Every violation of the spec (empty when valid).");
  m.def("add_articulated_body", &add_articulated_body, py::arg("scene"), py::arg("spec"),
        "Adds the segments to the Scene (Weld root, prescribed Gimbal joints). Raises\n"
        "InvalidInputError listing every violation.");
  m.def("articulated_shape_poses", &articulated_shape_poses, py::arg("scene"), py::arg("body"),
        py::arg("t_s"),
        "World poses of the segment shapes at t_s from the Simbody state (finalises the scene).");
}
