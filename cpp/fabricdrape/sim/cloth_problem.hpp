// The drape as the integrators see it: a SecondOrderProblem whose every evaluation goes
// through the Simbody State of a Scene (set time and prescribed motion, copy x and v into
// the cloth's Z states, realize) and reads the ClothSubsystem's forces and Jacobians.
#pragma once

#include <Simbody.h>

#include <limits>
#include <string>

#include "fabricdrape/integrate/second_order_problem.hpp"
#include "fabricdrape/sim/block_pattern.hpp"
#include "fabricdrape/sim/membrane_assembly.hpp"
#include "fabricdrape/sim/scene.hpp"
#include "fabricdrape/sim/sticky_blocks.hpp"

namespace fabricdrape {

/// Height, m, whose potential energy in the cloth's weight (M g x this) is added to the scale
/// of the energy guard (ClothProblem), so a cloth at rest with almost no elastic or kinetic
/// energy is not held to a vanishing allowance.
inline constexpr double kEnergyGuardFloorHeight_m = 1e-3;

/// A loosened contact makes the Jacobian stale when (stiffness excess) * h^2 exceeds this
/// times the node's mass (ClothProblem::stiffness_changed() says why 1).
inline constexpr double kStaleContactStiffnessRatio = 1.0;

class ClothProblem : public SecondOrderProblem {
 public:
  /// `scene` must outlive the problem; `state` is a State of scene.system() (initial_state()).
  ///
  /// Energy guard, `energy_growth_limit` (dimensionless, finite, >= 0; 0 = off). With every
  /// obstacle at rest, the cloth is a passive system: gravity and the elastic and barrier
  /// energies are conservative, and the damping, friction and contact damping only
  /// dissipate, so the total energy E = kinetic + potential can only fall. A converged state
  /// (admissible()) with E above that of the last accepted state by more than
  /// energy_growth_limit x S (S = kinetic + membrane + bending + |contact| + |self-contact|
  /// energy of the last accepted state, plus M g kEnergyGuardFloorHeight_m) was made by the
  /// integrator, not by the physics, and is refused like an inadmissible one, so CVODE
  /// retries with a smaller step. Why: measured on Example 1 with self-collision (25 x 25),
  /// BDF steps at a whipping corner raised E from 0.12 to 0.31 J within 3 ms and launched
  /// nodes at 18-24 m/s, which then drove a cloth pair to a gap of 1e-15 m, where the run
  /// stalled (docs/engine.md, "Self-collision stalls"). Off while any obstacle moves (its
  /// prescribed motion does work on the cloth). Meant for CVODE, which calls admissible()
  /// only on converged iterates; not for a solver that checks its Newton iterates with it.
  /// Throws InvalidInput for a negative or non-finite limit.
  ClothProblem(const Scene& scene, SimTK::State state, double energy_growth_limit = 0.0);

  Eigen::Index num_dofs() const override;
  Eigen::VectorXd masses_kg() const override;
  ForceStatus forces(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                     const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                     Eigen::Ref<Eigen::VectorXd> F_N) override;
  ForceStatus force_jacobians(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                              const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                              Eigen::SparseMatrix<double>& K_N_m,
                              Eigen::SparseMatrix<double>& C_N_s_m) override;
  /// Loads the state into the work State and asks the cloth subsystem (every obstacle and
  /// body-vertex gap > 0), then checks the straight path from the last accepted state by
  /// continuous collision detection (ClothModel::path_admissible): a converged step that
  /// tunnels, or ends with a cloth pair at a gap <= 0, is refused. Then the energy guard.
  bool admissible(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                  const Eigen::Ref<const Eigen::VectorXd>& v_m_s) override;
  /// K and C are returned symmetrised (see force_jacobians).
  bool jacobians_symmetric() const override { return true; }
  /// The cloth subsystem's helper thread (ClothSubsystem::set_threads), or null.
  TaskPair* lanes() override { return scene_.cloth().lanes(); }
  void on_step_accepted(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                        const Eigen::Ref<const Eigen::VectorXd>& v_m_s) override;

  /// True when the contact stiffness of some (node, obstacle) pair in the last Jacobian
  /// exceeds that at the last accepted state by dk with dk h^2 > kStaleContactStiffnessRatio
  /// m_i (h the last step): a
  /// contact has loosened or been released enough to matter in the Newton matrix
  /// (stiffness_changed() says why only that direction).
  bool jacobian_stale() const override { return stale_; }

