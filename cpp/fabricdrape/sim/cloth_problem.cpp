#include "fabricdrape/sim/cloth_problem.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/self_contact_work.hpp"
#include "fabricdrape/sim/outside_entries.hpp"

namespace fabricdrape {

ClothProblem::ClothProblem(const Scene& scene, SimTK::State state, double energy_growth_limit)
    : scene_(scene), work_(state), accepted_(std::move(state)), pattern_(scene.model().mesh()),
      membrane_assembly_(scene.model().membrane(), pattern_),
      energy_growth_limit_(energy_growth_limit) {
  if (!(std::isfinite(energy_growth_limit) && energy_growth_limit >= 0))
    throw InvalidInput("ClothProblem", {{"energy_growth_limit", format_number(energy_growth_limit),
                                         "must be finite and >= 0 (0 = off)"}});
  last_accepted_t_ = accepted_.getTime();
  accepted_x_ = scene_.cloth().positions(accepted_);
  accepted_v_ = scene_.cloth().velocities(accepted_);
  {
    SimTK::State s0 = accepted_;
    scene_.system().realize(s0, SimTK::Stage::Velocity);
    accepted_obstacles_ = scene_.cloth().posed_obstacles(s0);
  }
  const Eigen::VectorXd& m = scene_.model().masses_kg();
  masses3_.resize(3 * m.size());
  for (Eigen::Index i = 0; i < m.size(); ++i) masses3_.segment<3>(3 * i).setConstant(m(i));
  floor_J_ = m.sum() * scene_.model().options().gravity_m_s2.norm() * kEnergyGuardFloorHeight_m;
}

Eigen::Index ClothProblem::num_dofs() const { return masses3_.size(); }
Eigen::VectorXd ClothProblem::masses_kg() const { return masses3_; }

bool ClothProblem::load(SimTK::State& s, double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v, bool check_self) {
  if (!x.allFinite() || !v.allFinite()) return false;
  s.setTime(t);
  scene_.system().prescribe(s);  // obstacle poses follow time (realizes to Position)
  scene_.cloth().set_state(s, x, v);
  scene_.system().realize(s, SimTK::Stage::Velocity);
  return scene_.cloth().admissible(s, check_self);
}

ForceStatus ClothProblem::refuse(std::string why) {
  ++inadmissible_;
  last_refusal_ = std::move(why);
  return ForceStatus::inadmissible;
}

namespace {
constexpr const char* kOutside =
    "a node within an obstacle's contact offset, a cloth or body-vertex gap <= 0, or a "
    "non-finite value";

}  // namespace

bool ClothProblem::admissible(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& v) {
  try {
    // The self-contact pairs are left to the continuous collision detection below: from an
    // admissible accepted state, a path it clears ends with every cloth pair's gap > 0
    // (ccd.hpp), so a separate narrow phase at x would only repeat it.
    if (!load(work_, t, x, v, false)) {
      refuse(kOutside);
      return false;
    }
    if (scene_.model().path_admissible(accepted_x_, x, accepted_obstacles_,
                                       scene_.cloth().posed_obstacles(work_),
                                       scene_.cloth().self_candidate_cache(work_),
                                       scene_.cloth().lanes()))
      return energy_admissible(x, v);
  } catch (const SimulationError& e) {
    refuse(e.what());
    return false;
  }
  // Named only here, on refusal: the checks run once more to find which pair stopped it.
  const std::string which =
      scene_.model().path_refusal(accepted_x_, x, accepted_obstacles_,
                                  scene_.cloth().posed_obstacles(work_),
                                  scene_.cloth().self_candidate_cache(work_));
  refuse("the straight path from the last accepted state passes through an obstacle or "
         "the cloth (continuous collision detection" + (which.empty() ? "" : ": " + which) + ")");
  ++ccd_refusals_;
  return false;
}

double ClothProblem::safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                   const Eigen::Ref<const Eigen::VectorXd>& x1) {
  if (!x0.allFinite() || !x1.allFinite()) return 0.0;
  if (!scene_.model().self_contact()) return 1.0;
  // The cloth's own pairs only, the barrier that stops most predictors (Example 1 with
  // self-collision: 96 of 115 refused predictors); the obstacles are not traced, and a
  // start they refuse falls back to x0 (admissible_newton.cpp).
  try {
    return scene_.model().self_safe_fraction(x0, x1, scene_.cloth().self_candidate_cache(work_),
                                             nullptr, scene_.cloth().lanes());
  } catch (const SimulationError&) {
    return 0.0;  // x0 itself has a pair within the thickness: no part of the path is known safe
  }
}

