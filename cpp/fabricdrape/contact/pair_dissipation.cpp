// See pair_dissipation.hpp.
#include "fabricdrape/contact/pair_dissipation.hpp"

#include "fabricdrape/contact/friction.hpp"

namespace fabricdrape {

PairDissipation pair_dissipation(const Eigen::Vector3d& u, const Eigen::Vector3d& n, double cw,
                                 double mu_N, double eps, bool want_jacobian) {
  PairDissipation out;
  const double un = n.dot(u);
  const Eigen::Vector3d ut = u - un * n;
  const double y = ut.norm();
  const double g = friction_f1_over_y(y, eps);
  out.force_N = -cw * un * n - mu_N * g * ut;
  if (!want_jacobian) return out;
  // g'(y) y = -y/eps^2 below eps, -1/y above (friction.cpp).
  const Eigen::Matrix3d nn = n * n.transpose();
  out.dforce_du = -cw * nn - mu_N * g * (Eigen::Matrix3d::Identity() - nn);
  if (y > 0.0 && mu_N != 0.0) {
    const Eigen::Vector3d uh = ut / y;
    const double gy = y < eps ? -y / (eps * eps) : -1.0 / y;
    out.dforce_du -= mu_N * gy * uh * uh.transpose();
  }
  return out;
}

void check_body_dissipation_inputs(ViolationList& vl,
                                   const Eigen::Matrix<double, Eigen::Dynamic, 3>& vp,
                                   int num_points, double c, const FrictionParameters& friction) {
  if (vp.rows() != 0 && vp.rows() != num_points)
    vl.add("point_velocity_W_m_s", std::to_string(vp.rows()) + " rows",
           "must have one row per body point (" + std::to_string(num_points) +
               ") or none (points at rest)");
  else if (!vp.allFinite())
    vl.add("point_velocity_W_m_s", "a non-finite entry", "every velocity must be finite (m/s)");
  vl.require_non_negative("damping_1_s", c, "1/s");
  vl.require_non_negative("friction.mu", friction.mu, "");
  vl.require_positive("friction.eps_v_m_s", friction.eps_v_m_s, "m/s");
}

}  // namespace fabricdrape
