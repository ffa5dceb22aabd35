// Normal damping and regularised Coulomb friction of one contact pair at its closest points,
// and its derivative in the relative velocity: the shared formula of the body-vertex pairs
// (body_vertex_damping.hpp) and the self-contact pairs (self_contact_damping.hpp), whose
// headers derive it.
//
//   f = -cw (n . u) n - muN f1(|u_t|)/|u_t| u_t,   u_t = (I - n n^T) u,
//   D = df/du = -cw n n^T - muN (g P_t + g'(y) y uh uh^T),  g = f1(y)/y, y = |u_t|,
//
// with the IPC friction mollifier f1 (Li et al. 2020, sec. 5; friction.hpp). D is symmetric
// and negative semi-definite; its uh term vanishes at y = 0.
#pragma once

#include <Eigen/Core>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/friction.hpp"

namespace fabricdrape {

struct PairDissipation {
  Eigen::Vector3d force_N;      ///< f on the first primitive's closest point, N
  Eigen::Matrix3d dforce_du;    ///< df/du, N s/m (only when asked for; else unspecified)
};

/// `u`: relative velocity of the closest points (first minus second), m/s; `n`: unit normal
/// from the second to the first; `cw`: normal damping coefficient c w w(s), kg/s, >= 0;
/// `mu_N`: mu times the pair's barrier normal force, N, >= 0; `eps_v_m_s`: the friction
/// mollifier speed, > 0. `want_jacobian`: also fill dforce_du.
PairDissipation pair_dissipation(const Eigen::Vector3d& u, const Eigen::Vector3d& n, double cw,
                                 double mu_N, double eps_v_m_s, bool want_jacobian);

/// Adds to `vl` the violations among a body-pair dissipation's inputs: the body points'
/// velocities (P x 3, m/s: one row per point or none, finite; "point_velocity_W_m_s"), c
/// ("damping_1_s", 1/s, >= 0), mu ("friction.mu", >= 0) and eps_v ("friction.eps_v_m_s",
/// m/s, > 0). Shared by BodyVertexDamping and BodyEdgeDamping.
void check_body_dissipation_inputs(ViolationList& vl,
                                   const Eigen::Matrix<double, Eigen::Dynamic, 3>& point_velocity,
                                   int num_points, double damping_1_s,
                                   const FrictionParameters& friction);

}  // namespace fabricdrape