namespace {
bool at_rest(const std::vector<PosedObstacle>& obstacles) {
  for (const PosedObstacle& o : obstacles)
    if (!o.linear_velocity_m_s().isZero(0.0) || !o.angular_velocity_rad_s().isZero(0.0))
      return false;
  return true;
}
}  // namespace

double ClothProblem::total_energy_J(const SimTK::State& s,
                                    const std::vector<PosedObstacle>& obstacles,
                                    const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                    double& scale_J) const {
  const SelfContactCandidateCache* cache = scene_.cloth().self_candidate_cache(s);
  const ClothEnergies e =
      scene_.model().energies(x, obstacles, cache ? &cache->near.pairs : nullptr,
                              scene_.cloth().lanes());
  const double kinetic_J = 0.5 * v.cwiseProduct(masses3_).dot(v);
  scale_J = kinetic_J + e.membrane_J + e.bending_J + std::abs(e.contact_J) +
            std::abs(e.self_contact_J) + floor_J_;
  return kinetic_J + e.total_J();
}

bool ClothProblem::energy_admissible(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (energy_growth_limit_ == 0.0 || !at_rest(accepted_obstacles_)) return true;
  const std::vector<PosedObstacle> obstacles = scene_.cloth().posed_obstacles(work_);
  if (!at_rest(obstacles)) return true;
  const double e_trial = total_energy_J(work_, obstacles, x, v, trial_scale_J_);
  if (!std::isfinite(accepted_energy_J_)) {  // not known yet: E at the accepted state
    SimTK::State s = accepted_;  // (accepted_ holds x and v; its prescribed poses may be old)
    load(s, last_accepted_t_, accepted_x_, accepted_v_, false);
    accepted_energy_J_ =
        total_energy_J(s, accepted_obstacles_, accepted_x_, accepted_v_, accepted_scale_J_);
  }
  const double allowed_J = energy_growth_limit_ * accepted_scale_J_;
  if (e_trial - accepted_energy_J_ > allowed_J) {
    ++energy_refusals_;
    refuse("energy guard: the total energy would grow by " +
           format_number(e_trial - accepted_energy_J_, 4) + " J in one step (from " +
           format_number(accepted_energy_J_, 6) + " to " + format_number(e_trial, 6) +
           " J), more than energy_growth_limit x scale = " + format_number(allowed_J, 4) +
           " J; with every obstacle at rest no step may add energy");
    return false;
  }
  trial_energy_J_ = e_trial;
  trial_x_ = x;
  trial_v_ = v;
  return true;
}

ForceStatus ClothProblem::forces(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::Ref<Eigen::VectorXd> F) {
  try {
    // The self-contact pairs are checked by the force evaluation itself (it throws at a gap
    // <= 0): one narrow phase instead of two; measured 8 % of Example 1 with self-collision
    // in the separate check.
    if (!load(work_, t, x, v, false)) return refuse(kOutside);
    scene_.system().realize(work_, SimTK::Stage::Acceleration);
    F = scene_.cloth().forces(work_);
  } catch (const SimulationError& e) {
    return refuse(e.what());
  }
  return F.allFinite() ? ForceStatus::ok : refuse("non-finite forces");
}

ForceStatus ClothProblem::force_jacobians(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                          const Eigen::Ref<const Eigen::VectorXd>& v,
                                          Eigen::SparseMatrix<double>& K,
                                          Eigen::SparseMatrix<double>& C) {
  try {
    return assemble_jacobians(t, x, v, K, C);
  } catch (const SimulationError& e) {
    return refuse(e.what());
  }
}

