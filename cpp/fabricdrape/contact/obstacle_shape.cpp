#include "fabricdrape/contact/obstacle_shape.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace fabricdrape {
namespace {

// Below this distance from the centre / axis of a round shape the direction is undefined
// (measure zero, deep inside); a fixed direction and a zero Hessian keep the result finite.
constexpr double kTiny_m = 1e-300;

std::string num(double x) { return format_number(x); }

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// Round core: distance from the origin of a vector q, its direction and the Hessian of |q|
// restricted to the subspace `P` in which q varies (P = I for a point, P_xz for a line):
//   d|q|/dp = q/|q|,  d^2|q|/dp^2 = (P - n n^T)/|q|   (differentiate q/|q| with dq/dp = P).
SdfSample round_core(const Eigen::Vector3d& q, const Eigen::Matrix3d& P, double radius) {
  SdfSample s;
  const double L = q.norm();
  s.phi_m = L - radius;
  if (L > kTiny_m) {
    s.normal = q / L;
    s.hessian_1_m = (P - s.normal * s.normal.transpose()) / L;
  } else {
    s.normal = P.col(0).norm() > 0 ? Eigen::Vector3d(P.col(0).normalized()) : Eigen::Vector3d::UnitY();
    s.hessian_1_m.setZero();
  }
  return s;
}

// Projector onto the xz-plane of the shape frame (the plane normal to the axis local y).
Eigen::Matrix3d projector_xz() {
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  P(0, 0) = P(2, 2) = 1.0;
  return P;
}

SdfSample eval_sphere(const Sphere& sh, const Eigen::Vector3d& p) {
  return round_core(p, Eigen::Matrix3d::Identity(), sh.radius_m);
}

SdfSample eval_plane(const Eigen::Vector3d& p) {
  SdfSample s;
  s.phi_m = p.y();
  s.normal = Eigen::Vector3d::UnitY();
  s.hessian_1_m.setZero();
  return s;
}

// Distance to the segment {(0, t, 0): |t| <= h} minus the radius. Beside the segment the
// closest point moves with y, so q = (x, 0, z) varies only in the xz-plane (P = P_xz).
SdfSample eval_capsule(const Capsule& sh, const Eigen::Vector3d& p) {
  const double h = sh.half_length_m;
  const double yc = std::clamp(p.y(), -h, h);
  const Eigen::Vector3d q(p.x(), p.y() - yc, p.z());
  if (std::abs(p.y()) < h) return round_core(q, projector_xz(), sh.radius_m);
  return round_core(q, Eigen::Matrix3d::Identity(), sh.radius_m);
}

// Exact box SDF (the standard "q = |p| - b" construction): outside, the distance is the
// length of u = max(q, 0) over the active set A = {i : q_i > 0}; with n = grad phi,
//   H = (D_A - n n^T)/phi,   D_A = diag(1 if i in A).
// Inside, phi = max_i q_i with a constant gradient (H = 0).
SdfSample eval_box(const Box& sh, const Eigen::Vector3d& p) {
  const Eigen::Vector3d& b = sh.half_extents_m;
  Eigen::Vector3d sgn, q;
  for (int i = 0; i < 3; ++i) {
    sgn[i] = p[i] >= 0 ? 1.0 : -1.0;
    q[i] = std::abs(p[i]) - b[i];
  }
  SdfSample s;
  const double qmax = q.maxCoeff();
  if (qmax > 0) {
    Eigen::Vector3d u = q.cwiseMax(0.0);
    const double phi = u.norm();
    Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i)
      if (q[i] > 0) D(i, i) = 1.0;
    s.phi_m = phi;
    s.normal = sgn.cwiseProduct(u) / phi;
    s.hessian_1_m = (D - s.normal * s.normal.transpose()) / phi;
  } else {
    int k = 0;
    q.maxCoeff(&k);
    s.phi_m = qmax;
    s.normal = Eigen::Vector3d::Zero();
    s.normal[k] = sgn[k];
    s.hessian_1_m.setZero();
  }
  return s;
}

