// See body_edge_damping.hpp.
#include "fabricdrape/contact/body_edge_damping.hpp"

#include <string>

#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/pair_dissipation.hpp"

namespace fabricdrape {

BodyEdgeDamping::BodyEdgeDamping(const BodyEdgeContact& barrier, Points point_velocity,
                                 double damping_1_s, FrictionParameters friction)
    : barrier_(barrier), vp_(std::move(point_velocity)), c_(damping_1_s), friction_(friction) {
  ViolationList vl("BodyEdgeDamping");
  check_body_dissipation_inputs(vl, vp_, barrier_.num_points(), c_, friction_);
  vl.throw_if_any();
}

void BodyEdgeDamping::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& v,
                               const std::vector<BodyEdgePair>& pairs, double* f, Points* point_f,
                               Triplets* jv) const {
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(barrier_.num_nodes());
  if (x.size() != n3 || v.size() != n3)
    throw InvalidInput("BodyEdgeDamping", {{"x, v", "sizes " + std::to_string(x.size()) + ", " +
                                                        std::to_string(v.size()),
                                            "must be 3 #V = " + std::to_string(n3)}});
  const double dhat = barrier_.dhat_m(), mu = friction_.mu, eps = friction_.eps_v_m_s;
  if (c_ == 0.0 && mu == 0.0) return;
  const Eigen::MatrixX2i& E = barrier_.cloth_edges();
  const Eigen::MatrixX2i& Q = barrier_.body_edges();
  const Points& P = barrier_.points_W_m();
  const bool moving = vp_.rows() != 0;
  for (const BodyEdgePair& pr : pairs) {
    const int nodes[2] = {E(pr.cloth_edge, 0), E(pr.cloth_edge, 1)};
    const int ends[2] = {Q(pr.body_edge, 0), Q(pr.body_edge, 1)};
    const Eigen::Vector3d A0 = x.segment<3>(3 * nodes[0]), A1 = x.segment<3>(3 * nodes[1]);
    const Eigen::Vector3d B0 = P.row(ends[0]).transpose(), B1 = P.row(ends[1]).transpose();
    const auto [s, t] = segment_closest_parameters(A0, A1, B0, B1);
    const Eigen::Vector3d r = (B0 + t * (B1 - B0)) - (A0 + s * (A1 - A0));
    const double d = r.norm();
    if (!(d > 0.0)) continue;  // not for an active pair (gap > 0, thickness >= 0)
    const Eigen::Vector3d nrm = r / d;
    const double alpha[2] = {1.0 - s, s}, tau[2] = {1.0 - t, t};
    Eigen::Vector3d u = alpha[0] * v.segment<3>(3 * nodes[0]) + alpha[1] * v.segment<3>(3 * nodes[1]);
    if (moving) u -= tau[0] * vp_.row(ends[0]).transpose() + tau[1] * vp_.row(ends[1]).transpose();
    const double cw = c_ * pr.weight_kg * pr.mollifier * contact_damping_weight(pr.gap_m / dhat);
    const PairDissipation pd =
        pair_dissipation(u, nrm, cw, mu * pr.normal_force_N, eps, jv != nullptr);
    if (f)
      for (int k = 0; k < 2; ++k) Eigen::Map<Eigen::Vector3d>(f + 3 * nodes[k]) += alpha[k] * pd.force_N;
    if (point_f)
      for (int k = 0; k < 2; ++k) point_f->row(ends[k]) -= tau[k] * pd.force_N.transpose();
    if (!jv) continue;
    Eigen::Matrix<double, 6, 6> J;
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) J.block<3, 3>(3 * a, 3 * b) = (alpha[a] * alpha[b]) * pd.dforce_du;
    append_node_blocks<2>(J, nodes, *jv);
  }
}

void BodyEdgeDamping::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                const std::vector<BodyEdgePair>& pairs,
                                Eigen::Ref<Eigen::VectorXd> f) const {
  if (f.size() != x.size())
    throw InvalidInput("BodyEdgeDamping", {{"f", "size " + std::to_string(f.size()),
                                            "must have the size of x, " + std::to_string(x.size())}});
  Eigen::VectorXd tmp = Eigen::VectorXd::Zero(x.size());
  evaluate(x, v, pairs, tmp.data(), nullptr, nullptr);
  f += tmp;
}

void BodyEdgeDamping::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& v,
                                     const std::vector<BodyEdgePair>& pairs, Triplets& jac) const {
  evaluate(x, v, pairs, nullptr, nullptr, &jac);
}

BodyEdgeDamping::Points BodyEdgeDamping::point_forces_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                        const Eigen::Ref<const Eigen::VectorXd>& v,
                                                        const std::vector<BodyEdgePair>& pairs) const {
  Points out = Points::Zero(barrier_.num_points(), 3);
  evaluate(x, v, pairs, nullptr, &out, nullptr);
  return out;
}

}  // namespace fabricdrape
