// Squared distances between the primitives of two triangle-mesh pieces (point-triangle and
// edge-edge), with the distance-type classification of IPC and closed-form gradients and
// Hessians with respect to the four points. Used by the self-contact barrier and by CCD.
//
// Classification (Li et al. 2020, "Incremental Potential Contact", ACM TOG 39(4), sec. 4.2
// and supplement: "distance types"). The distance between two primitives is the distance
// between the two closest *features* (point, segment interior, triangle interior). On each
// region of configuration space where the pair of closest features is fixed, the squared
// distance is one smooth formula:
//   point-point   d2 = |u|^2,                        u = p - q
//   point-line    d2 = |u x e|^2 / |e|^2,            u = p - q0, e = q1 - q0
//   point-plane   d2 = (u . n)^2 / |n|^2,            u = p - t0, n = (t1 - t0) x (t2 - t0)
//   line-line     d2 = (u . n)^2 / |n|^2,            u = ea0 - eb0, n = (ea1 - ea0) x (eb1 - eb0)
// so a barrier of d2 is smooth inside each region and C1 across (the closest-point map is
// continuous). The type is found here by exact Voronoi-region tests (Ericson 2005, sec. 5.1.5
// for the triangle; for two segments, the line-line closest point if it lies inside both
// segments, else the nearest of the four point-segment distances, which is exact because the
// squared distance is a convex quadratic on the parameter square).
//
// Derivatives (derivation, checked by finite differences in test_primitive_distance.cpp).
// Each formula is written in difference vectors (u, e) or (u, e1, e2) and pulled back to the
// 12 coordinates by the constant +-I Jacobian of the differences.
//  * point-line, s = u.e, L = e.e:  grad_u = 2u - 2 s e/L,  grad_e = -2 s u/L + 2 s^2 e/L^2,
//    H_uu = 2I - 2 e e^T/L,  H_ue = -2 (e u^T + s I)/L + 4 s e e^T/L^2,
//    H_ee = -2 u u^T/L + 4 s (u e^T + e u^T)/L^2 + 2 s^2 I/L^2 - 8 s^2 e e^T/L^3
//    (from d2 = u.u - s^2/L, an identity of the value |u x e|^2/L that is evaluated because it
//    cannot round below zero).
//  * point-plane / line-line as f(u, n) = s^2/L, s = u.n, L = n.n:
//    grad_u = 2 s n/L,  grad_n = 2 s u/L - 2 s^2 n/L^2,  H_uu = 2 n n^T/L,
//    H_un = 2 (n u^T + s I)/L - 4 s n n^T/L^2,
//    H_nn = 2 u u^T/L - 4 s (u n^T + n u^T)/L^2 - 2 s^2 I/L^2 + 8 s^2 n n^T/L^3,
//    then through n = e1 x e2: dn/de1 = -[e2]x, dn/de2 = [e1]x, and the bilinear term
//    d2(g.n)/de1 de2 = -[g]x with g = grad_n (and its transpose in the (e2, e1) block).
//
// Degenerate input never gives NaN (for finite points): a zero-length edge or a zero-area
// triangle falls back to the lower-dimensional feature (point-point or point-line); coincident
// points give d2 = 0 with the finite point-point gradient 0 and Hessian 2[I -I; -I I].
// Edges closer to parallel than sin^2(angle) <= kParallelSin2 never get the line-line type
// (its Hessian grows like 1/sin^2): the nearest point-segment distance is used instead, which
// is the exact segment distance for exactly parallel edges and within sin(angle) of it
// otherwise. The self-contact barrier multiplies edge-edge terms by the IPC mollifier, which
// vanishes for parallel edges, so this switch does not show in the energy.
#pragma once

#include <Eigen/Core>
#include <array>

namespace fabricdrape {

using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

/// Edges with |ea x eb|^2 <= kParallelSin2 |ea|^2 |eb|^2 (angle below ~1e-5 rad) are treated
/// as parallel by edge_edge_distance_type (never type kEA_EB).
inline constexpr double kParallelSin2 = 1e-10;

/// Closest-feature pair of a point p and a triangle (t0, t1, t2). Edges: E0 = t0-t1,
/// E1 = t1-t2, E2 = t2-t0 (the IPC toolkit's numbering).
enum class PointTriangleDistanceType { kP_T0, kP_T1, kP_T2, kP_E0, kP_E1, kP_E2, kP_T };

/// Closest-feature pair of edges (ea0, ea1) and (eb0, eb1): an endpoint (EA0, EA1, EB0, EB1)
/// or the edge's interior (EA, EB).
enum class EdgeEdgeDistanceType {
  kEA0_EB0, kEA0_EB1, kEA1_EB0, kEA1_EB1,  // point-point
  kEA_EB0, kEA_EB1, kEA0_EB, kEA1_EB,      // point-line
  kEA_EB                                   // line-line
};

/// The type of the point-triangle distance (exact Voronoi regions, Ericson 2005 sec. 5.1.5);
/// a zero-area triangle never gives kP_T.
PointTriangleDistanceType point_triangle_distance_type(const Eigen::Vector3d& p,
                                                       const Eigen::Vector3d& t0,
                                                       const Eigen::Vector3d& t1,
                                                       const Eigen::Vector3d& t2);

/// The type of the segment-segment distance (see the header comment; parallel edges never
/// give kEA_EB).
EdgeEdgeDistanceType edge_edge_distance_type(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                             const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1);

/// Squared distance (units^2) of the formula of `type`, and optionally its gradient (12,
/// order p, t0, t1, t2, units) and Hessian (12 x 12, dimensionless). For a degenerate triangle
/// (kP_T) or edge (kP_Ei) the lower-dimensional fallback of the header comment is used.
double point_triangle_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                                PointTriangleDistanceType type, Vector12d* grad = nullptr,
                                Matrix12d* hess = nullptr);
/// As above with the type from point_triangle_distance_type: the true squared distance.
double point_triangle_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& t0,
                                const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                                Vector12d* grad = nullptr, Matrix12d* hess = nullptr);

/// Squared distance of the formula of `type` for edges (ea0, ea1), (eb0, eb1), with optional
/// gradient (12, order ea0, ea1, eb0, eb1) and Hessian (12 x 12). kEA_EB for (nearly)
/// parallel edges, and point-line types on a zero-length edge, fall back as in the header.
double edge_edge_distance2(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                           const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                           EdgeEdgeDistanceType type, Vector12d* grad = nullptr,
                           Matrix12d* hess = nullptr);
/// As above with the type from edge_edge_distance_type: the true squared segment distance.
double edge_edge_distance2(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                           const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                           Vector12d* grad = nullptr, Matrix12d* hess = nullptr);

/// c = |(ea1 - ea0) x (eb1 - eb0)|^2 (units^4), the argument of the IPC edge-edge mollifier,
/// with optional gradient (12) and Hessian (12 x 12) in the order ea0, ea1, eb0, eb1.
double edge_edge_cross_squarednorm(const Eigen::Vector3d& ea0, const Eigen::Vector3d& ea1,
                                   const Eigen::Vector3d& eb0, const Eigen::Vector3d& eb1,
                                   Vector12d* grad = nullptr, Matrix12d* hess = nullptr);

/// Closest points of segments p0-p1 and q0-q1: parameters (s, t) in [0, 1]^2 of
/// p0 + s (p1 - p0) and q0 + t (q1 - q0) (Ericson 2005, "Real-Time Collision Detection",
/// sec. 5.1.9, ClosestPtSegmentSegment). Parallel segments get one of the closest pairs.
std::array<double, 2> segment_closest_parameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                 const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

}  // namespace fabricdrape