ForceStatus ClothProblem::assemble_jacobians(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                             const Eigen::Ref<const Eigen::VectorXd>& v,
                                             Eigen::SparseMatrix<double>& K,
                                             Eigen::SparseMatrix<double>& C) {
  if (!load(work_, t, x, v, false)) return refuse(kOutside);  // self pairs: as in forces()
  // The integrators only need a Newton matrix (JacobianKind::newton: SPD and sparse).
  // The membrane's terms go straight into the block pattern (MembraneAssembly): measured on
  // Example 1's 50 x 50 cloth, one Newton Jacobian took 37-40 ms through triplets and
  // 24 ms this way (membrane 12 ms of it, bending's node blocks 9-10 ms).
  // Friction and the damping's position dependence make K and C slightly non-symmetric.
  // The Newton matrix only has to approximate the true one (the residual is exact), and the
  // symmetric part keeps the reduced system for a symmetric LDL^T, measured several times
  // cheaper than sparse LU, so the Jacobians are symmetrised. Both go straight into the
  // mesh's fixed block pattern (block_pattern.hpp); a triplet out of range (not expected)
  // falls back to the general assembly.
  // Self-contact pairs couple nodes outside the 1-ring: those entries come back in
  // outside_ and are added as a small symmetric sparse matrix (the Newton matrix's pattern
  // then changes with the pairs, and the factorisation redoes its analysis).
  // The membrane's terms (written into K and C) and the other terms' triplets are made
  // side by side when the cloth has a helper thread (ClothSubsystem::set_threads), and
  // the triplets are added after the membrane's blocks either way.
  outside_.clear();
  outside_C_.clear();
  pattern_.set_zero(K);
  pattern_.set_zero(C);
  const ClothModel& model = scene_.model();
  // The self-contact pairs' Hessian shared out (self_contact_work.hpp): the helper joins it
  // when done with the membrane's blocks, the caller when it reaches the pairs.
  std::optional<SelfContactWork> self_hessian;
  if (model.self_contact() && !model.self_contact_dissipation()) {
    const SelfContactCandidateCache* cache = scene_.cloth().self_candidate_cache(work_);
    if (cache)
      self_hessian.emplace(*model.self_contact(), x, cache->near.pairs,
                           SelfContactWork::What::hessian, true);
  }
  const auto membrane = [&] {
    // The strain-rate damping enters through its velocity Jacobian only: its position
    // Jacobian Dx (the damping force's change with geometry at the current strain rates) is
    // non-symmetric and indefinite, and its symmetric part made the Newton matrix worse, not
    // better. Measured on Example 1 (50 x 50, no self-collision): the first 0.4 s took 566
    // steps and 172 Newton failures with Dx, 291 and 81 without (the full 2 s, 1,982 against
    // 1,840 steps, is within the spread of whole runs, docs/engine.md). The residual is exact
    // either way.
    membrane_assembly_.add(x, v, model.options().damping.membrane_beta_s, true, false, K, C,
                           &model.air_drag());
    if (self_hessian) self_hessian->work();
  };
  const auto others = [&] {
    scene_.cloth().calc_jacobians(work_, K_, C_, JacobianKind::newton_without_membrane,
                                  self_hessian ? &*self_hessian : nullptr);
    jacobian_contact_stiffness_ = contact_stiffness(work_);
  };
  run_pair(scene_.cloth().lanes(), others, membrane);
  if (pattern_.add(K_, K, K_cache_, &outside_) && pattern_.add(C_, C, C_cache_, &outside_C_)) {
    // Two passes over 150,000 values each at 50 x 50 nodes, side by side.
    run_pair(scene_.cloth().lanes(), [&] { pattern_.symmetrize(K); },
             [&] { pattern_.symmetrize(C); });
    // The self-contact pairs' stiffness, damping and friction, on one pattern for K and C.
    // Blocks of pairs that have left stay as explicit zeros (sticky_blocks.hpp), so the
    // pattern, and with it the factorisation's analysis, changes less often.
    sticky_.keep(outside_, outside_C_, static_cast<int>(num_dofs() / 3));
    add_outside_entries(outside_, outside_C_, K, C);
    return ForceStatus::ok;
  }
  scene_.cloth().calc_jacobians(work_, K_, C_, JacobianKind::newton);
  const Eigen::Index n = num_dofs();
  K.resize(n, n);
  C.resize(n, n);
  K.setFromTriplets(K_.begin(), K_.end());
  C.setFromTriplets(C_.begin(), C_.end());
  const Eigen::SparseMatrix<double> Kt = K.transpose(), Ct = C.transpose();
  K = 0.5 * (K + Kt);
  C = 0.5 * (C + Ct);
  return ForceStatus::ok;
}

SelfContactUpkeep ClothProblem::self_contact_upkeep() const {
  const SelfContactUpkeep a = scene_.cloth().self_contact_upkeep(work_);
  const SelfContactUpkeep b = scene_.cloth().self_contact_upkeep(accepted_);
  return {a.rebuilds + b.rebuilds, a.swaps + b.swaps, a.near_refreshes + b.near_refreshes};
}

void ClothProblem::on_step_accepted(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& v) {
  // Stored, not realized: realizing every accepted state would cost a force evaluation.
  accepted_.setTime(t);
  scene_.cloth().set_state(accepted_, x, v);
  accepted_x_ = x;
  accepted_v_ = v;
  // The accepted state is the last converged trial the guard saw (CVODE accepts the
  // iterate it checked); anything else is recomputed at the next trial.
  if (energy_growth_limit_ > 0 && trial_x_.size() == x.size() && trial_x_ == x && trial_v_ == v) {
    accepted_energy_J_ = trial_energy_J_;
    accepted_scale_J_ = trial_scale_J_;
  } else {
    accepted_energy_J_ = std::numeric_limits<double>::quiet_NaN();
  }
  if (scene_.num_obstacles() == 0) {
    last_accepted_t_ = t;
    return;
  }
  load(work_, t, x, v, false);  // accepted: already checked
  accepted_obstacles_ = scene_.cloth().posed_obstacles(work_);
  const double h = t - last_accepted_t_;
  last_accepted_t_ = t;
  stale_ = stiffness_changed(contact_stiffness(work_), h);
}

