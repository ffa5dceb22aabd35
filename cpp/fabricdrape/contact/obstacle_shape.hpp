// Rigid analytic obstacles: signed distance, its gradient and its Hessian.
//
// Every shape is described in its own frame S and evaluated there; a Pose (R_WS, p_WS)
// places it in the world frame W (world +Y up). The signed distance phi is in metres,
// negative inside; its gradient is the unit outward normal (dimensionless) and its Hessian
// has units 1/m. The analytic shapes are convex, so outside the solid phi is the exact Euclidean
// distance and is C1 (the distance to a convex set is C1 off the set; e.g. Boyd &
// Vandenberghe, "Convex Optimization", 2004, sec. 8.1); its Hessian is only piecewise
// smooth: it jumps across the boundaries of the Voronoi regions of the faces, edges and
// corners (documented per shape below). Inside, phi is the exact signed distance too, but
// its gradient jumps on the medial surface; the contact barrier only ever evaluates outside
// (gap > 0 needs phi > thickness >= 0), where phi is C1.
//
// A rectangular table top is a Box; a round table top is a Cylinder (sharp rim).
//
// A triangle-mesh body (a mannequin, a loaded file) is a MeshShape (mesh_shape.hpp): not
// convex, so outside it phi is C1 only away from the medial surface, and near concave
// features its Hessian is indefinite (the barrier's PSD projection handles that).
#pragma once

#include <Eigen/Core>
#include <string>
#include <variant>
#include <vector>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/mesh_shape.hpp"
#include "fabricdrape/contact/sdf_sample.hpp"

namespace fabricdrape {

/// Solid ball of radius `radius_m` centred at the shape origin.
/// phi = |p| - r; Hessian (I - n n^T)/|p|, smooth except at the centre (deep inside).
struct Sphere {
  double radius_m = 0.0;  ///< m, > 0
};

/// Half-space y <= 0 of the shape frame: a floor whose surface is the plane y = 0 with
/// outward normal +y. phi = y, Hessian 0 everywhere.
struct Plane {};

/// Capsule: all points within `radius_m` of the segment from (0, -h, 0) to (0, +h, 0),
/// h = `half_length_m` (the segment's half length along local y; h = 0 is a sphere).
/// Hessian: (P_xz - n n^T)/rho beside the segment (|y| < h), (I - n n^T)/|q| around the
/// caps; it jumps across the planes |y| = h.
struct Capsule {
  double radius_m = 0.0;       ///< m, > 0
  double half_length_m = 0.0;  ///< m, >= 0
};

/// Axis-aligned box |x| <= a, |y| <= b, |z| <= c, `half_extents_m` = (a, b, c).
/// Outside: Hessian 0 in front of a face, cylinder-like (I_2 - n n^T)/phi in an edge's
/// region, sphere-like (I - n n^T)/phi in a corner's region; it jumps across the planes
/// |p_i| = half_extent_i. A rectangular table top is a Box.
struct Box {
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  ///< m, each > 0
};

/// Solid circular cylinder with flat caps and a sharp rim: rho = sqrt(x^2 + z^2) <= r,
/// |y| <= h (axis local y). A round table top. With q = (rho - r, |y| - h):
/// beside the side (q1 > 0 >= q2) phi = rho - r, Hessian (P_xz - e_rho e_rho^T)/rho;
/// above a cap (q2 > 0 >= q1) phi = |y| - h, Hessian 0; around the rim (q1, q2 > 0)
/// phi = |q|, a torus-like region. The Hessian jumps across the cylinder rho = r (for
/// |y| > h) and across the planes |y| = h (for rho > r); phi itself stays C1 outside.
struct Cylinder {
  double radius_m = 0.0;       ///< m, > 0
  double half_height_m = 0.0;  ///< m, > 0
};

/// One of the obstacle shapes, in its own frame: the analytic ones, or a triangle-mesh body
/// (MeshShape, mesh_shape.hpp; not convex in general, so its Hessian may be indefinite).
using ShapeGeometry = std::variant<Sphere, Plane, Capsule, Box, Cylinder, MeshShape>;

/// Checks the parameters of a shape (finite, radii > 0, half lengths >= 0 or > 0). A
/// MeshShape was validated when it was built and always passes.
/// Empty when valid; fields are named `prefix` + ".radius_m" etc.
std::vector<Violation> check_shape(const ShapeGeometry& g, const std::string& prefix = "shape");

/// A validated obstacle shape (analytic or mesh). Immutable.
class ObstacleShape {
 public:
  /// Throws InvalidInput naming every bad parameter.
  explicit ObstacleShape(ShapeGeometry g);
  const ShapeGeometry& geometry() const { return g_; }
  /// Short name: "sphere", "plane", "capsule", "box", "cylinder" or "mesh".
  std::string kind() const;
  /// Signed distance phi(p_S), m, at a point `p_S` (m) of the shape frame.
  double distance_m(const Eigen::Vector3d& p_S) const;
  /// phi, gradient and Hessian at `p_S` (shape frame). At the measure-zero kinks (medial
  /// surface inside, Voronoi boundaries outside) one of the one-sided values is returned;
  /// at the singular centre/axis of a round shape the normal is a fixed unit vector and the
  /// Hessian 0, so nothing is ever NaN for finite input.
  SdfSample evaluate(const Eigen::Vector3d& p_S) const;

 private:
  ShapeGeometry g_;
};

/// Rigid placement of a shape frame S in the world W: p_W = R_WS p_S + p_WS.
struct Pose {
  Eigen::Matrix3d R_WS = Eigen::Matrix3d::Identity();  ///< rotation, orthonormal, det +1
  Eigen::Vector3d p_WS = Eigen::Vector3d::Zero();      ///< origin of S in W, m
};

/// Checks that R_WS is a rotation (|R^T R - I| <= 1e-9, det > 0) and everything finite.
std::vector<Violation> check_pose(const Pose& pose, const std::string& prefix = "pose");

/// A shape at a pose with a rigid velocity. Immutable: a moving obstacle is a new
/// PosedObstacle per time (cheap to copy).
class PosedObstacle {
 public:
  /// `linear_velocity_m_s`: world velocity of the point p_WS, m/s.
  /// `angular_velocity_rad_s`: world angular velocity, rad/s, about p_WS.
  /// Throws InvalidInput on a bad shape, a non-rotation or non-finite velocities.
  PosedObstacle(ShapeGeometry g, Pose pose,
                Eigen::Vector3d linear_velocity_m_s = Eigen::Vector3d::Zero(),
                Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero());

  const ObstacleShape& shape() const { return shape_; }
  const Pose& pose() const { return pose_; }
  const Eigen::Vector3d& linear_velocity_m_s() const { return v_; }
  const Eigen::Vector3d& angular_velocity_rad_s() const { return w_; }

  /// Signed distance of the world point `p_W`, m.
  double distance_m(const Eigen::Vector3d& p_W) const;
  /// phi, normal and Hessian in the world frame: n_W = R n_S, H_W = R H_S R^T.
  SdfSample evaluate_world(const Eigen::Vector3d& p_W) const;
  /// Velocity of the obstacle's material point at `p_W`, m/s: v + omega x (p_W - p_WS).
  Eigen::Vector3d velocity_at(const Eigen::Vector3d& p_W) const;

 private:
  ObstacleShape shape_;
  Pose pose_;
  Eigen::Vector3d v_, w_;
};

}  // namespace fabricdrape
