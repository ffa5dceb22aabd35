// Bindings of cpp/fabricdrape/collision/triangle_mesh_tree.hpp.
#include "fabricdrape/collision/triangle_mesh_tree.hpp"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "defines.hpp"

namespace py = pybind11;
using namespace fabricdrape;

void define_triangle_mesh_tree(py::module_& m) {
  py::enum_<MeshFeature>(m, "MeshFeature", "Face, edge or vertex holding a closest point.")
      .value("FACE", MeshFeature::kFace)
      .value("EDGE", MeshFeature::kEdge)
      .value("VERTEX", MeshFeature::kVertex);

  py::class_<ClosestPoint>(m, "ClosestPoint", "Closest point of a mesh to a query point.")
      .def_readonly("point", &ClosestPoint::point, "closest point, m")
      .def_readonly("triangle", &ClosestPoint::triangle)
      .def_readonly("barycentric", &ClosestPoint::barycentric, "weights of F[triangle]")
      .def_readonly("distance", &ClosestPoint::distance, "m, >= 0")
      .def_readonly("feature", &ClosestPoint::feature)
      .def_readonly("feature_index", &ClosestPoint::feature_index,
                    "triangle, edge (into edges) or vertex index");

  py::class_<SignedDistance>(m, "SignedDistance", "Signed distance, negative inside.")
      .def_readonly("distance", &SignedDistance::distance, "m, < 0 inside")
      .def_readonly("normal", &SignedDistance::normal, "unit outward normal (gradient)")
      .def_readonly("closest", &SignedDistance::closest);

  py::class_<SegmentHit>(m, "SegmentHit", "First contact of a segment with a mesh.")
      .def_readonly("t", &SegmentHit::t, "parameter in [0, 1] along a -> b")
      .def_readonly("triangle", &SegmentHit::triangle)
      .def_readonly("point", &SegmentHit::point, "m");

  py::class_<ClosestPointBatch>(m, "ClosestPointBatch", "Closest points of #P query points.")
      .def_readonly("point", &ClosestPointBatch::point, "#P x 3, m")
      .def_readonly("triangle", &ClosestPointBatch::triangle, "#P")
      .def_readonly("barycentric", &ClosestPointBatch::barycentric, "#P x 3")
      .def_readonly("distance", &ClosestPointBatch::distance, "#P, m");

  py::class_<SignedDistanceBatch>(m, "SignedDistanceBatch", "Signed distances of #P points.")
      .def_readonly("distance", &SignedDistanceBatch::distance, "#P, m, < 0 inside")
      .def_readonly("normal", &SignedDistanceBatch::normal, "#P x 3 unit outward normals")
      .def_readonly("point", &SignedDistanceBatch::point, "#P x 3 closest points, m")
      .def_readonly("triangle", &SignedDistanceBatch::triangle, "#P");

  py::class_<TriangleMeshTree>(m, "TriangleMeshTree",
                               "Immutable AABB tree (CGAL) over a triangle mesh; thread-safe.")
      .def(py::init<Eigen::MatrixX3d, Eigen::MatrixX3i>(), py::arg("V"), py::arg("F"),
           "V: #V x 3, m; F: #F x 3. Raises InvalidInput for empty/NaN/out-of-range input.")
      .def_property_readonly("V", &TriangleMeshTree::V, "#V x 3, m")
      .def_property_readonly("F", &TriangleMeshTree::F, "#F x 3")
      .def_property_readonly("edges", &TriangleMeshTree::edges, "#E x 2")
      .def("closest_point", &TriangleMeshTree::closest_point, py::arg("p"),
           py::call_guard<py::gil_scoped_release>(), "Closest point of the mesh to p (m).")
      .def("signed_distance", &TriangleMeshTree::signed_distance, py::arg("p"),
           py::call_guard<py::gil_scoped_release>(),
           "Signed distance (pseudo-normal sign; needs a closed, oriented mesh).")
      .def("segment_intersects", &TriangleMeshTree::segment_intersects, py::arg("a"),
           py::arg("b"), py::call_guard<py::gil_scoped_release>(),
           "True if segment [a, b] touches the mesh.")
      .def("first_hit", &TriangleMeshTree::first_hit, py::arg("a"), py::arg("b"),
           py::call_guard<py::gil_scoped_release>(),
           "First contact of segment [a, b] (smallest t), or None.")
      .def("closest_points", &TriangleMeshTree::closest_points, py::arg("P"),
           py::call_guard<py::gil_scoped_release>(), "Batch closest points of P (#P x 3, m).")
      .def("signed_distances", &TriangleMeshTree::signed_distances, py::arg("P"),
           py::call_guard<py::gil_scoped_release>(), "Batch signed distances of P (#P x 3, m).");
}
