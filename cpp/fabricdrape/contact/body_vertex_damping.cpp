#include "fabricdrape/contact/body_vertex_damping.hpp"

#include <cmath>
#include <string>

#include "fabricdrape/collision/point_triangle.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/pair_dissipation.hpp"

namespace fabricdrape {
namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;

}  // namespace

BodyVertexDamping::BodyVertexDamping(BodyVertexContact barrier, Points point_velocity,
                                     double damping_1_s, FrictionParameters friction)
    : barrier_(std::move(barrier)), vp_(std::move(point_velocity)), c_(damping_1_s),
      friction_(friction) {
  ViolationList vl("BodyVertexDamping");
  check_body_dissipation_inputs(vl, vp_, barrier_.num_points(), c_, friction_);
  vl.throw_if_any();
}

void BodyVertexDamping::check_sizes(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& v) const {
  ViolationList vl("BodyVertexDamping");
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(barrier_.num_nodes());
  if (x.size() != n)
    vl.add("x", "size " + std::to_string(x.size()), "must have size 3 #V = " + std::to_string(n));
  if (v.size() != n)
    vl.add("v", "size " + std::to_string(v.size()), "must have size 3 #V = " + std::to_string(n));
  vl.throw_if_any();
}

void BodyVertexDamping::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 const std::vector<BodyVertexPair>& pairs, double* f,
                                 Points* point_f, Triplets* jv) const {
  check_sizes(x, v);
  const double dhat = barrier_.dhat_m(), mu = friction_.mu, eps = friction_.eps_v_m_s;
  if (c_ == 0.0 && mu == 0.0) return;
  const Eigen::MatrixX3i& F = barrier_.triangles();
  const bool moving = vp_.rows() != 0;
  for (const BodyVertexPair& pr : pairs) {
    const int nodes[3] = {F(pr.triangle, 0), F(pr.triangle, 1), F(pr.triangle, 2)};
    const Eigen::Vector3d P = barrier_.points_W_m().row(pr.point).transpose();
    const PointTriangleClosest cl = closest_point_on_triangle(
        P, x.segment<3>(3 * nodes[0]), x.segment<3>(3 * nodes[1]), x.segment<3>(3 * nodes[2]));
    const Eigen::Vector3d& beta = cl.barycentric;
    const Eigen::Vector3d r = P - cl.point;
    const double d = r.norm();
    if (!(d > 0.0)) continue;  // cannot happen for an active pair (gap > 0, thickness >= 0)
    const Eigen::Vector3d n = r / d;
    Eigen::Vector3d u = beta[0] * v.segment<3>(3 * nodes[0]) + beta[1] * v.segment<3>(3 * nodes[1]) +
                        beta[2] * v.segment<3>(3 * nodes[2]);
    if (moving) u -= vp_.row(pr.point).transpose();
    // Normal damping, contact_damping.hpp with the triangle's mass share w_T; friction,
    // friction.cpp's regularised Coulomb (Li et al. 2020, sec. 5) on u_t.
    const double cw = c_ * pr.weight_kg * contact_damping_weight(pr.gap_m / dhat);
    const PairDissipation pd = pair_dissipation(u, n, cw, mu * pr.normal_force_N, eps, jv != nullptr);
    const Eigen::Vector3d& fq = pd.force_N;
    if (f)
      for (int k = 0; k < 3; ++k) Eigen::Map<Eigen::Vector3d>(f + 3 * nodes[k]) += beta[k] * fq;
    if (point_f) point_f->row(pr.point) -= fq.transpose();
    if (!jv) continue;
    const Eigen::Matrix3d& D = pd.dforce_du;
    // du/dv_j = beta_j I and f_k = beta_k f: block (k, j) = beta_k beta_j D.
    Matrix9d J;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) J.block<3, 3>(3 * a, 3 * b) = (beta[a] * beta[b]) * D;
    append_node_blocks<3>(J, nodes, *jv);
  }
}

void BodyVertexDamping::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& v,
                                  Eigen::Ref<Eigen::VectorXd> f) const {
  check_sizes(x, v);
  std::vector<BodyVertexPair> pairs;
  barrier_.active_pairs(x, pairs);
  add_force(x, v, pairs, f);
}

void BodyVertexDamping::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& v,
                                  const std::vector<BodyVertexPair>& pairs,
                                  Eigen::Ref<Eigen::VectorXd> f) const {
  if (f.size() != x.size())
    throw InvalidInput("BodyVertexDamping",
                       {{"f", "size " + std::to_string(f.size()),
                         "must have the size of x, " + std::to_string(x.size())}});
  if (f.innerStride() == 1) {
    evaluate(x, v, pairs, f.data(), nullptr, nullptr);
  } else {
    Eigen::VectorXd tmp = Eigen::VectorXd::Zero(x.size());
    evaluate(x, v, pairs, tmp.data(), nullptr, nullptr);
    f += tmp;
  }
}

void BodyVertexDamping::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& v,
                                       Triplets& jac) const {
  check_sizes(x, v);
  std::vector<BodyVertexPair> pairs;
  barrier_.active_pairs(x, pairs);
  evaluate(x, v, pairs, nullptr, nullptr, &jac);
}

void BodyVertexDamping::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& v,
                                       const std::vector<BodyVertexPair>& pairs,
                                       Triplets& jac) const {
  evaluate(x, v, pairs, nullptr, nullptr, &jac);
}

BodyVertexDamping::Points BodyVertexDamping::point_forces_N(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v) const {
  check_sizes(x, v);
  std::vector<BodyVertexPair> pairs;
  barrier_.active_pairs(x, pairs);
  Points out = Points::Zero(barrier_.num_points(), 3);
  evaluate(x, v, pairs, nullptr, &out, nullptr);
  return out;
}

}  // namespace fabricdrape
