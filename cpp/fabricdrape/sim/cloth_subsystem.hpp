// The cloth as a Simbody force subsystem: its node positions and velocities are the
// subsystem's continuous Z states, its forces come from an immutable ClothModel, and the
// contact forces it exerts on obstacle bodies are applied to those bodies as reactions.
//
// Z layout (6 #V): [x (3 #V, m); v (3 #V, m/s)], node i at x[3i..3i+2], world frame.
// Stages: obstacle poses need Stage::Position, their velocities Stage::Velocity; the cloth
// forces are computed in Stage::Dynamics (cached), Z derivatives in Stage::Acceleration.
// Simbody's constraint projection does not act on Z states, so with CVODE driving the State
// (copy y into Z, realize) the cloth dynamics are exactly those of the ClothModel.
//
// Everything that includes Simbody headers must be compiled with NDEBUG undefined
// (docs/stack.md, trap 1); the fabricdrape_core target carries that flag.
#pragma once

#include <Simbody.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "fabricdrape/sim/cloth_model.hpp"

namespace fabricdrape {

/// An analytic obstacle shape carried by a Simbody mobilized body, at pose X_BS in it.
struct ObstacleBinding {
  ShapeGeometry shape;
  SimTK::MobilizedBodyIndex body;
  Pose X_BS;  ///< shape frame in the body frame
};

class ClothSubsystem : public SimTK::ForceSubsystem {
 public:
  /// Adds the cloth to `system` with initial positions x0 (3 #V, m) and velocities v0
  /// (3 #V, m/s). Throws InvalidInput on wrong sizes or non-finite values.
  ClothSubsystem(SimTK::MultibodySystem& system, std::shared_ptr<const ClothModel> model,
                 const Eigen::VectorXd& x0_m, const Eigen::VectorXd& v0_m_s);

  /// Attaches an obstacle to a mobilized body; call before realizeTopology().
  /// Returns the obstacle's index.
  int add_obstacle(const ObstacleBinding& obstacle);

  const ClothModel& model() const;
  const std::vector<ObstacleBinding>& obstacles() const;

  /// Threads of the cloth's evaluations: 1 (serial, the default) or 2 (forces, Jacobians
  /// and energies split in two halves, bending on a helper thread; results bit-identical to
  /// serial). Throws InvalidInput for other values. Call before evaluating; not while
  /// another thread evaluates this subsystem.
  void set_threads(int threads);
  /// The helper of set_threads(2), for callers that split their own work the same way (the
  /// Newton matrix assembly of ClothProblem); null when serial.
  TaskPair* lanes() const;

  /// Positions (3 #V, m) and velocities (3 #V, m/s) held in `state`.
  Eigen::VectorXd positions(const SimTK::State& state) const;
  Eigen::VectorXd velocities(const SimTK::State& state) const;
  /// Writes x (3 #V, m) and v (3 #V, m/s) into the Z states (invalidates Dynamics).
  void set_state(SimTK::State& state, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                 const Eigen::Ref<const Eigen::VectorXd>& v_m_s) const;

  /// Obstacles posed in the world with their rigid velocities; `state` realized to Velocity.
  std::vector<PosedObstacle> posed_obstacles(const SimTK::State& state) const;
  /// No node inside an obstacle's contact offset, x finite and (with self-collision, unless
  /// `check_self` is false: see ClothModel::obstacles_admissible) every non-adjacent cloth
  /// pair at a positive gap; `state` at Velocity.
  bool admissible(const SimTK::State& state, bool check_self = true) const;
  /// The self-contact Verlet candidates kept with `state`, made valid at its positions
  /// (rebuilt if needed); null without self-collision or with non-finite positions.
  const SelfContactCandidateCache* self_candidate_cache(const SimTK::State& state) const;
  /// The counters of the Verlet cache kept with `state`, read as they are (not updated);
  /// zeros without self-collision.
  SelfContactUpkeep self_contact_upkeep(const SimTK::State& state) const;
  /// Total force on the nodes (3 #V, N); `state` realized to Dynamics.
  const Eigen::VectorXd& forces(const SimTK::State& state) const;
  /// K = dF/dx, C = dF/dv as triplets (ClothModel::jacobians, exact or the Newton
  /// approximation); `state` at Velocity. `self_hessian`: as ClothModel::jacobians, made
  /// over self_candidate_cache(state)'s candidates, which are then used as they are.
  void calc_jacobians(const SimTK::State& state, Triplets& K, Triplets& C,
                      JacobianKind kind = JacobianKind::exact,
                      SelfContactWork* self_hessian = nullptr) const;
  /// Contact + friction force the cloth exerts on each obstacle: (force N, moment N*m about
  /// the body origin), world frame; `state` at Velocity. Index as obstacles().
  std::vector<SimTK::SpatialVec> obstacle_reactions(const SimTK::State& state) const;

  SimTK_PIMPL_DOWNCAST(ClothSubsystem, SimTK::ForceSubsystem);
};

}  // namespace fabricdrape