// Capped cylinder as a 2D box in (rho, |y|): q1 = rho - r, q2 = |y| - h. Outside,
// phi = |max(q, 0)| and, from phi grad phi = sum_A q_i grad q_i,
//   H = (sum_A grad q_i grad q_i^T - n n^T)/phi + sum_A (q_i/phi) Hess q_i,
// with grad q1 = e_rho, Hess q1 = Hess rho = (P_xz - e_rho e_rho^T)/rho, grad q2 = sy e_y,
// Hess q2 = 0.
SdfSample eval_cylinder(const Cylinder& sh, const Eigen::Vector3d& p) {
  const double rho = std::hypot(p.x(), p.z());
  Eigen::Vector3d e_rho = Eigen::Vector3d::UnitX();
  Eigen::Matrix3d H_rho = Eigen::Matrix3d::Zero();
  if (rho > kTiny_m) {
    e_rho = Eigen::Vector3d(p.x() / rho, 0.0, p.z() / rho);
    H_rho = (projector_xz() - e_rho * e_rho.transpose()) / rho;
  }
  const double sy = p.y() >= 0 ? 1.0 : -1.0;
  const Eigen::Vector3d e_y(0.0, sy, 0.0);
  const double q1 = rho - sh.radius_m, q2 = std::abs(p.y()) - sh.half_height_m;
  SdfSample s;
  if (q1 > 0 && q2 > 0) {  // around the rim
    const double phi = std::hypot(q1, q2);
    s.phi_m = phi;
    s.normal = (q1 * e_rho + q2 * e_y) / phi;
    s.hessian_1_m = (e_rho * e_rho.transpose() + e_y * e_y.transpose() -
                     s.normal * s.normal.transpose()) / phi +
                    (q1 / phi) * H_rho;
  } else if (q1 > 0 || (q2 <= 0 && q1 >= q2)) {  // beside the side, or inside nearer to it
    s.phi_m = q1;
    s.normal = e_rho;
    s.hessian_1_m = H_rho;
  } else {  // above/below a cap, or inside nearer to it
    s.phi_m = q2;
    s.normal = e_y;
    s.hessian_1_m.setZero();
  }
  return s;
}

void require_finite_vec(ViolationList& vl, const std::string& field, const Eigen::Vector3d& v,
                        const std::string& unit) {
  for (int i = 0; i < 3; ++i)
    vl.require_finite(field + "[" + std::to_string(i) + "]", v[i], unit);
}

}  // namespace

std::vector<Violation> check_shape(const ShapeGeometry& g, const std::string& prefix) {
  ViolationList vl(prefix);
  std::visit(Overloaded{
                 [&](const Sphere& s) { vl.require_positive(prefix + ".radius_m", s.radius_m, "m"); },
                 [&](const Plane&) {},
                 [&](const Capsule& s) {
                   vl.require_positive(prefix + ".radius_m", s.radius_m, "m");
                   vl.require_non_negative(prefix + ".half_length_m", s.half_length_m, "m");
                 },
                 [&](const Box& s) {
                   for (int i = 0; i < 3; ++i)
                     vl.require_positive(prefix + ".half_extents_m[" + std::to_string(i) + "]",
                                         s.half_extents_m[i], "m");
                 },
                 [&](const Cylinder& s) {
                   vl.require_positive(prefix + ".radius_m", s.radius_m, "m");
                   vl.require_positive(prefix + ".half_height_m", s.half_height_m, "m");
                 },
                 [&](const MeshShape&) {},  // validated by its constructor
             },
             g);
  return vl.violations();
}

ObstacleShape::ObstacleShape(ShapeGeometry g) : g_(std::move(g)) {
  const std::vector<Violation> v = check_shape(g_, "shape");
  if (!v.empty()) throw InvalidInput("ObstacleShape(" + kind() + ")", v);
}

std::string ObstacleShape::kind() const {
  return std::visit(Overloaded{
                        [](const Sphere&) { return std::string("sphere"); },
                        [](const Plane&) { return std::string("plane"); },
                        [](const Capsule&) { return std::string("capsule"); },
                        [](const Box&) { return std::string("box"); },
                        [](const Cylinder&) { return std::string("cylinder"); },
                        [](const MeshShape&) { return std::string("mesh"); },
                    },
                    g_);
}

