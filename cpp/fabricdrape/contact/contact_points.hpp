// The points of an obstacle that are held off the cloth's triangles by the body-vertex
// barrier (body_vertex_contact.hpp), in the obstacle's own frame.
//
// Why. The obstacle barrier (contact_barrier.hpp) keeps the cloth's NODES out of the
// obstacle's signed distance, so a sharp feature narrower than a cloth triangle cuts through
// the triangle's interior between the nodes: a mannequin's shoulder under 6 cm edges, or the
// rim of a table top under a 3.8 cm tablecloth mesh (seen in Example 4's render: the rim
// showed through the cloth all around). IPC (Li et al. 2020, "Incremental Potential
// Contact", ACM TOG 39(4), sec. 4) closes that gap with point-triangle pairs. A triangle
// mesh contributes its vertices. An analytic shape's smooth surface needs nothing (its
// curvature radius exceeds the cloth's spacing in the examples: sphere, capsule, plane); its
// SHARP EDGES (the two rims of a Cylinder, the twelve edges of a Box) are sampled at most
// `spacing_m` apart, endpoints included (ClothModel uses a quarter of the cloth's smallest
// rest altitude). A cloth triangle lying over such an edge then has several samples under
// it, each held off it by the barrier.
//
// Samples are points, so a stretch of edge shorter than the spacing can still pass through
// the cloth where a cloth crease lies across the edge (the samples on either side are each
// under their own triangle). Measured on a round table (r = 0.3 m, 0.6 s; exact rim-chord
// against cloth-triangle intersections): 0 crossings with the samples against 24 without on
// 25 x 25 nodes (3.75 cm), 2 against 8 on 13 x 13 (7.5 cm). The chords between consecutive
// samples (and a mesh's edges) are therefore edges too (contact_features_S), held off the
// cloth's edges by body_edge_contact.hpp, Li et al. 2020's edge-edge pairs.
#pragma once

#include <Eigen/Core>

#include "fabricdrape/contact/obstacle_shape.hpp"

namespace fabricdrape {

/// The points of a shape held off the cloth's triangles and the edges between them held off
/// the cloth's edges (body_edge_contact.hpp), in the shape frame.
struct ContactFeatures {
  Eigen::Matrix<double, Eigen::Dynamic, 3> points;  ///< P x 3, m
  /// Q x 2 row indices into points: a MeshShape's edges (TriangleMeshTree::edges()), the
  /// chords between consecutive samples of a rim or a box edge.
  Eigen::MatrixX2i edges;
};

/// contact_points_S and the edges between them: for a Cylinder each rim is a closed polygon
/// of its samples; for a Box the 8 corners come first (row 4 bx + 2 by + bz has the signs
/// (-1)^(1 - b) of (x, y, z)), then each edge's interior samples, chained corner to corner.
ContactFeatures contact_features_S(const ShapeGeometry& geometry, double spacing_m);

/// Points (P x 3, m, shape frame) of `geometry` for the body-vertex barrier: a MeshShape's
/// vertices; samples of a Cylinder's two rims and of a Box's 12 edges, spaced at most
/// `spacing_m` (> 0, else InvalidInput naming it) apart; none (0 x 3) for a Sphere, Plane
/// or Capsule (no sharp edge).
Eigen::Matrix<double, Eigen::Dynamic, 3> contact_points_S(const ShapeGeometry& geometry,
                                                          double spacing_m);

/// Points given in a shape's frame (P x 3, m), in the world at `pose`: p_W = R_WS p_S + p_WS.
inline Eigen::Matrix<double, Eigen::Dynamic, 3> to_world(
    const Eigen::Matrix<double, Eigen::Dynamic, 3>& p_S, const Pose& pose) {
  return (p_S * pose.R_WS.transpose()).rowwise() + pose.p_WS.transpose();
}

}  // namespace fabricdrape
