// The immutable model of one cloth: rest mesh, fabric per panel, masses, and every force on
// its nodes (elastic, gravity, damping, contact with rigid obstacles, friction).
//
// This is the "mjModel" of the cloth: built once, const afterwards, shareable between
// threads and runs; positions and velocities live elsewhere (ClothSubsystem's Z states, or
// any caller's vectors). Obstacles are passed to each evaluation because they may move.
//
// Sign conventions: F is the generalised force on the nodes (3 #V, N); K = dF/dx (N/m) and
// C = dF/dv (N s/m). For conservative terms K = -Hessian.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/collision/ccd.hpp"
#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/contact/body_vertex_contact.hpp"
#include "fabricdrape/contact/body_edge_contact.hpp"
#include "fabricdrape/contact/body_edge_damping.hpp"
#include "fabricdrape/contact/body_vertex_damping.hpp"
#include "fabricdrape/contact/contact_barrier.hpp"
#include "fabricdrape/contact/contact_damping.hpp"
#include "fabricdrape/contact/friction.hpp"
#include "fabricdrape/contact/obstacle_shape.hpp"
#include "fabricdrape/contact/self_contact.hpp"
#include "fabricdrape/contact/self_contact_damping.hpp"
#include "fabricdrape/energy/air_drag.hpp"
#include "fabricdrape/energy/bending.hpp"
#include "fabricdrape/energy/energy_term.hpp"
#include "fabricdrape/energy/gravity.hpp"
#include "fabricdrape/energy/membrane.hpp"
#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

class SelfContactWork;

/// Damping of the cloth (all documented defaults are physical orders of magnitude, not
/// tuning for a scene).
struct DampingParameters {
  /// Mass-proportional damping, 1/s: F = -alpha m v per node, a weak linear drag that acts
  /// in every direction (the pressure drag below acts only along the normal and vanishes
  /// quadratically at low speed).
  double alpha_1_s = 0.5;
  /// Membrane strain-rate damping, s: the viscous membrane force is
  /// -beta * A * J^T C_G J v per triangle (J = de/dx, so J v is the strain rate), after
  /// Baraff & Witkin 1998, sec. 4.5 ("condition" damping d = -k_d dC/dx dC/dt). With
  /// beta = 1e-4 s the fastest membrane modes of a 2 cm mesh (about 1e4 rad/s for
  /// D/rho ~ 3e4 m^2/s^2) are damped near critically (zeta = beta omega / 2 ~ 0.5) while
  /// drape-scale motion (1-10 rad/s) is untouched (zeta < 1e-3).
  double membrane_beta_s = 1e-4;
  /// Quadratic pressure drag of still air on the triangles (energy/air_drag.hpp); a density
  /// or coefficient of 0 switches it off.
  AirDragParameters air_drag;
};

