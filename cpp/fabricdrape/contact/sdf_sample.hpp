// One evaluation of an obstacle's signed distance field: value, gradient and Hessian.
// Shared by the analytic shapes (obstacle_shape.hpp) and triangle-mesh bodies
// (mesh_shape.hpp), so both can sit in one ShapeGeometry variant.
#pragma once

#include <Eigen/Core>

namespace fabricdrape {

/// Signed distance and its first two derivatives at one point, all in one frame.
struct SdfSample {
  double phi_m = 0.0;                                   ///< signed distance, m (< 0 inside)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();   ///< d phi / d p, unit outward normal
  Eigen::Matrix3d hessian_1_m = Eigen::Matrix3d::Zero();  ///< d^2 phi / d p^2, 1/m
};

}  // namespace fabricdrape
