#include "fabricdrape/collision/distance_bound.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace fabricdrape {

using Eigen::Vector3d;

namespace {
constexpr double kNoBound = -std::numeric_limits<double>::infinity();

// Largest gap between the boxes [lo1, hi1] and [lo2, hi2] along an axis (< 0: overlap).
double box_gap(const Vector3d& lo1, const Vector3d& hi1, const Vector3d& lo2, const Vector3d& hi2) {
  return (lo2 - hi1).cwiseMax(lo1 - hi2).maxCoeff();
}
}  // namespace

double point_triangle_distance_bound(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                                     const Vector3d& c, double enough) {
  if (!(p.allFinite() && a.allFinite() && b.allFinite() && c.allFinite())) return kNoBound;
  const double g_box = box_gap(p, p, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c));
  if (g_box > enough) return g_box;
  const Vector3d m = (a + b + c) / 3.0;
  const double R2 = std::max({(a - m).squaredNorm(), (b - m).squaredNorm(), (c - m).squaredNorm()});
  const double g_sphere = (p - m).norm() - std::sqrt(R2);
  if (g_sphere > enough) return g_sphere;
  const Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  const double g_plane = n2 > 0.0 ? std::abs((p - a).dot(n)) / std::sqrt(n2) : kNoBound;
  return std::max({g_box, g_sphere, g_plane});
}

double edge_edge_distance_bound(const Vector3d& a0, const Vector3d& a1, const Vector3d& b0,
                                const Vector3d& b1, double enough) {
  if (!(a0.allFinite() && a1.allFinite() && b0.allFinite() && b1.allFinite())) return kNoBound;
  const double g_box = box_gap(a0.cwiseMin(a1), a0.cwiseMax(a1), b0.cwiseMin(b1), b0.cwiseMax(b1));
  if (g_box > enough) return g_box;
  const double g_sphere =
      (0.5 * (a0 + a1 - b0 - b1)).norm() - 0.5 * ((a1 - a0).norm() + (b1 - b0).norm());
  return std::max(g_box, g_sphere);
}

}  // namespace fabricdrape