bool ClothProblem::stiffness_changed(const std::vector<double>& k, double h) const {
  // Only a Jacobian that is too STIFF is dangerous. CVODE's Newton iteration stops on the
  // size of its corrections (CVODE 6.4 User Guide, sec. 2.1), and a matrix much stiffer than
  // the truth along a contact that has loosened makes those corrections small from the
  // first iteration, so a wrong iterate passes the test. A matrix too soft (a contact that
  // has tightened, a node that has just arrived) makes the corrections overshoot, which the
  // same test sees as slow convergence or divergence, and CVODE then re-evaluates the
  // Jacobian itself. How much too stiff matters is set by the Newton matrix
  // M - gamma C - gamma^2 K (gamma <= h): along a node whose evaluated stiffness exceeds
  // today's by dk, the simplified Newton iteration contracts by at most
  // rho = dk h^2 / (m + dk h^2) per iteration; it is stale when dk h^2 > m_i (rho > 1/2).
  // Measured on the seed's Example 1 (50 x 50 nodes, 0.3 s): renewing at dk h^2 > m took
  // 385 steps and 211 Jacobians, at > 4 m 215 steps and 123 Jacobians, never 192 and 103,
  // but with 4 m a 13 x 13 cloth on a sphere no longer came to rest in 8 s (RMS speed
  // 3.2 mm/s, a net force of 1.5 node weights), so the looser Newton matrix does leave wrong
  // iterates behind; renewing on every change of the contact set cost a Jacobian on most
  // steps.
  if (k.size() != jacobian_contact_stiffness_.size()) return true;
  const Eigen::VectorXd& m = scene_.model().masses_kg();
  const size_t per_node = m.size() > 0 ? k.size() / static_cast<size_t>(m.size()) : 1;
  for (size_t i = 0; i < k.size(); ++i) {
    const double dk = jacobian_contact_stiffness_[i] - k[i];
    if (dk * h * h > kStaleContactStiffnessRatio * m(static_cast<Eigen::Index>(i / per_node)))
      return true;
  }
  return false;
}

std::vector<double> ClothProblem::contact_stiffness(const SimTK::State& s) const {
  const ClothSubsystem& cloth = scene_.cloth();
  const int nodes = cloth.model().num_nodes();
  const std::vector<PosedObstacle> obst = cloth.posed_obstacles(s);
  std::vector<double> k(static_cast<size_t>(nodes) * obst.size(), 0.0);
  std::vector<NodeContact> cs;
  cloth.model().barrier(obst).contacts(cloth.positions(s), cs);
  for (const NodeContact& c : cs)
    k[static_cast<size_t>(c.node) * obst.size() + c.obstacle] = -c.dN_dgap_N_m;
  // Body vertices on cloth triangles: each pair's normal stiffness kappa w b''(gap), shared
  // by the triangle's three nodes (a heuristic share: only its changes matter here).
  std::vector<BodyVertexPair> pairs;
  const Eigen::VectorXd x = cloth.positions(s);
  for (const ClothModel::BodyVertexBarrier& bv : cloth.model().body_vertex_barriers(obst)) {
    bv.barrier.active_pairs(x, pairs);
    for (const BodyVertexPair& p : pairs) {
      const double kp = bv.barrier.kappa_1_s2() * p.weight_kg *
                        ipc_barrier_d2(p.gap_m, bv.barrier.dhat_m()) / 3.0;
      for (int c = 0; c < 3; ++c)
        k[static_cast<size_t>(cloth.model().mesh().triangles()(p.triangle, c)) * obst.size() +
          static_cast<size_t>(bv.obstacle)] += kp;
    }
    // Body edges on cloth edges: kappa w m b''(gap), shared by the edge's two nodes.
    std::vector<BodyEdgePair> edge_pairs;
    bv.edges.active_pairs(x, edge_pairs);
    for (const BodyEdgePair& p : edge_pairs) {
      const double kp = bv.edges.kappa_1_s2() * p.weight_kg * p.mollifier *
                        ipc_barrier_d2(p.gap_m, bv.edges.dhat_m()) / 2.0;
      for (int c = 0; c < 2; ++c)
        k[static_cast<size_t>(cloth.model().mesh().edges()(p.cloth_edge, c)) * obst.size() +
          static_cast<size_t>(bv.obstacle)] += kp;
    }
  }
  return k;
}

}  // namespace fabricdrape
