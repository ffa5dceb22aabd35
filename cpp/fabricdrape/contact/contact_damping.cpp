#include "fabricdrape/contact/contact_damping.hpp"

#include <Eigen/Geometry>
#include <vector>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/small_matrix.hpp"

namespace fabricdrape {
namespace {

void append_block(Triplets& t, int node, const Eigen::Matrix3d& B) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) t.emplace_back(3 * node + r, 3 * node + c, B(r, c));
}

}  // namespace

double contact_damping_weight(double s) {
  if (s >= 1.0) return 0.0;
  const double q = 1.0 - s * s * s * s;
  return q * q;
}

double contact_damping_weight_d1(double s) {
  if (s >= 1.0) return 0.0;
  return -8.0 * s * s * s * (1.0 - s * s * s * s);
}

ContactDamping::ContactDamping(ContactBarrier barrier, double c)
    : barrier_(std::move(barrier)), c_(c) {
  ViolationList v("contact damping");
  v.require_non_negative("damping_1_s", c, "1/s");
  v.throw_if_any();
}

void ContactDamping::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& v,
                               Eigen::Ref<Eigen::VectorXd> f) const {
  if (c_ == 0) return;
  std::vector<NodeContact> cs;
  barrier_.contacts(x, cs);
  add_force(x, v, cs, f);
}

void ContactDamping::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& v,
                               const std::vector<NodeContact>& cs,
                               Eigen::Ref<Eigen::VectorXd> f) const {
  if (c_ == 0) return;
  const double dhat = barrier_.dhat_m();
  for (const NodeContact& k : cs) {
    const Eigen::Vector3d p = x.segment<3>(3 * k.node);
    const Eigen::Vector3d u = v.segment<3>(3 * k.node) - barrier_.obstacles()[k.obstacle].velocity_at(p);
    const double m = barrier_.node_mass_kg()(k.node);
    f.segment<3>(3 * k.node) -= c_ * m * contact_damping_weight(k.gap_m / dhat) * k.normal.dot(u) * k.normal;
  }
}

void ContactDamping::add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    Triplets& jac) const {
  if (c_ == 0) return;
  std::vector<NodeContact> cs;
  barrier_.contacts(x, cs);
  add_jacobian_x(x, v, cs, jac);
}

void ContactDamping::add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    const std::vector<NodeContact>& cs, Triplets& jac) const {
  if (c_ == 0) return;
  const double dhat = barrier_.dhat_m();
  for (const NodeContact& k : cs) {
    const PosedObstacle& ob = barrier_.obstacles()[k.obstacle];
    const Eigen::Vector3d p = x.segment<3>(3 * k.node);
    const Eigen::Vector3d u = v.segment<3>(3 * k.node) - ob.velocity_at(p);
    const Eigen::Vector3d& n = k.normal;
    const Eigen::Matrix3d& H = k.sdf_hessian_1_m;  // dn/dx
    const double w = contact_damping_weight(k.gap_m / dhat);
    const double dw = contact_damping_weight_d1(k.gap_m / dhat) / dhat;  // dw/dd; dd/dx = n^T
    const double un = n.dot(u);
    const double cm = c_ * barrier_.node_mass_kg()(k.node);
    // F = -c m w (n.u) n;  du/dx = -[omega]x
    const Eigen::Matrix3d B =
        -cm * (dw * un * n * n.transpose() + w * un * H + w * n * (H * u).transpose() -
               w * n * n.transpose() * cross_matrix(ob.angular_velocity_rad_s()));
    append_block(jac, k.node, B);
  }
}

void ContactDamping::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    Triplets& jac) const {
  if (c_ == 0) return;
  std::vector<NodeContact> cs;
  barrier_.contacts(x, cs);
  add_jacobian_v(cs, jac);
}

void ContactDamping::add_jacobian_v(const std::vector<NodeContact>& cs, Triplets& jac) const {
  if (c_ == 0) return;
  const double dhat = barrier_.dhat_m();
  for (const NodeContact& k : cs) {
    append_block(jac, k.node, -c_ * barrier_.node_mass_kg()(k.node) *
                                  contact_damping_weight(k.gap_m / dhat) * k.normal *
                                  k.normal.transpose());
  }
}

}  // namespace fabricdrape
