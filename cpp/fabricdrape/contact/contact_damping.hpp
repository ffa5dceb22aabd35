// Normal contact damping: makes the cloth's impact on an obstacle inelastic.
//
// The barrier (contact_barrier.hpp) is conservative, so a node that falls onto an obstacle
// would bounce back with the speed it arrived with; real fabric does not bounce. For every
// node i within the barrier's support of obstacle k this adds a viscous force along the
// normal only:
//
//   F_i = -c m_i w(s) (n . u) n,  u = v_i - v_k(x_i),  s = d/dhat,  w(s) = (1 - s^4)^2 (0 for s >= 1)
//
// (a Hunt-Crossley-like damping, Hunt & Crossley 1975, that grows with penetration into the
// barrier and vanishes smoothly, C1, at its edge). It never acts tangentially (friction
// does) and it dissipates: u . F <= 0 for an obstacle at rest.
//
// Default c = 2e4 1/s. With the barrier stiffness chosen for an impact speed v0
// (ClothModel: kappa such that v0^2/2 is absorbed at gap 0.1 dhat), the contact frequency at
// that gap is about sqrt(kappa b''(0.1 dhat)) ~ 1e4 rad/s for v0 = 2 m/s, dhat = 1 mm, and
// c w ~ 2e4 gives a damping ratio near 1: the impact is absorbed in one contact oscillation.
// A node resting under its own weight sits near s = 0.95, where the barrier is soft
// (omega ~ 600 rad/s) and w = 0.04: c w = 800 1/s is a damping ratio of about 0.7, so the
// contact does not ring (a ringing contact forces the error-controlled integrator into
// steps of 1e-4 s long after the cloth has settled).
#pragma once

#include <Eigen/Core>

#include "fabricdrape/contact/contact_barrier.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

inline constexpr double kDefaultContactDamping_1_s = 2e4;

/// The weight w(s) = (1 - s^4)^2 for s = gap/dhat < 1, else 0 (C1 at s = 1).
double contact_damping_weight(double s);
/// dw/ds.
double contact_damping_weight_d1(double s);

class ContactDamping {
 public:
  /// `damping_1_s`: c (1/s), finite and >= 0. Throws InvalidInput otherwise.
  ContactDamping(ContactBarrier barrier, double damping_1_s = kDefaultContactDamping_1_s);

  /// Adds F (3 #V, N) at x (3 #V, m), v (3 #V, m/s) to `f`.
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f) const;
  /// Appends dF/dx (N/m; through the gap, the normal and the obstacle's velocity field).
  void add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const;
  /// Appends dF/dv = -c m w n n^T (N s/m, symmetric negative semi-definite).
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& jac) const;

  /// The three above with the barrier's contacts at x already computed
  /// (ContactBarrier::contacts), so that one evaluation of a model finds them once.
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v,
                 const std::vector<NodeContact>& contacts, Eigen::Ref<Eigen::VectorXd> f) const;
  void add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      const std::vector<NodeContact>& contacts, Triplets& jac) const;
  void add_jacobian_v(const std::vector<NodeContact>& contacts, Triplets& jac) const;

  double damping_1_s() const { return c_; }

 private:
  ContactBarrier barrier_;
  double c_;
};

}  // namespace fabricdrape