/// Options of a ClothModel.
struct ClothModelOptions {
  Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d(0.0, -kStandardGravity_m_s2, 0.0);
  DampingParameters damping;
  /// Contact barrier parameters; thickness_m defaults to half the first panel's fabric
  /// thickness (contact_parameters_for).
  std::optional<ContactParameters> contact;
  /// Friction; mu defaults to the first panel's fabric friction (friction_parameters_for)
  /// and eps_v to friction_eps_v_m_s.
  std::optional<FrictionParameters> friction;
  /// Mollifier speed of friction in drapes, m/s. Below it friction acts as a viscous drag
  /// (F = -mu N (2 - |u|/eps)|u|/eps), so a node loaded tangentially by a fraction r of
  /// mu N creeps at eps (1 - sqrt(1 - r)), e.g. 0.3 eps at r = 1/2. 1 cm/s: creep of a few
  /// mm/s at most, invisible in a drape, while 1 mm/s made the stick-slip transitions of
  /// every settling contact node limit CVODE's step to ~1e-4 s (measured on a 13 x 13 cloth
  /// on a sphere: 2.8x fewer steps to rest with 1 cm/s).
  double friction_eps_v_m_s = 1e-2;
  /// The Newton matrix (JacobianKind::newton) takes the obstacle friction's secant in v
  /// (CoulombFriction::add_secant_jacobian_v) instead of its exact dF/dv for contacts whose
  /// tangential speed is below this, m/s (finite, >= 0; 0 = never). The forces
  /// are unchanged; only Newton's path to them is. Why: with the exact dF/dv the nodes that
  /// should stick at the top of Example 1's sphere slipped back and forth at +-0.07 m/s from
  /// one step to the next (a 2-cycle of the Newton iteration, docs/engine.md) and limited
  /// the steps to about 1.2 ms; with the secant below 3 cm/s (three times the default
  /// eps_v) and the drapes' BDF order 1 (EngineOptions.max_order), Example 1 took 589
  /// steps instead of 1,459 without self-collision and 948 instead of 1,780 with it
  /// (2026-12-25). Above a few eps_v the exact matrix stays: with the secant for every
  /// contact, or below 6-10 cm/s, sliding nodes converged slowly and the Newton failures
  /// rose (414-537 against 311-324).
  double friction_secant_speed_m_s = 3e-2;
  /// The speed (m/s) at which cloth is expected to hit obstacles. Unless `contact` sets
  /// kappa, the barrier stiffness is the larger of the rest-gap value and the one that
  /// absorbs an impact at this speed within 0.1 dhat: kappa = v^2 / (2 b(0.1 dhat)), b the
  /// IPC barrier (energy per unit mass, since the barrier is mass-weighted). Without it, a
  /// node arriving at 1 m/s would be stopped at a gap of ~1e-12 m, which no integrator can
  /// resolve. 2 m/s is a fall of about 0.2 m.
  double contact_impact_speed_m_s = 2.0;
  /// Normal contact damping c, 1/s (contact_damping.hpp).
  double contact_damping_1_s = kDefaultContactDamping_1_s;
  /// Project element Hessians to PSD (keeps the Newton matrix SPD).
  bool project_psd = true;
  /// Self-collision: the cloth's barrier against itself (contact/self_contact.hpp) in the
  /// forces and Jacobians, its gaps in admissible(), and continuous collision detection of
  /// every step in path_admissible(). On by default: real cloth never passes through
  /// itself. Needs every rest triangle taller than self_contact thickness + dhat.
  bool self_collision = true;
  /// Self-contact parameters; unless set, thickness_m is twice the obstacle contact offset
  /// (two half thicknesses: the fabric's thickness), dhat_m the obstacle barrier's, and
  /// kappa like the obstacles' (the larger of the rest-gap value and the impact value for
  /// contact_impact_speed_m_s), so that two layers at rest lie about thickness + dhat apart.
  std::optional<SelfContactParameters> self_contact;
  /// Normal damping c of the self-contact pairs, 1/s (contact/self_contact_damping.hpp);
  /// kDefaultContactDamping_1_s would make a fold land on a layer as inelastically as on a
  /// body. Off (0) by default, like self_friction_mu, for its cost: with both at the obstacle
  /// values, Example 1 with self-collision at 25 x 25 took 600 steps to 0.3 s against 275
  /// without (docs/engine.md, "Self-collision").
  double self_contact_damping_1_s = 0.0;
  /// Coulomb coefficient of cloth on cloth (the same mollifier speed as the obstacle
  /// friction), 0 = none (the default, see self_contact_damping_1_s); unset (nullopt): the
  /// first panel's fabric friction coefficient, the only friction a fabric record carries.
  std::optional<double> self_friction_mu = 0.0;
  /// Vertices of triangle-mesh obstacles (mannequins, loaded bodies), and samples of the
  /// sharp edges of Cylinder and Box obstacles (table rims; contact/contact_points.hpp),
  /// against the cloth's triangles (contact/body_vertex_contact.hpp), in the forces, Jacobians, energies,
  /// reactions and admissible(), with the obstacle barrier's offset, half its dhat and the
  /// impact-speed kappa for that support (a backstop, see body_vertex_barriers), and the
  /// node contacts' normal damping (contact_damping_1_s) and friction (friction) on its
  /// pairs (contact/body_vertex_damping.hpp). Without it only cloth nodes are kept out of a
  /// body, and a body feature narrower than a cloth triangle (a shoulder under 6 cm edges)
  /// pokes through between them. On by default.
  bool body_vertex_contact = true;
  /// With body_vertex_contact: also the EDGES of those obstacles (a mesh's edges, the chords
  /// between a rim's or box edge's samples) against the cloth's edges
  /// (contact/body_edge_contact.hpp), with the same offset, support and kappa, in the
  /// forces, Jacobians, energies, reactions, admissible() and the CCD, and the node
  /// contacts' normal damping and friction on its pairs (contact/body_edge_damping.hpp).
  /// Without it a body edge
  /// can cross a cloth edge with every node and vertex outside (the default shawl had 21
  /// intersecting body/cloth triangle pairs at 2 s). On by default.
  bool body_edge_contact = true;
};

