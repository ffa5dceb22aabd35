// The IPC edge-edge mollifier (Li et al. 2020, "Incremental Potential Contact", ACM TOG
// 39(4), sec. 4.3), shared by the self-contact barrier and the body-edge barrier.
//
//   m(c) = (2 - c/eps) c/eps  for c < eps,   1 for c >= eps,
//
// with c = |ea x eb|^2 (edge_edge_cross_squarednorm, primitive_distance.hpp) and
// eps = 1e-3 |ea_rest|^2 |eb_rest|^2. m is C1 at c = eps (m = 1, m' = 0) and vanishes at
// c = 0, so an edge-edge term fades out smoothly as the edges become parallel, where the
// edge-edge distance changes type non-smoothly.
#pragma once

namespace fabricdrape {

/// m(c) and its first two derivatives with respect to c.
struct EdgeMollifier {
  double value = 1.0;     ///< m, dimensionless
  double d1 = 0.0;        ///< dm/dc, 1/units^4
  double d2 = 0.0;        ///< d2m/dc2, 1/units^8
};

/// The mollifier at c = |ea x eb|^2 >= 0 for threshold eps (> 0; eps <= 0 gives m = 1).
inline EdgeMollifier edge_edge_mollifier(double c, double eps) {
  if (!(c < eps)) return {};
  const double r = c / eps;
  return {(2.0 - r) * r, (2.0 - 2.0 * r) / eps, -2.0 / (eps * eps)};
}

/// eps of Li et al. 2020, sec. 4.3, for rest edge lengths la, lb (units).
inline double edge_edge_mollifier_threshold(double la, double lb) {
  return 1e-3 * la * la * lb * lb;
}

}  // namespace fabricdrape
