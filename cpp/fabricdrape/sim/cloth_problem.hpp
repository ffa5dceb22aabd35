// The drape as the integrators see it: a SecondOrderProblem whose every evaluation goes
// through the Simbody State of a Scene (set time and prescribed motion, copy x and v into
// the cloth's Z states, realize) and reads the ClothSubsystem's forces and Jacobians.
#pragma once

#include <Simbody.h>

#include "fabricdrape/integrate/second_order_problem.hpp"
#include "fabricdrape/sim/scene.hpp"

namespace fabricdrape {

class ClothProblem : public SecondOrderProblem {
 public:
  /// `scene` must outlive the problem; `state` is a State of scene.system() (initial_state()).
  ClothProblem(const Scene& scene, SimTK::State state);

  Eigen::Index num_dofs() const override;
  Eigen::VectorXd masses_kg() const override;
  ForceStatus forces(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                     const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                     Eigen::Ref<Eigen::VectorXd> F_N) override;
  ForceStatus force_jacobians(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                              const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                              Eigen::SparseMatrix<double>& K_N_m,
                              Eigen::SparseMatrix<double>& C_N_s_m) override;
  /// K and C are returned symmetrised (see force_jacobians).
  bool jacobians_symmetric() const override { return true; }
  void on_step_accepted(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                        const Eigen::Ref<const Eigen::VectorXd>& v_m_s) override;

  /// True when the set of (node, obstacle) pairs inside the barrier's support differs
  /// between the last accepted state and the state of the last Jacobian evaluation.
  bool jacobian_stale() const override { return stale_; }

  /// The State at the last accepted step (or the initial one); realize it as needed.
  const SimTK::State& accepted_state() const { return accepted_; }
  /// Counts of refused (inadmissible) trial states.
  long inadmissible_states() const { return inadmissible_; }

 private:
  // Sets time, prescribed motion and Z, realizes to Velocity; false if not admissible.
  bool load(SimTK::State& s, double t, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& v);

  const Scene& scene_;
  SimTK::State work_;
  SimTK::State accepted_;
  Eigen::VectorXd masses3_;
  // (node, obstacle) pairs in the barrier's support, one flag per pair.
  std::vector<char> contact_set(const SimTK::State& s) const;

  Triplets K_, C_;
  long inadmissible_ = 0;
  std::vector<char> jacobian_contacts_;
  bool stale_ = false;
};

}  // namespace fabricdrape
