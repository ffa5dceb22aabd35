#include "fabricdrape/collision/primitive_distance.hpp"

#include <algorithm>
#include <array>

#include <Eigen/Geometry>

#include "fabricdrape/collision/point_triangle.hpp"
#include "fabricdrape/common/small_matrix.hpp"

namespace fabricdrape {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// Pulls back derivatives with respect to N difference vectors v_r = x[plus[r]] - x[minus[r]]
// (each 3D) to the 12 coordinates of the four points: grad += J^T g, hess += J^T H J with the
// constant +-I blocks of J.
template <int N>
void scatter(const int (&plus)[N], const int (&minus)[N],
             const Eigen::Matrix<double, 3 * N, 1>& g,
             const Eigen::Matrix<double, 3 * N, 3 * N>& H, Vector12d* grad, Matrix12d* hess) {
  if (grad) {
    grad->setZero();
    for (int r = 0; r < N; ++r) {
      grad->segment<3>(3 * plus[r]) += g.template segment<3>(3 * r);
      grad->segment<3>(3 * minus[r]) -= g.template segment<3>(3 * r);
    }
  }
  if (hess) {
    hess->setZero();
    for (int r = 0; r < N; ++r)
      for (int s = 0; s < N; ++s) {
        const Matrix3d B = H.template block<3, 3>(3 * r, 3 * s);
        hess->block<3, 3>(3 * plus[r], 3 * plus[s]) += B;
        hess->block<3, 3>(3 * plus[r], 3 * minus[s]) -= B;
        hess->block<3, 3>(3 * minus[r], 3 * plus[s]) -= B;
        hess->block<3, 3>(3 * minus[r], 3 * minus[s]) += B;
      }
  }
}

// d2 = |u|^2 for u = x[a] - x[b].
double point_point(const Vector3d& u, int a, int b, Vector12d* grad, Matrix12d* hess) {
  if (grad || hess) {
    const int plus[1] = {a}, minus[1] = {b};
    const Eigen::Matrix<double, 3, 1> g = 2.0 * u;
    const Eigen::Matrix<double, 3, 3> H = 2.0 * Matrix3d::Identity();
    scatter<1>(plus, minus, g, H, grad, hess);
  }
  return u.squaredNorm();
}

// d2 = |u x e|^2 / |e|^2 for u = x[pa] - x[q0], e = x[q1] - x[q0] (header comment). A zero
// edge falls back to the point-point distance |u|^2 to q0.
double point_line(const Vector3d& u, const Vector3d& e, int pa, int q0, int q1, Vector12d* grad,
                  Matrix12d* hess) {
  const double L = e.squaredNorm();
  if (!(L > 0.0)) return point_point(u, pa, q0, grad, hess);
  const double d2 = u.cross(e).squaredNorm() / L;
  if (grad || hess) {
    const double s = u.dot(e);
    Vec6 g;
    g.head<3>() = 2.0 * u - (2.0 * s / L) * e;
    g.tail<3>() = (-2.0 * s / L) * u + (2.0 * s * s / (L * L)) * e;
    Mat6 H;
    if (!hess) {
      H.setZero();  // unused by scatter without a Hessian
      const int plus[2] = {pa, q1}, minus[2] = {q0, q0};
      scatter<2>(plus, minus, g, H, grad, hess);
      return d2;
    }
    const Matrix3d I = Matrix3d::Identity();
    const Matrix3d eeT = e * e.transpose();
    H.block<3, 3>(0, 0) = 2.0 * I - (2.0 / L) * eeT;
    const Matrix3d Hue = (-2.0 / L) * (e * u.transpose() + s * I) + (4.0 * s / (L * L)) * eeT;
    H.block<3, 3>(0, 3) = Hue;
    H.block<3, 3>(3, 0) = Hue.transpose();
    H.block<3, 3>(3, 3) = (-2.0 / L) * (u * u.transpose()) +
                          (4.0 * s / (L * L)) * (u * e.transpose() + e * u.transpose()) +
                          (2.0 * s * s / (L * L)) * I - (8.0 * s * s / (L * L * L)) * eeT;
    const int plus[2] = {pa, q1}, minus[2] = {q0, q0};
    scatter<2>(plus, minus, g, H, grad, hess);
  }
  return d2;
}

// d2 = (u . n)^2 / |n|^2 with n = e1 x e2, u = x[plus[0]] - x[minus[0]], e1, e2 likewise
// (point-plane and line-line; header comment). Requires |n|^2 > 0 (callers fall back first).
double plane_like(const Vector3d& u, const Vector3d& e1, const Vector3d& e2, const int (&plus)[3],
                  const int (&minus)[3], Vector12d* grad, Matrix12d* hess) {
  const Vector3d n = e1.cross(e2);
  const double L = n.squaredNorm(), s = u.dot(n);
  const double d2 = s * s / L;
  if (grad || hess) {
    const Matrix3d I = Matrix3d::Identity();
    const Vector3d gn = (2.0 * s / L) * u - (2.0 * s * s / (L * L)) * n;
    // Jn = dn/d(e1, e2) = [-[e2]x, [e1]x] (3 x 6).
    Eigen::Matrix<double, 3, 6> Jn;
    Jn.leftCols<3>() = -cross_matrix(e2);
    Jn.rightCols<3>() = cross_matrix(e1);
    Vec9 g;
    g.head<3>() = (2.0 * s / L) * n;
    g.tail<6>() = Jn.transpose() * gn;
    Mat9 H;
    if (hess) {
      const Matrix3d nnT = n * n.transpose();
      const Matrix3d Huu = (2.0 / L) * nnT;
      const Matrix3d Hun = (2.0 / L) * (n * u.transpose() + s * I) - (4.0 * s / (L * L)) * nnT;
      const Matrix3d Hnn = (2.0 / L) * (u * u.transpose()) -
                           (4.0 * s / (L * L)) * (u * n.transpose() + n * u.transpose()) -
                           (2.0 * s * s / (L * L)) * I + (8.0 * s * s / (L * L * L)) * nnT;
      H.block<3, 3>(0, 0) = Huu;
      const Eigen::Matrix<double, 3, 6> Hue = Hun * Jn;
      H.block<3, 6>(0, 3) = Hue;
      H.block<6, 3>(3, 0) = Hue.transpose();
      Mat6 Hee = Jn.transpose() * Hnn * Jn;
      // d2(gn . n)/de1 de2 = -[gn]x (n is bilinear in e1, e2).
      const Matrix3d C = cross_matrix(gn);
      Hee.block<3, 3>(0, 3) -= C;
      Hee.block<3, 3>(3, 0) += C;
      H.block<6, 6>(3, 3) = Hee;
    } else {
      H.setZero();
    }
    scatter<3>(plus, minus, g, H, grad, hess);
  }
  return d2;
}

// Point-segment sub-type of point x[p] against the segment x[q0] -> x[q1]: -1 point-point q0,
// +1 point-point q1, 0 interior (point-line).
int point_segment_region(const Vector3d& p, const Vector3d& q0, const Vector3d& q1) {
  const Vector3d e = q1 - q0;
  const double L = e.squaredNorm();
  if (!(L > 0.0)) return -1;
  const double t = (p - q0).dot(e);
  if (t <= 0.0) return -1;
  if (t >= L) return 1;
  return 0;
}

double point_segment_d2(const Vector3d& p, const Vector3d& q0, const Vector3d& q1, int region) {
  if (region < 0) return (p - q0).squaredNorm();
  if (region > 0) return (p - q1).squaredNorm();
  const Vector3d e = q1 - q0;
  return (p - q0).cross(e).squaredNorm() / e.squaredNorm();
}

// Nearest of the four point-segment distances of two edges (the segment distance whenever
// the line-line closest point is outside the parameter square or the edges are parallel).
EdgeEdgeDistanceType edge_edge_boundary_type(const Vector3d& ea0, const Vector3d& ea1,
                                             const Vector3d& eb0, const Vector3d& eb1) {
  using T = EdgeEdgeDistanceType;
  // ea0 vs eb, ea1 vs eb, eb0 vs ea, eb1 vs ea.
  const int r0 = point_segment_region(ea0, eb0, eb1), r1 = point_segment_region(ea1, eb0, eb1);
  const int r2 = point_segment_region(eb0, ea0, ea1), r3 = point_segment_region(eb1, ea0, ea1);
  const double d[4] = {point_segment_d2(ea0, eb0, eb1, r0), point_segment_d2(ea1, eb0, eb1, r1),
                       point_segment_d2(eb0, ea0, ea1, r2), point_segment_d2(eb1, ea0, ea1, r3)};
  int k = 0;
  for (int i = 1; i < 4; ++i)
    if (d[i] < d[k]) k = i;
  switch (k) {
    case 0: return r0 < 0 ? T::kEA0_EB0 : (r0 > 0 ? T::kEA0_EB1 : T::kEA0_EB);
    case 1: return r1 < 0 ? T::kEA1_EB0 : (r1 > 0 ? T::kEA1_EB1 : T::kEA1_EB);
    case 2: return r2 < 0 ? T::kEA0_EB0 : (r2 > 0 ? T::kEA1_EB0 : T::kEA_EB0);
    default: return r3 < 0 ? T::kEA0_EB1 : (r3 > 0 ? T::kEA1_EB1 : T::kEA_EB1);
  }
}

}  // namespace

