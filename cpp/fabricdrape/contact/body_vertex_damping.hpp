// Dissipation of the body-vertex / cloth-triangle contact pairs: normal damping and
// regularised Coulomb friction.
//
// Why. BodyVertexContact (body_vertex_contact.hpp) is a log barrier, purely conservative:
// a cloth landing with a triangle on a mesh body's vertex bounces back with the speed it
// arrived with and slides off without friction, where node contacts (contact_damping.hpp,
// friction.hpp) are inelastic and frictional. This gives every active pair (body point p,
// cloth triangle T = (a, b, c)) the same two forces.
//
// Per pair, with q = sum_k beta_k x_k the closest point of T to p (barycentric weights beta
// of closest_point_on_triangle, collision/point_triangle.hpp), n = (p - q)/|p - q| the unit
// normal from the cloth to the point, and the relative velocity of the cloth's contact point
//
//   u = sum_k beta_k v_k - v_p          (v_p the body point's velocity),
//
// the force on the cloth's contact point is
//
//   f = -c w_T w(s) (n . u) n  -  mu N f1(|u_t|)/|u_t| u_t,   u_t = (I - n n^T) u,
//
// the first term the normal damping of contact_damping.hpp (w(s) = (1 - s^4)^2, s =
// gap/dhat; Hunt & Crossley 1975 style) with the triangle's mass share w_T in place of the
// node mass, the second the IPC smoothed Coulomb friction of friction.hpp (Li et al. 2020,
// "Incremental Potential Contact", ACM TOG 39(4), sec. 5: mollifier f1, friction_f1_over_y)
// with the pair's barrier normal force N = BodyVertexPair::normal_force_N. f is spread on the
// triangle's nodes as beta_k f (the virtual work of f at q), and -f acts on the point.
// Dissipative: the power of the pair's forces is u . f = -c w_T w (n.u)^2 - mu N f1 |u_t| <= 0.
//
// Lagging (Li et al. 2020, sec. 5, "lagged" friction). The force is evaluated with n, beta,
// N and w at the current x, but the Jacobian treats them as constants in x: only dF/dv is
// provided (dF/dx is omitted; the node contacts' dF/dx is kept, but it is a per-node 3 x 3
// block there and would be a 9 x 9 block of the distance's second derivatives here). That
// changes only the Newton convergence rate of an implicit step, never the residual.
//
// dF/dv per pair is the 9 x 9 block (beta beta^T) (x) D over the triangle's three nodes,
//
//   D = df/du = -c w_T w n n^T - mu N (g P + g'(y) y uh uh^T),   g = f1(y)/y, y = |u_t|,
//
// (friction.cpp's dF/du), symmetric and negative semi-definite (g + g' y >= 0), and it
// couples only nodes of one triangle: every entry lies inside the mesh's 1-ring pattern
// (BlockPattern). At y = 0 the uh term vanishes (g stays finite: 2/eps_v).
//
// Limits. A body vertex at a cloth node is the closest point of every triangle around that
// node, so it is damped once per such pair (as its barrier acts once per pair); the damping
// ratio of the pair stays that of one pair since both scale alike.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fabricdrape/contact/body_vertex_contact.hpp"
#include "fabricdrape/contact/contact_damping.hpp"
#include "fabricdrape/contact/friction.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Normal damping and friction of the active pairs of one BodyVertexContact. Immutable.
class BodyVertexDamping {
 public:
  using Points = BodyVertexContact::Points;

  /// `barrier`: the pairs' barrier (its points, triangles, dhat and normal forces).
  /// `point_velocity_W_m_s`: P x 3 world velocities of the barrier's points, m/s, each finite;
  /// 0 rows means every point is at rest. `damping_1_s`: c, 1/s, finite and >= 0.
  /// `friction`: mu >= 0, eps_v > 0 (m/s). Throws InvalidInput naming every bad input
  /// ("point_velocity_W_m_s", "damping_1_s", "friction.mu", "friction.eps_v_m_s") at once.
  BodyVertexDamping(BodyVertexContact barrier, Points point_velocity_W_m_s,
                    double damping_1_s = kDefaultContactDamping_1_s,
                    FrictionParameters friction = {});

  /// Adds the damping + friction force on the nodes (3 #V, N) at cloth positions x (3 #V, m)
  /// and velocities v (3 #V, m/s) to `f` (3 #V). Throws InvalidInput for wrong sizes or a
  /// non-finite x, SimulationError for an inadmissible x (BodyVertexContact::active_pairs).
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f) const;
  /// Appends dF/dv (3 #V square, N s/m): one symmetric NSD 9 x 9 block per pair.
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const;
  /// The reaction on the body points, N (P x 3): -f of every pair at its point.
  Points point_forces_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v) const;

  /// The two above with the barrier's active pairs at x already computed
  /// (BodyVertexContact::active_pairs), so one model evaluation finds them once.
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v,
                 const std::vector<BodyVertexPair>& pairs, Eigen::Ref<Eigen::VectorXd> f) const;
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      const std::vector<BodyVertexPair>& pairs, Triplets& jac) const;

  const BodyVertexContact& barrier() const { return barrier_; }
  const Points& point_velocity_W_m_s() const { return vp_; }  ///< P x 3 or 0 x 3, m/s
  double damping_1_s() const { return c_; }
  const FrictionParameters& friction() const { return friction_; }

 private:
  // One pass over `pairs`; each non-null output is accumulated (f: 3 #V doubles).
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& v,
                const std::vector<BodyVertexPair>& pairs, double* f, Points* point_f,
                Triplets* jv) const;
  void check_sizes(const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& v) const;

  BodyVertexContact barrier_;
  Points vp_;
  double c_;
  FrictionParameters friction_;
};

}  // namespace fabricdrape
