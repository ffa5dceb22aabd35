// Closest point on one triangle to a point, with the feature (face, edge, vertex) it lies
// on. Used by TriangleMeshTree to refine the triangle an AABB query found, so that the sign
// of the distance can be taken from the pseudo-normal of the right feature.
#pragma once

#include <Eigen/Core>

namespace fabricdrape {

/// The part of a triangle (or mesh) a closest point lies on.
enum class MeshFeature { kFace = 0, kEdge = 1, kVertex = 2 };

/// Result of closest_point_on_triangle.
struct PointTriangleClosest {
  Eigen::Vector3d point;        ///< closest point, same units as the input
  Eigen::Vector3d barycentric;  ///< weights of (a, b, c); sum 1, all >= 0
  MeshFeature feature;          ///< region of the triangle that holds the point
  /// kVertex: the corner 0..2 (a, b, c); kEdge: the corner opposite the edge (0: bc,
  /// 1: ca, 2: ab); kFace: 0.
  int local_index;
};

/// Closest point of triangle (a, b, c) to p by Voronoi regions (Ericson, "Real-Time Collision
/// Detection", 2005, sec. 5.1.5, ClosestPtPointTriangle). Degenerate triangles (coincident
/// or collinear corners) fall back to the closest of the three edges, so the result is
/// always finite for finite input.
PointTriangleClosest closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                               const Eigen::Vector3d& b,
                                               const Eigen::Vector3d& c);

}  // namespace fabricdrape