PointTriangleDistanceType point_triangle_distance_type(const Vector3d& p, const Vector3d& t0,
                                                       const Vector3d& t1, const Vector3d& t2) {
  using T = PointTriangleDistanceType;
  const PointTriangleClosest c = closest_point_on_triangle(p, t0, t1, t2);
  switch (c.feature) {
    case MeshFeature::kVertex:
      return c.local_index == 0 ? T::kP_T0 : (c.local_index == 1 ? T::kP_T1 : T::kP_T2);
    case MeshFeature::kEdge:  // local_index is the corner opposite the edge
      return c.local_index == 0 ? T::kP_E1 : (c.local_index == 1 ? T::kP_E2 : T::kP_E0);
    case MeshFeature::kFace: break;
  }
  // Ericson's face test divides by |n|^2 computed from dot products; re-check it from the
  // cross product used by the formula, so kP_T is never returned with a zero normal.
  if (!((t1 - t0).cross(t2 - t0).squaredNorm() > 0.0)) {
    // Zero area: nearest of the three edges (the point-segment regions are exact).
    const Vector3d* q[3] = {&t0, &t1, &t2};
    double best = -1.0;
    T type = T::kP_T0;
    for (int e = 0; e < 3; ++e) {
      const Vector3d &a = *q[e], &b = *q[(e + 1) % 3];
      const int r = point_segment_region(p, a, b);
      const double d = point_segment_d2(p, a, b, r);
      if (best < 0.0 || d < best) {
        best = d;
        type = r < 0 ? static_cast<T>(e) : (r > 0 ? static_cast<T>((e + 1) % 3)
                                                  : static_cast<T>(3 + e));
      }
    }
    return type;
  }
  return T::kP_T;
}

