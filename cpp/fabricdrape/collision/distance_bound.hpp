// Cheap lower bounds on the distance between two cloth primitives (a point and a triangle,
// or two edges), for skipping pairs that are clearly far apart before the exact distance of
// primitive_distance.hpp (type classification and all).
//
// The tests, cheapest first, each a lower bound on the distance:
//  - the gap between the primitives' axis-aligned boxes along the axis where it is largest
//    (it rejects a flat sheet's in-plane neighbours, whose boxes, e.g. a diagonal
//    triangle's covering a whole grid cell, overlap a node's);
//  - the gap between their bounding spheres: |p - c| - R for a point and a triangle (c the
//    centroid, R its farthest corner), |m_a - m_b| minus the half lengths for two edges (m
//    the midpoints);
//  - for a point and a triangle, the point's distance from the triangle's plane (not for a
//    degenerate triangle).
// Used by the self-contact barrier's narrow phase (a pair beyond its reach contributes
// nothing) and by the additive CCD (a pair too far apart for the step's motion is safe).
#pragma once

#include <Eigen/Core>

namespace fabricdrape {

/// A lower bound (m) on the distance between point p and triangle (a, b, c): the tests of
/// the header comment in order, returning the first bound above `enough` (m), else the
/// largest. -infinity if an input is not finite (nothing is then skipped on its strength).
double point_triangle_distance_bound(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                     double enough);

/// The same for edges (a0, a1) and (b0, b1).
double edge_edge_distance_bound(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                const Eigen::Vector3d& b0, const Eigen::Vector3d& b1,
                                double enough);

}  // namespace fabricdrape