/// Support of the body-vertex barrier as a fraction of the obstacle barrier's dhat (see
/// ClothModel::body_vertex_barriers).
inline constexpr double kBodyVertexSupportFraction = 0.5;

/// Which Jacobians ClothModel::jacobians returns.
enum class JacobianKind {
  /// K = dF/dx and C = dF/dv of every term (element Hessians PSD-projected when
  /// options.project_psd).
  exact,
  /// An approximation for the integrators' Newton matrix M - gamma C - gamma^2 K, made so
  /// that the matrix is symmetric positive definite and sparse (one factorisation is most
  /// of a step's cost); the residual stays exact, so only Newton's contraction rate changes:
  /// the membrane contributes its tensile-stress form (MembraneEnergy::add_newton_hessian:
  /// compressive geometric stiffness left out, PSD without an eigendecomposition); bending
  /// contributes its node-diagonal Gauss-Newton blocks only
  /// (BendingEnergy::add_hessian_node_blocks); the position derivatives of the
  /// velocity-dependent forces (friction, contact damping: per node) are symmetrised and
  /// clamped to negative semi-definite per node; the membrane strain-rate damping enters
  /// through dF/dv only, its position derivative is left out (non-symmetric and indefinite;
  /// measured on Example 1, 2026-12-13: 291 steps over the first 0.4 s without it, 566 with
  /// it; an earlier code state had measured the opposite, 46 -> 124 steps over 0.1 s when
  /// it was left out, before the Cholesky and Jacobian-renewal changes).
  newton,
  /// newton without the membrane's three terms (elastic Hessian, strain-rate damping's dF/dv
  /// and dF/dx): the caller adds them straight into its block pattern (MembraneAssembly).
  newton_without_membrane,
};

/// Energies at one state, J, for statistics. contact_J: the obstacle barrier plus the
/// body-vertex barrier of mesh bodies.
struct ClothEnergies {
  double membrane_J = 0, bending_J = 0, gravity_J = 0, contact_J = 0, self_contact_J = 0;
  double total_J() const { return membrane_J + bending_J + gravity_J + contact_J + self_contact_J; }
};

class ClothModel {
 public:
  /// `fabric_per_panel`: one Fabric per mesh panel (mesh.panels() order).
  /// Throws InvalidInput naming every mismatch.
  ClothModel(ClothMesh mesh, std::vector<Fabric> fabric_per_panel,
             ClothModelOptions options = {});

  const ClothMesh& mesh() const { return mesh_; }
  const std::vector<Fabric>& fabrics() const { return fabrics_; }
  const ClothModelOptions& options() const { return options_; }
  int num_nodes() const { return mesh_.num_nodes(); }
  /// Lumped node masses, kg (#V).
  const Eigen::VectorXd& masses_kg() const { return masses_; }
  const ContactParameters& contact_parameters() const { return contact_; }
  const FrictionParameters& friction_parameters() const { return friction_; }
  const MembraneEnergy& membrane() const { return *membrane_; }
  const AirDrag& air_drag() const { return *air_drag_; }
  const BendingEnergy& bending() const { return *bending_; }