EdgeEdgeDistanceType edge_edge_distance_type(const Vector3d& ea0, const Vector3d& ea1,
                                             const Vector3d& eb0, const Vector3d& eb1) {
  const Vector3d u = ea1 - ea0, v = eb1 - eb0, w = ea0 - eb0;
  const double a = u.squaredNorm(), c = v.squaredNorm();
  if (a > 0.0 && c > 0.0 && u.cross(v).squaredNorm() > kParallelSin2 * a * c) {
    // Closest points of the two lines, ea0 + s u and eb0 + t v (Ericson 2005, sec. 5.1.9).
    const double b = u.dot(v), d = u.dot(w), e = v.dot(w);
    const double D = a * c - b * b;  // > 0 here
    const double sN = b * e - c * d, tN = a * e - b * d;
    if (sN > 0.0 && sN < D && tN > 0.0 && tN < D) return EdgeEdgeDistanceType::kEA_EB;
  }
  return edge_edge_boundary_type(ea0, ea1, eb0, eb1);
}

double point_triangle_distance2(const Vector3d& p, const Vector3d& t0, const Vector3d& t1,
                                const Vector3d& t2, PointTriangleDistanceType type,
                                Vector12d* grad, Matrix12d* hess) {
  using T = PointTriangleDistanceType;
  // Local point indices: p = 0, t0 = 1, t1 = 2, t2 = 3.
  switch (type) {
    case T::kP_T0: return point_point(p - t0, 0, 1, grad, hess);
    case T::kP_T1: return point_point(p - t1, 0, 2, grad, hess);
    case T::kP_T2: return point_point(p - t2, 0, 3, grad, hess);
    case T::kP_E0: return point_line(p - t0, t1 - t0, 0, 1, 2, grad, hess);
    case T::kP_E1: return point_line(p - t1, t2 - t1, 0, 2, 3, grad, hess);
    case T::kP_E2: return point_line(p - t2, t0 - t2, 0, 3, 1, grad, hess);
    case T::kP_T: break;
  }
  const Vector3d e1 = t1 - t0, e2 = t2 - t0;
  if (!(e1.cross(e2).squaredNorm() > 0.0)) {  // zero area: no plane, use the nearest edge
    const PointTriangleDistanceType sub = point_triangle_distance_type(p, t0, t1, t2);
    if (sub == T::kP_T) return point_point(p - t0, 0, 1, grad, hess);  // unreachable guard
    return point_triangle_distance2(p, t0, t1, t2, sub, grad, hess);
  }
  const int plus[3] = {0, 2, 3}, minus[3] = {1, 1, 1};
  return plane_like(p - t0, e1, e2, plus, minus, grad, hess);
}