SdfSample ObstacleShape::evaluate(const Eigen::Vector3d& p) const {
  return std::visit(Overloaded{
                        [&](const Sphere& s) { return eval_sphere(s, p); },
                        [&](const Plane&) { return eval_plane(p); },
                        [&](const Capsule& s) { return eval_capsule(s, p); },
                        [&](const Box& s) { return eval_box(s, p); },
                        [&](const Cylinder& s) { return eval_cylinder(s, p); },
                        [&](const MeshShape& s) { return s.evaluate(p); },
                    },
                    g_);
}

double ObstacleShape::distance_m(const Eigen::Vector3d& p) const {
  // The value alone, without the Hessian: the contact barrier calls this for every node to
  // skip the far ones cheaply.
  return std::visit(
      Overloaded{
          [&](const Sphere& s) { return p.norm() - s.radius_m; },
          [&](const Plane&) { return p.y(); },
          [&](const Capsule& s) {
            const double yc = std::clamp(p.y(), -s.half_length_m, s.half_length_m);
            return Eigen::Vector3d(p.x(), p.y() - yc, p.z()).norm() - s.radius_m;
          },
          [&](const Box& s) {
            const Eigen::Vector3d q = p.cwiseAbs() - s.half_extents_m;
            const double qmax = q.maxCoeff();
            return qmax > 0 ? q.cwiseMax(0.0).norm() : qmax;
          },
          [&](const Cylinder& s) {
            const double q1 = std::hypot(p.x(), p.z()) - s.radius_m;
            const double q2 = std::abs(p.y()) - s.half_height_m;
            return (q1 > 0 || q2 > 0) ? std::hypot(std::max(q1, 0.0), std::max(q2, 0.0))
                                      : std::max(q1, q2);
          },
          [&](const MeshShape& s) { return s.distance_m(p); },
      },
      g_);
}

std::vector<Violation> check_pose(const Pose& pose, const std::string& prefix) {
  ViolationList vl(prefix);
  bool finite = true;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(pose.R_WS(i, j))) {
        vl.add(prefix + ".R_WS(" + std::to_string(i) + "," + std::to_string(j) + ")",
               num(pose.R_WS(i, j)), "must be a finite number");
        finite = false;
      }
  if (finite) {
    const double orth = (pose.R_WS.transpose() * pose.R_WS - Eigen::Matrix3d::Identity())
                            .cwiseAbs()
                            .maxCoeff();
    const double det = pose.R_WS.determinant();
    if (orth > 1e-9)
      vl.add(prefix + ".R_WS", "max|R^T R - I| = " + num(orth),
             "must be orthonormal to 1e-9 (a rotation matrix)");
    if (!(det > 0))
      vl.add(prefix + ".R_WS", "det = " + num(det), "must have det +1 (no reflection)");
  }
  require_finite_vec(vl, prefix + ".p_WS", pose.p_WS, "m");
  return vl.violations();
}

PosedObstacle::PosedObstacle(ShapeGeometry g, Pose pose, Eigen::Vector3d linear_velocity_m_s,
                             Eigen::Vector3d angular_velocity_rad_s)
    : shape_(Sphere{1.0}), pose_(std::move(pose)), v_(linear_velocity_m_s),
      w_(angular_velocity_rad_s) {
  ViolationList vl("PosedObstacle");
  for (const Violation& v : check_shape(g, "shape")) vl.add(v.field, v.value, v.rule);
  for (const Violation& v : check_pose(pose_, "pose")) vl.add(v.field, v.value, v.rule);
  require_finite_vec(vl, "linear_velocity_m_s", v_, "m/s");
  require_finite_vec(vl, "angular_velocity_rad_s", w_, "rad/s");
  vl.throw_if_any();
  shape_ = ObstacleShape(std::move(g));
}

double PosedObstacle::distance_m(const Eigen::Vector3d& p_W) const {
  return shape_.distance_m(pose_.R_WS.transpose() * (p_W - pose_.p_WS));
}

SdfSample PosedObstacle::evaluate_world(const Eigen::Vector3d& p_W) const {
  const Eigen::Matrix3d& R = pose_.R_WS;
  SdfSample s = shape_.evaluate(R.transpose() * (p_W - pose_.p_WS));
  s.normal = R * s.normal;
  s.hessian_1_m = R * s.hessian_1_m * R.transpose();
  return s;
}

Eigen::Vector3d PosedObstacle::velocity_at(const Eigen::Vector3d& p_W) const {
  return v_ + w_.cross(p_W - pose_.p_WS);
}

}  // namespace fabricdrape
