#include "fabricdrape/contact/friction.hpp"

#include <cmath>

#include "fabricdrape/common/small_matrix.hpp"

namespace fabricdrape {
namespace {

void append_block(Triplets& t, int node, const Eigen::Matrix3d& B) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) t.emplace_back(3 * node + a, 3 * node + b, B(a, b));
}

}  // namespace

double friction_f1(double y, double eps) {
  if (y >= eps) return 1.0;
  const double r = y / eps;
  return r * (2.0 - r);  // 2 y/eps - y^2/eps^2 (Li et al. 2020, sec. 5)
}

double friction_f1_over_y(double y, double eps) {
  if (y >= eps) return 1.0 / y;
  return (2.0 - y / eps) / eps;
}

FrictionParameters friction_parameters_for(const Fabric& fabric) {
  FrictionParameters p;
  if (fabric.moduli().friction) p.mu = *fabric.moduli().friction;
  return p;
}

CoulombFriction::CoulombFriction(ContactBarrier barrier, FrictionParameters params)
    : barrier_(std::move(barrier)), params_(params) {
  ViolationList vl("CoulombFriction");
  vl.require_non_negative("params.mu", params_.mu, "");
  vl.require_positive("params.eps_v_m_s", params_.eps_v_m_s, "m/s");
  vl.throw_if_any();
}

void CoulombFriction::check_velocity_size(const Eigen::Ref<const Eigen::VectorXd>& x,
                                          const Eigen::Ref<const Eigen::VectorXd>& v) const {
  if (v.size() != x.size())
    throw InvalidInput("CoulombFriction",
                       {{"v", "size " + std::to_string(v.size()),
                         "must have the size of x, " + std::to_string(x.size())}});
}

std::vector<NodeContact> CoulombFriction::contacts_at(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v) const {
  check_velocity_size(x, v);  // before admissibility: a wrong v is the caller's first error
  std::vector<NodeContact> cs;
  barrier_.contacts(x, cs);  // checks the size of x and admissibility
  return cs;
}

void CoulombFriction::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& v,
                               const std::vector<NodeContact>& cs, double* f, Triplets* jx,
                               Triplets* jv, double secant_below_m_s) const {
  check_velocity_size(x, v);
  const double mu = params_.mu, eps = params_.eps_v_m_s;
  if (mu == 0.0) return;
  for (const NodeContact& c : cs) {
    const PosedObstacle& ob = barrier_.obstacles()[c.obstacle];
    const Eigen::Vector3d xi = x.segment<3>(3 * c.node);
    const Eigen::Vector3d& n = c.normal;
    const Eigen::Matrix3d& Hphi = c.sdf_hessian_1_m;
    const Eigen::Vector3d w = v.segment<3>(3 * c.node) - ob.velocity_at(xi);
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - n * n.transpose();
    const Eigen::Vector3d u = P * w;
    const double y = u.norm();
    const double g = friction_f1_over_y(y, eps);
    const double N = c.normal_force_N;
    if (f) Eigen::Map<Eigen::Vector3d>(f + 3 * c.node) += -mu * N * g * u;
    if (!jx && !jv) continue;
    // dF/du = -mu N M,  M = g I + g'(y) y u_hat u_hat^T, with g'(y) y = -y/eps^2 below eps
    // and -1/y above (g = f1/y). At y = 0 the second term vanishes (u u^T/y -> 0).
    Eigen::Matrix3d M = g * Eigen::Matrix3d::Identity();
    if (y > 0) {
      const Eigen::Vector3d uh = u / y;
      const double gy = y < eps ? -y / (eps * eps) : -1.0 / y;
      M += gy * uh * uh.transpose();
    }
    const bool secant = y < secant_below_m_s;
    if (jv && secant) append_block(*jv, c.node, -mu * N * g * P);  // the chord: g I P = g P
    if (jv && !secant) append_block(*jv, c.node, -mu * N * M * P);  // du/dv = P
    if (jx) {
      // du/dx = P dw/dx + (dP/dx) w = -P [omega]x - (n.w) Hphi - n (Hphi w)^T,
      // dN/dx = dN/dd n^T.
      const Eigen::Matrix3d du_dx = -P * cross_matrix(ob.angular_velocity_rad_s()) -
                                    n.dot(w) * Hphi - n * (Hphi * w).transpose();
      const Eigen::Matrix3d J =
          -mu * (g * u * (c.dN_dgap_N_m * n).transpose() + N * M * du_dx);
      append_block(*jx, c.node, J);
    }
  }
}

Eigen::VectorXd CoulombFriction::force_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const Eigen::Ref<const Eigen::VectorXd>& v) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(x.size());
  evaluate(x, v, contacts_at(x, v), f.data(), nullptr, nullptr);
  return f;
}

void CoulombFriction::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                Eigen::Ref<Eigen::VectorXd> f) const {
  add_force(x, v, contacts_at(x, v), f);
}

void CoulombFriction::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                const std::vector<NodeContact>& cs,
                                Eigen::Ref<Eigen::VectorXd> f) const {
  if (f.size() != x.size())
    throw InvalidInput("CoulombFriction",
                       {{"f", "size " + std::to_string(f.size()),
                         "must have the size of x, " + std::to_string(x.size())}});
  Eigen::VectorXd tmp = Eigen::VectorXd::Zero(x.size());
  evaluate(x, v, cs, tmp.data(), nullptr, nullptr);
  f += tmp;
}

void CoulombFriction::add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& v,
                                     Triplets& jac) const {
  evaluate(x, v, contacts_at(x, v), nullptr, &jac, nullptr);
}

void CoulombFriction::add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& v,
                                     const std::vector<NodeContact>& cs, Triplets& jac) const {
  evaluate(x, v, cs, nullptr, &jac, nullptr);
}

void CoulombFriction::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& v,
                                     Triplets& jac) const {
  evaluate(x, v, contacts_at(x, v), nullptr, nullptr, &jac);
}

void CoulombFriction::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& v,
                                     const std::vector<NodeContact>& cs, Triplets& jac) const {
  evaluate(x, v, cs, nullptr, nullptr, &jac);
}

void CoulombFriction::add_secant_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                            const Eigen::Ref<const Eigen::VectorXd>& v,
                                            const std::vector<NodeContact>& cs,
                                            double below_m_s, Triplets& jac) const {
  evaluate(x, v, cs, nullptr, nullptr, &jac, below_m_s);
}

}  // namespace fabricdrape