double point_triangle_distance2(const Vector3d& p, const Vector3d& t0, const Vector3d& t1,
                                const Vector3d& t2, Vector12d* grad, Matrix12d* hess) {
  return point_triangle_distance2(p, t0, t1, t2, point_triangle_distance_type(p, t0, t1, t2),
                                  grad, hess);
}

double edge_edge_distance2(const Vector3d& ea0, const Vector3d& ea1, const Vector3d& eb0,
                           const Vector3d& eb1, EdgeEdgeDistanceType type, Vector12d* grad,
                           Matrix12d* hess) {
  using T = EdgeEdgeDistanceType;
  // Local point indices: ea0 = 0, ea1 = 1, eb0 = 2, eb1 = 3.
  switch (type) {
    case T::kEA0_EB0: return point_point(ea0 - eb0, 0, 2, grad, hess);
    case T::kEA0_EB1: return point_point(ea0 - eb1, 0, 3, grad, hess);
    case T::kEA1_EB0: return point_point(ea1 - eb0, 1, 2, grad, hess);
    case T::kEA1_EB1: return point_point(ea1 - eb1, 1, 3, grad, hess);
    case T::kEA_EB0: return point_line(eb0 - ea0, ea1 - ea0, 2, 0, 1, grad, hess);
    case T::kEA_EB1: return point_line(eb1 - ea0, ea1 - ea0, 3, 0, 1, grad, hess);
    case T::kEA0_EB: return point_line(ea0 - eb0, eb1 - eb0, 0, 2, 3, grad, hess);
    case T::kEA1_EB: return point_line(ea1 - eb0, eb1 - eb0, 1, 2, 3, grad, hess);
    case T::kEA_EB: break;
  }
  const Vector3d u = ea1 - ea0, v = eb1 - eb0;
  if (!(u.cross(v).squaredNorm() > 0.0))  // parallel or a zero edge: no common normal
    return edge_edge_distance2(ea0, ea1, eb0, eb1, edge_edge_boundary_type(ea0, ea1, eb0, eb1),
                               grad, hess);
  const int plus[3] = {0, 1, 3}, minus[3] = {2, 0, 2};
  return plane_like(ea0 - eb0, u, v, plus, minus, grad, hess);
}

double edge_edge_distance2(const Vector3d& ea0, const Vector3d& ea1, const Vector3d& eb0,
                           const Vector3d& eb1, Vector12d* grad, Matrix12d* hess) {
  return edge_edge_distance2(ea0, ea1, eb0, eb1, edge_edge_distance_type(ea0, ea1, eb0, eb1),
                             grad, hess);
}

double edge_edge_cross_squarednorm(const Vector3d& ea0, const Vector3d& ea1, const Vector3d& eb0,
                                   const Vector3d& eb1, Vector12d* grad, Matrix12d* hess) {
  const Vector3d e1 = ea1 - ea0, e2 = eb1 - eb0, n = e1.cross(e2);
  if (grad || hess) {
    // c = n.n: grad_n = 2n, H_nn = 2I, through n = e1 x e2 as in plane_like.
    Eigen::Matrix<double, 3, 6> Jn;
    Jn.leftCols<3>() = -cross_matrix(e2);
    Jn.rightCols<3>() = cross_matrix(e1);
    const Vec6 g = Jn.transpose() * (2.0 * n);
    Mat6 H = 2.0 * Jn.transpose() * Jn;
    const Matrix3d C = cross_matrix(2.0 * n);
    H.block<3, 3>(0, 3) -= C;
    H.block<3, 3>(3, 0) += C;
    const int plus[2] = {1, 3}, minus[2] = {0, 2};
    scatter<2>(plus, minus, g, H, grad, hess);
  }
  return n.squaredNorm();
}

std::array<double, 2> segment_closest_parameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                 const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double tiny = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= tiny && e <= tiny) return {0.0, 0.0};
  if (a <= tiny) return {0.0, std::clamp(f / e, 0.0, 1.0)};
  const double c = d1.dot(r);
  if (e <= tiny) return {std::clamp(-c / a, 0.0, 1.0), 0.0};
  const double b = d1.dot(d2), denom = a * e - b * b;
  s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return {s, t};
}

}  // namespace fabricdrape
