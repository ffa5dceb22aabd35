// Regularised Coulomb friction between cloth nodes and rigid obstacles, as a force.
//
// Friction is dissipative, not conservative, so it is a force F(x, v) with Jacobians
// dF/dx and dF/dv for the implicit integrator, not an EnergyTerm. For every node i within
// the barrier's support of obstacle k (ContactBarrier::contacts):
//
//   w   = v_i - v_k(x_i)                 velocity relative to the obstacle's material point,
//                                        v_k(x) = v_lin + omega x (x - p_WS)
//   u   = P w,  P = I - n n^T            tangential relative velocity, n = grad phi_k(x_i)
//   F_i = -mu N_ik(x) f1(|u|) u / |u|    N = -m kappa b'(d) from the barrier
//
// with the C1 mollifier of IPC (Li et al. 2020, "Incremental Potential Contact", sec. 5,
// smoothed static friction):  f1(y) = 2 y/eps_v - y^2/eps_v^2 for y < eps_v, 1 beyond.
// f1(0) = 0, f1(eps_v) = 1, f1'(eps_v) = 0, and f1(y)/y = (2 - y/eps_v)/eps_v is finite at
// y = 0, so F is C1 in v everywhere (F ~ -2 mu N u / eps_v near rest: a very stiff viscous
// drag that stands in for sticking).
//
// Jacobians are complete, not lagged: dF/dx includes dN/dx = dN/dd n (the barrier's
// curvature), the turning of the normal (dn/dx = Hess phi) and of the obstacle's velocity
// field (dv_k/dx = [omega]x). dF/dv = -mu N (g P + g' y u_hat u_hat^T), g = f1(y)/y, is
// symmetric and negative semi-definite per node (damping); dF/dx is not symmetric.
// The reaction on the obstacles is not computed: they are prescribed rigid bodies.
#pragma once

#include <Eigen/Core>

#include "fabricdrape/contact/contact_barrier.hpp"
#include "fabricdrape/energy/energy_term.hpp"
#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Default Coulomb coefficient when the Fabric gives none: 0.3, the middle of the range
/// usually reported for woven fabrics sliding on smooth solids and on each other (about
/// 0.1-0.6, strongly finish dependent); measure it (e.g. inclined plane) when it matters.
inline constexpr double kDefaultFrictionCoefficient = 0.3;
/// Default mollifier velocity eps_v, m/s: 1 mm/s. Below it friction is a viscous drag, so a
/// "stuck" node creeps at most at about eps_v * (tangential load)/(mu N) / 2; 1 mm/s is
/// invisible in a drape settling over seconds and keeps dF/dv = 2 mu N/eps_v moderate.
inline constexpr double kDefaultFrictionEpsV_m_s = 1e-3;

/// Parameters of the friction force.
struct FrictionParameters {
  double mu = kDefaultFrictionCoefficient;     ///< Coulomb coefficient, >= 0, dimensionless
  double eps_v_m_s = kDefaultFrictionEpsV_m_s;  ///< mollifier velocity, m/s, > 0
};

/// mu = the Fabric's friction if given, else kDefaultFrictionCoefficient; default eps_v.
FrictionParameters friction_parameters_for(const Fabric& fabric);

/// The IPC mollifier f1(y) (dimensionless), y = |u| in m/s.
double friction_f1(double y_m_s, double eps_v_m_s);
/// f1(y)/y, s/m, finite at y = 0 ((2 - y/eps_v)/eps_v below eps_v, 1/y above).
double friction_f1_over_y(double y_m_s, double eps_v_m_s);

/// Regularised Coulomb friction of the cloth's nodes against the obstacles of a
/// ContactBarrier (whose normal forces it uses). Immutable; holds a copy of the barrier.
class CoulombFriction {
 public:
  /// Throws InvalidInput for mu < 0 or eps_v <= 0 (or non-finite).
  CoulombFriction(ContactBarrier barrier, FrictionParameters params = {});

  /// Friction force F (3*#V, N) at positions `x` (3*#V, m) and velocities `v` (3*#V, m/s).
  /// Throws SimulationError for an inadmissible x (see ContactBarrier::contacts).
  Eigen::VectorXd force_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& v) const;
  /// Adds F to `f` (3*#V, N).
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f) const;
  /// Appends dF/dx (3*#V x 3*#V, N/m) as triplets (3x3 per contact, not symmetric).
  void add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const;
  /// Appends dF/dv (3*#V x 3*#V, N s/m) as triplets (3x3 per contact, symmetric, NSD).
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const;

  /// The three above with the barrier's contacts at x already computed
  /// (ContactBarrier::contacts), so that one evaluation of a model finds them once.
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v,
                 const std::vector<NodeContact>& contacts, Eigen::Ref<Eigen::VectorXd> f) const;
  void add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      const std::vector<NodeContact>& contacts, Triplets& jac) const;
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      const std::vector<NodeContact>& contacts, Triplets& jac) const;
  /// The secant of F in v instead of dF/dv, for a Newton matrix: -mu N g(y) P (g = f1/y),
  /// i.e. without the g'(y) y u_hat u_hat^T term, so that the slip direction keeps the
  /// stiffness mu N f1(y)/y of the chord through u = 0 (the Picard, or lagged-coefficient,
  /// linearisation of F = -mu N g(y) u: g held at its value, u linear). With the
  /// exact dF/dv a node in slip has no stiffness along u, and Newton's update jumps across
  /// the sticking solution to slip the other way, and back (a 2-cycle, docs/engine.md).
  /// Symmetric and negative semi-definite; stiffer than dF/dv along u. Only for contacts
  /// whose tangential speed |u| is below `below_m_s` (m/s); dF/dv for the others.
  void add_secant_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& v,
                             const std::vector<NodeContact>& contacts, double below_m_s,
                             Triplets& jac) const;

  const ContactBarrier& barrier() const { return barrier_; }
  const FrictionParameters& parameters() const { return params_; }

 private:
  // One pass over the contacts; each non-null output (f: 3*#V doubles) is accumulated.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& v,
                const std::vector<NodeContact>& contacts, double* f, Triplets* jx,
                Triplets* jv, double secant_below_m_s = 0.0) const;
  void check_velocity_size(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& v) const;
  std::vector<NodeContact> contacts_at(const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& v) const;

  ContactBarrier barrier_;
  FrictionParameters params_;
};

}  // namespace fabricdrape