  /// A trial state at which the model cannot be evaluated (SimulationError: a collapsed
  /// triangle or hinge, a fold at the bending hinge's limit, a body vertex through a
  /// triangle) is refused like a penetrating one, so the integrator retries with a smaller
  /// step instead of stopping; this is the error's message (or why the last refused state
  /// was refused otherwise), which the integrator's own failure message quotes.
  std::string last_refusal() const override { return last_refusal_; }
  /// The self-contact CCD's safe fraction of x0 -> x1 (ClothModel::self_safe_fraction, with
  /// the Verlet candidates of the trial state); 1 without self-collision, 0 for non-finite
  /// input. Obstacles are not traced.
  double safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                       const Eigen::Ref<const Eigen::VectorXd>& x1_m) override;

  /// The State at the last accepted step (or the initial one); realize it as needed.
  const SimTK::State& accepted_state() const { return accepted_; }
  /// Counts of refused (inadmissible) trial states, CCD refusals included.
  long inadmissible_states() const { return inadmissible_; }
  /// Converged iterates refused by continuous collision detection alone (their end state
  /// was admissible, the path from the last accepted state was not).
  long ccd_refusals() const { return ccd_refusals_; }
  /// Converged iterates refused by the energy guard alone (see the constructor).
  long energy_refusals() const { return energy_refusals_; }
  /// The self-contact Verlet upkeep of this problem's States (the trial states' and the
  /// accepted state's caches) so far.
  SelfContactUpkeep self_contact_upkeep() const;

 private:
  // Sets time, prescribed motion and Z, realizes to Velocity; false if not admissible
  // (the self-contact pairs are checked only with `check_self`: the force and Jacobian
  // evaluations that follow a load without it throw SimulationError at such a pair).
  bool load(SimTK::State& s, double t, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& v, bool check_self = true);

  const Scene& scene_;
  SimTK::State work_;
  SimTK::State accepted_;
  BlockPattern pattern_;  // the fixed pattern K and C are assembled into
  BlockPattern::Cache K_cache_, C_cache_;
  MembraneAssembly membrane_assembly_;  // the membrane's terms, straight into pattern_
  Eigen::VectorXd masses3_;
  // Normal contact stiffness -dN/dgap (N/m) per (node, obstacle) pair, 0 outside the support.
  std::vector<double> contact_stiffness(const SimTK::State& s) const;
  bool stiffness_changed(const std::vector<double>& k, double h_s) const;

  // Refuses the trial state with the reason (counts it, keeps the message).
  ForceStatus refuse(std::string why);
  // force_jacobians() without its catch.
  ForceStatus assemble_jacobians(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 Eigen::SparseMatrix<double>& K, Eigen::SparseMatrix<double>& C);

  // Total energy (kinetic + potential), J, of a state loaded into `s`, and the guard's
  // scale S there (see the constructor).
  // `obstacles`: those of `s`, posed.
  double total_energy_J(const SimTK::State& s, const std::vector<PosedObstacle>& obstacles,
                        const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v, double& scale_J) const;
  // The energy guard on the trial state loaded in work_: true if it passes (or is off).
  bool energy_admissible(const Eigen::Ref<const Eigen::VectorXd>& x,
                         const Eigen::Ref<const Eigen::VectorXd>& v);

  Triplets K_, C_, outside_, outside_C_;
  StickyBlocks sticky_;  // the outside entries' kept blocks
  std::string last_refusal_;
  long inadmissible_ = 0;
  long ccd_refusals_ = 0;
  long energy_refusals_ = 0;
  double energy_growth_limit_ = 0.0;
  double floor_J_ = 0.0;  // M g kEnergyGuardFloorHeight_m
  // E and S at the last accepted state (NaN: not known yet), and at the last trial that
  // passed the guard (trial_x_, trial_v_), which is usually the next accepted state.
  double accepted_energy_J_ = std::numeric_limits<double>::quiet_NaN();
  double accepted_scale_J_ = 0.0;
  double trial_energy_J_ = 0.0, trial_scale_J_ = 0.0;
  Eigen::VectorXd trial_x_, trial_v_, accepted_v_;
  Eigen::VectorXd accepted_x_;  // positions of accepted_, m (the CCD's start)
  std::vector<PosedObstacle> accepted_obstacles_;  // obstacles posed at accepted_
  std::vector<double> jacobian_contact_stiffness_;
  bool stale_ = false;
  double last_accepted_t_ = 0.0;  // s, for the step size in stiffness_changed()
};

}  // namespace fabricdrape
