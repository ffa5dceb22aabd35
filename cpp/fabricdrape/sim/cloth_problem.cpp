#include "fabricdrape/sim/cloth_problem.hpp"

namespace fabricdrape {

ClothProblem::ClothProblem(const Scene& scene, SimTK::State state)
    : scene_(scene), work_(state), accepted_(std::move(state)) {
  const Eigen::VectorXd& m = scene_.model().masses_kg();
  masses3_.resize(3 * m.size());
  for (Eigen::Index i = 0; i < m.size(); ++i) masses3_.segment<3>(3 * i).setConstant(m(i));
}

Eigen::Index ClothProblem::num_dofs() const { return masses3_.size(); }
Eigen::VectorXd ClothProblem::masses_kg() const { return masses3_; }

bool ClothProblem::load(SimTK::State& s, double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (!x.allFinite() || !v.allFinite()) return false;
  s.setTime(t);
  scene_.system().prescribe(s);  // obstacle poses follow time (realizes to Position)
  scene_.cloth().set_state(s, x, v);
  scene_.system().realize(s, SimTK::Stage::Velocity);
  return scene_.cloth().admissible(s);
}

ForceStatus ClothProblem::forces(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::VectorXd> F) {
  if (!load(work_, t, x, v)) {
    ++inadmissible_;
    return ForceStatus::inadmissible;
  }
  scene_.system().realize(work_, SimTK::Stage::Acceleration);
  F = scene_.cloth().forces(work_);
  return F.allFinite() ? ForceStatus::ok : ForceStatus::inadmissible;
}

ForceStatus ClothProblem::force_jacobians(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                          const Eigen::Ref<const Eigen::VectorXd>& v,
                                          Eigen::SparseMatrix<double>& K,
                                          Eigen::SparseMatrix<double>& C) {
  if (!load(work_, t, x, v)) {
    ++inadmissible_;
    return ForceStatus::inadmissible;
  }
  scene_.cloth().calc_jacobians(work_, K_, C_);
  jacobian_contacts_ = contact_set(work_);
  const Eigen::Index n = num_dofs();
  K.resize(n, n);
  C.resize(n, n);
  K.setFromTriplets(K_.begin(), K_.end());
  C.setFromTriplets(C_.begin(), C_.end());
  // Friction and the damping's position dependence make K and C slightly non-symmetric.
  // The Newton matrix only has to approximate the true one (the residual is exact), and the
  // symmetric part keeps the reduced system for a symmetric LDL^T, measured several times
  // cheaper than sparse LU, so the Jacobians are symmetrised.
  const Eigen::SparseMatrix<double> Kt = K.transpose(), Ct = C.transpose();
  K = 0.5 * (K + Kt);
  C = 0.5 * (C + Ct);
  return ForceStatus::ok;
}

void ClothProblem::on_step_accepted(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& v) {
  // Stored, not realized: realizing every accepted state would cost a force evaluation.
  accepted_.setTime(t);
  scene_.cloth().set_state(accepted_, x, v);
  if (scene_.num_obstacles() == 0) return;
  load(work_, t, x, v);
  stale_ = contact_set(work_) != jacobian_contacts_;
}

std::vector<char> ClothProblem::contact_set(const SimTK::State& s) const {
  const ClothSubsystem& cloth = scene_.cloth();
  const int nodes = cloth.model().num_nodes();
  const std::vector<PosedObstacle> obst = cloth.posed_obstacles(s);
  std::vector<char> set(static_cast<size_t>(nodes) * obst.size(), 0);
  std::vector<NodeContact> cs;
  cloth.model().barrier(obst).contacts(cloth.positions(s), cs);
  for (const NodeContact& c : cs) set[static_cast<size_t>(c.node) * obst.size() + c.obstacle] = 1;
  return set;
}

}  // namespace fabricdrape