  /// The barrier against `obstacles` (posed at the evaluation time).
  ContactBarrier barrier(std::vector<PosedObstacle> obstacles) const;
  /// The body-vertex barrier of one obstacle with contact points (contact_points.hpp: a
  /// triangle mesh's vertices, samples of a Cylinder's rims or a Box's edges): `obstacle`
  /// indexes the list it was built from.
  struct BodyVertexBarrier {
    int obstacle;
    BodyVertexContact barrier;
    /// The same obstacle's edges against the cloth's edges (no edges without
    /// options().body_edge_contact).
    BodyEdgeContact edges;
    /// Velocity of each of the barrier's points (the obstacle's material velocity at the
    /// vertex), P x 3, m/s: for the pairs' damping and friction (BodyVertexDamping).
    BodyVertexContact::Points point_velocity_W_m_s;
  };
  /// One body-vertex barrier per obstacle in `obstacles` that has contact points (posed in
  /// the world; contact_points.hpp), none when options().body_vertex_contact is false.
  std::vector<BodyVertexBarrier> body_vertex_barriers(const std::vector<PosedObstacle>& obstacles) const;
  /// The normal damping and friction of one body-vertex barrier's pairs, with the node
  /// contacts' coefficients (options().contact_damping_1_s, friction_parameters()).
  BodyVertexDamping body_vertex_damping(BodyVertexBarrier bv) const;
  /// The same for its body-edge pairs (contact/body_edge_damping.hpp); refers to bv.edges,
  /// which must outlive it.
  BodyEdgeDamping body_edge_damping(const BodyVertexBarrier& bv) const;

  /// The self-contact barrier, or nullptr when options().self_collision is false.
  const SelfContactBarrier* self_contact() const { return self_contact_.get(); }

  /// True when x is finite, no node is at or inside the contact offset of an obstacle and
  /// (with self-collision) every non-adjacent pair of the cloth has a positive gap.
  /// `self_candidates`: self-contact broad-phase candidates valid at x (e.g. from a
  /// SelfContactCandidateCache); if null, the broad phase runs here (every overload below
  /// takes the same optional argument).
  /// `lanes`: the node distances in two halves side by side (same result).
  bool admissible(const Eigen::Ref<const Eigen::VectorXd>& x_m,
                  const std::vector<PosedObstacle>& obstacles,
                  const SelfContactCandidates* self_candidates = nullptr,
                  TaskPair* lanes = nullptr) const;
  /// admissible() without the self-contact pairs: x finite and no node at or inside an
  /// obstacle's contact offset (nor a body vertex at a cloth triangle). For callers that
  /// evaluate forces or Jacobians next: the self-contact terms throw SimulationError at a
  /// pair with gap <= 0 over the same candidates, so checking them first would run the
  /// same narrow phase twice.
  bool obstacles_admissible(const Eigen::Ref<const Eigen::VectorXd>& x_m,
                            const std::vector<PosedObstacle>& obstacles,
                            TaskPair* lanes = nullptr) const;

