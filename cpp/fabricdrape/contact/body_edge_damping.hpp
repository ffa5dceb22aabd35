// Dissipation of the body-edge / cloth-edge contact pairs: normal damping and regularised
// Coulomb friction, as the body-vertex pairs have (body_vertex_damping.hpp).
//
// Why. BodyEdgeContact (body_edge_contact.hpp) is a log barrier, purely conservative: a
// cloth edge held on a body edge by it rings at the barrier's frequency, which the
// integrator must then resolve. Measured on the default shawl to rest (2026-12-18): with
// the undamped edge pairs 25,543 steps to rest at 7.8 s simulated (1,194 s wall, CI); with
// this damping 5,430 steps to rest at 3.5 s (349 s wall, another job on the other core);
// 10,456 steps to 5.1 s before the edge pairs existed.
//
// Per pair (cloth edge e = (a0, a1), body edge q = (b0, b1)), with (s, t) the parameters of
// the closest points (segment_closest_parameters, primitive_distance.hpp), the cloth's
// contact point xc = (1 - s) x_a0 + s x_a1, the body's xb = (1 - t) p_b0 + t p_b1,
// n = (xb - xc)/|xb - xc| the unit normal from the cloth to the body, and the relative
// velocity of the cloth's contact point
//
//   u = (1 - s) v_a0 + s v_a1 - ((1 - t) v_b0 + t v_b1),
//
// the force on the cloth's contact point is pair_dissipation.hpp's
//
//   f = -c w m w(g) (n . u) n  -  mu N f1(|u_t|)/|u_t| u_t,
//
// with w the cloth edge's mass share, m the pair's mollifier (BodyEdgePair::mollifier, so the
// damping fades with the barrier as the edges turn parallel), w(g) = (1 - (g/dhat)^4)^2 and
// N = BodyEdgePair::normal_force_N. f is spread on the two nodes as (1 - s) f and s f, and -f
// acts on the body edge's ends as (1 - t) and t of it. Dissipative: the pair's power is
// u . f <= 0. As in body_vertex_damping.hpp, n, (s, t), N and the weights are lagged in x:
// only dF/dv is provided, the 6 x 6 block (alpha alpha^T) (x) D with alpha = (1 - s, s) and
// D = df/du (symmetric, negative semi-definite), inside the mesh's 1-ring pattern.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fabricdrape/contact/body_edge_contact.hpp"
#include "fabricdrape/contact/contact_damping.hpp"
#include "fabricdrape/contact/friction.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Normal damping and friction of the active pairs of one BodyEdgeContact. Immutable.
class BodyEdgeDamping {
 public:
  using Points = BodyEdgeContact::Points;

  /// `barrier`: the pairs' barrier; `point_velocity_W_m_s`: P x 3 world velocities of its
  /// points, m/s, finite; 0 rows: every point at rest. `damping_1_s`: c, 1/s, >= 0;
  /// `friction`: mu >= 0, eps_v > 0 (m/s). Throws InvalidInput naming every bad input.
  BodyEdgeDamping(const BodyEdgeContact& barrier, Points point_velocity_W_m_s,
                  double damping_1_s = kDefaultContactDamping_1_s, FrictionParameters friction = {});

  /// Adds the damping + friction force on the nodes (3 #V, N) at x (3 #V, m), v (3 #V, m/s),
  /// for the barrier's active pairs at x (BodyEdgeContact::active_pairs), to `f` (3 #V).
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                 const std::vector<BodyEdgePair>& pairs, Eigen::Ref<Eigen::VectorXd> f) const;
  /// Appends dF/dv (3 #V square, N s/m): one symmetric NSD 6 x 6 block per pair.
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      const std::vector<BodyEdgePair>& pairs, Triplets& jac) const;
  /// The reaction on the body points, N (P x 3): -f of every pair on its body edge's ends.
  Points point_forces_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v,
                        const std::vector<BodyEdgePair>& pairs) const;

 private:
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
                const std::vector<BodyEdgePair>& pairs, double* f, Points* point_f,
                Triplets* jv) const;

  const BodyEdgeContact& barrier_;  // outlives this object (callers build both per evaluation)
  Points vp_;
  double c_;
  FrictionParameters friction_;
};

}  // namespace fabricdrape