  /// Continuous collision detection of the straight step x0 -> x1 (3 #V each, m; x0
  /// admissible, x1 admissible): true when no node's path enters an obstacle's contact
  /// offset (collision/obstacle_ccd.hpp) and, with self-collision, no pair of the cloth
  /// closes to within 10 % of its gap at x0 (additive CCD, collision/ccd.hpp: t = 1 is
  /// safe), so a step that tunnels cloth through cloth or through a body is refused.
  /// `obstacles_at_start`, `obstacles_at_end`: the obstacles posed at the step's start and
  /// end (a moving obstacle is traced in its own frame).
  /// `self_cache`: Verlet candidates; when they cover the segment x0 -> x1 (covers_path()),
  /// the self-contact CCD traces only their pairs instead of running its own broad phase.
  /// `lanes`: the self-contact CCD's edge-edge half on the helper thread (same result).
  bool path_admissible(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                       const Eigen::Ref<const Eigen::VectorXd>& x1_m,
                       const std::vector<PosedObstacle>& obstacles_at_start,
                       const std::vector<PosedObstacle>& obstacles_at_end,
                       const SelfContactCandidateCache* self_cache = nullptr,
                       TaskPair* lanes = nullptr) const;
  /// The fraction t in (0, 1] of the straight step x0 -> x1 (3 #V each, m) along which no
  /// pair of the cloth closes to within 10 % of its gap at x0 (max_safe_fraction with the
  /// self-contact thickness); 1 without self-collision. `self_cache` as in path_admissible.
  /// Throws SimulationError when x0 already has a pair within the thickness.
  /// `limiting`, if given, receives the cloth pair that sets the result.
  double self_safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                            const Eigen::Ref<const Eigen::VectorXd>& x1_m,
                            const SelfContactCandidateCache* self_cache = nullptr,
                            CcdPair* limiting = nullptr, TaskPair* lanes = nullptr) const;
  /// Why path_admissible(x0, x1, ...) refuses the step, for messages: the first check that
  /// fails, naming the node and obstacle, the body vertex and cloth triangle, the body edge
  /// and cloth edge, or the cloth pair, with the safe fraction of the step where it is
  /// limited. Same arguments as path_admissible; "" when it would accept the step.
  std::string path_refusal(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                           const Eigen::Ref<const Eigen::VectorXd>& x1_m,
                           const std::vector<PosedObstacle>& obstacles_at_start,
                           const std::vector<PosedObstacle>& obstacles_at_end,
                           const SelfContactCandidateCache* self_cache = nullptr) const;
  /// The same for obstacles that do not move during the step.
  bool path_admissible(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                       const Eigen::Ref<const Eigen::VectorXd>& x1_m,
                       const std::vector<PosedObstacle>& obstacles) const {
    return path_admissible(x0_m, x1_m, obstacles, obstacles);
  }

  /// Total force on the nodes (3 #V, N), written into F. Requires admissible(x).
  /// If `contact_force_N` is given, the per-node contact + friction force (3 #V, N) is
  /// written there too. The contact force is the sum, in obstacle order, of each obstacle's
  /// own (contact_forces_by_obstacle); `contact_force_by_obstacle`, if given, receives those
  /// parts (ClothSubsystem's reactions on the obstacle bodies).
  /// `lanes`: with a helper thread, the bending force is computed on it beside the rest
  /// (the result is the same bit for bit with or without lanes; the same for jacobians()
  /// and energies()).
  void forces(const Eigen::Ref<const Eigen::VectorXd>& x_m,
              const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
              const std::vector<PosedObstacle>& obstacles, Eigen::Ref<Eigen::VectorXd> F_N,
              Eigen::VectorXd* contact_force_N = nullptr,
              const SelfContactCandidates* self_candidates = nullptr,
              TaskPair* lanes = nullptr,
              std::vector<Eigen::VectorXd>* contact_force_by_obstacle = nullptr) const;

  /// Contact (barrier) + friction + contact damping force of `obstacles` on the nodes
  /// (3 #V, N), into `out`: the node contacts' and, with body-vertex contact, the mesh-body
  /// vertex pairs' (on their triangles' nodes). With `body_vertex_pairs` false only the node
  /// contacts' (what the pressure map spreads over the body from each node's closest point;
  /// the pairs' share is body_vertex_reactions_N, already at the body vertices).
  void contact_forces(const Eigen::Ref<const Eigen::VectorXd>& x_m,
                      const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                      const std::vector<PosedObstacle>& obstacles, Eigen::VectorXd& out,
                      bool body_vertex_pairs = true) const;
  /// The contact force (as contact_forces) of each obstacle alone (index as `obstacles`,
  /// 3 #V each, N), from `cs`, the node contacts of barrier(obstacles) at x: equal to
  /// contact_forces(x, v, {obstacles[k]}, out) without its distance queries.
  std::vector<Eigen::VectorXd> contact_forces_by_obstacle(
      const Eigen::Ref<const Eigen::VectorXd>& x_m, const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
      const std::vector<PosedObstacle>& obstacles, const std::vector<NodeContact>& cs) const;
  /// The same from the node contacts `cs` of barrier(obstacles) at x (ContactBarrier::contacts).
  void contact_forces(const Eigen::Ref<const Eigen::VectorXd>& x_m,
                      const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                      const std::vector<PosedObstacle>& obstacles, const ContactBarrier& b,
                      const std::vector<NodeContact>& cs, Eigen::VectorXd& out,
                      bool body_vertex_pairs = true) const;

  /// Per obstacle, the force the cloth exerts on each of its contact points (a mesh body's
  /// vertices, in order; a Cylinder's or Box's edge samples, contact_points.hpp) through the
  /// body-vertex pairs (barrier + normal damping + friction) and the body-edge pairs
  /// (barrier, on each edge's two end points) (P x 3, N, the reaction of the pairs' force
  /// on the nodes), and a 0 x 3 matrix for smooth shapes or without body-vertex contact.
  /// Requires admissible(x).
  std::vector<BodyVertexContact::Points> body_vertex_reactions_N(
      const Eigen::Ref<const Eigen::VectorXd>& x_m, const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
      const std::vector<PosedObstacle>& obstacles) const;

  /// K = dF/dx (N/m) and C = dF/dv (N s/m) as triplets (3 #V square), exact or the Newton
  /// approximation (JacobianKind). Every node's 3x3 diagonal block is present (zeros
  /// included) so the sparsity pattern does not change with the contacts.
  void jacobians(const Eigen::Ref<const Eigen::VectorXd>& x_m,
                 const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                 const std::vector<PosedObstacle>& obstacles, Triplets& K, Triplets& C,
                 JacobianKind kind = JacobianKind::exact,
                 const SelfContactCandidates* self_candidates = nullptr,
                 TaskPair* lanes = nullptr, SelfContactWork* self_hessian = nullptr) const;
  /// `self_hessian` (optional; What::hessian at x over self_candidates, projected as `kind`
  /// asks, only without self-contact dissipation): the self-contact pairs' Hessian from it,
  /// which another thread may be helping to evaluate (ClothProblem: the helper, done with
  /// the membrane's blocks); the same triplets as without it.
  /// True when the self-contact pairs carry damping and friction (their dF/dv comes from
  /// the Hessian's pass, so jacobians() evaluates that pass itself).
  bool self_contact_dissipation() const;

  /// Potential energies by term, J. `self_candidates`: broad-phase candidates valid at x
  /// (as in forces()); nullptr runs the self-contact broad phase here.
  ClothEnergies energies(const Eigen::Ref<const Eigen::VectorXd>& x_m,
                         const std::vector<PosedObstacle>& obstacles,
                         const SelfContactCandidates* self_candidates = nullptr,
                         TaskPair* lanes = nullptr) const;

 private:
  ClothMesh mesh_;
  std::vector<Fabric> fabrics_;
  ClothModelOptions options_;
  Eigen::VectorXd masses_;
  Eigen::VectorXd masses3_;  // per dof
  double contact_point_spacing_m_ = 0.0;  // sampling of obstacles' sharp edges, m
  ContactParameters contact_;
  FrictionParameters friction_;
  std::unique_ptr<MembraneEnergy> membrane_;
  std::unique_ptr<BendingEnergy> bending_;
  std::unique_ptr<GravityEnergy> gravity_;
  std::unique_ptr<AirDrag> air_drag_;
  std::unique_ptr<SelfContactBarrier> self_contact_;  // null without self-collision
  std::unique_ptr<SelfContactDamping> self_damping_;  // null without self-collision
};

}  // namespace fabricdrape
