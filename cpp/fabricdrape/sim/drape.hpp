// Running a drape: integrate a Scene in time with CVODE (or the fixed-step implicit Euler
// baseline), report statistics, decide when the cloth is at rest, and keep the last good
// state when the integration fails.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "fabricdrape/integrate/cvode_integrator.hpp"
#include "fabricdrape/integrate/implicit_euler.hpp"
#include "fabricdrape/sim/cloth_problem.hpp"

namespace fabricdrape {

enum class IntegratorKind { cvode, implicit_euler };

/// Options of a Drape. Tolerance defaults are for draping (mm-scale accuracy), not for
/// benchmarks of the integrator itself.
struct DrapeOptions {
  IntegratorKind integrator = IntegratorKind::cvode;
  /// CVODE defaults for drapes: rtol 1e-4, position atol 1e-5 m (0.01 mm), velocity atol
  /// 1e-4 m/s, steps of at most 0.02 s so contact is never stepped over (the Python layer
  /// loosens the tolerances to 1e-3, 0.1 mm and 0.1 m/s, see docs/engine.md).
  CvodeOptions cvode = [] {
    CvodeOptions o;
    o.rtol = 1e-4;
    o.atol_position_m = 1e-5;
    o.atol_velocity_m_s = 1e-4;
    o.max_step_s = 0.02;
    o.max_num_steps = 200000;
    // Contact makes Newton need more than CVODE's 3 iterations now and then, hence 8. The
    // Newton tolerance is 0.2 of the error-test tolerance (CVODE's default 0.1). Measured on
    // Example 1 (50 x 50, 2 s, nine sphere radii 0.1248-0.1252 m, 2026-12-22): 18,054 force
    // evaluations, 8,215 Jacobians and 8,998 factorisations in all against 27,192, 8,936 and
    // 10,299 with 0.1 (13,363 steps against 13,439); over the first 0.15 s the RMS distance
    // to a tight run (rtol 1e-7) was 5.06 mm against 5.34 mm, so the error stays set by the
    // tolerances. A looser 0.3 had left Newton noise in the membrane's stiff modes that the
    // error test then resolved (2026-12-13: a 25 x 25 cloth on a sphere took 652 steps over
    // 0.5 s with 0.3, 342 with 0.1; on 2026-12-22 Example 1's first 0.15 s took 76 steps with
    // 0.3, 62 with 0.2 and 44 with 0.1).
    o.max_nonlinear_iterations = 8;
    o.nonlinear_convergence_coefficient = 0.2;
    // CVODE's quartering of the step after a Newton failure stays for refused trial states
    // and repeated failures: halving after every failure took 237 steps instead of 385 for
    // the first 0.3 s of Example 1 (50 x 50 nodes), but the full run then failed at t = 1 s
    // with CV_REPTD_RHSFUNC_ERR (ten halvings from 3.3 ms still met inadmissible trial
    // states); 0.7 took 928 steps. A step's first divergence is halved
    // (CvodeOptions::divergence_step_factor, its default 0.5).
    o.convergence_failure_step_factor = 0.25;
    // The error norm stays CVODE's RMS (ErrorNorm::rms). ErrorNorm::blended took 1,712-1,877
    // steps against 2,400-3,330 for Example 1 without self-collision (three start heights),
    // but with self-collision py/sphere.py's Example 1 stopped at a stall at 0.41 s with it
    // and finished with rms (docs/engine.md, "Error norm").
    return o;
  }();
  ImplicitEulerOptions implicit_euler;
  /// CVODE only: the energy guard of ClothProblem (a converged step that adds more than this
  /// fraction of the energy scale while every obstacle is at rest is refused); 0 = off.
  /// Measured on Example 1 with self-collision (25 x 25, 2 s, five start heights, rms and
  /// blended norms): 3 of 10 runs stalled without the guard, none with 1e-2 (docs/engine.md,
  /// "Energy guard").
  double energy_growth_limit = 1e-2;
  /// Refuse a start at which a mesh body crosses the cloth's triangles, or a sharp edge of
  /// a Cylinder or Box (its chords, contact/contact_points.hpp) passes through one (Drape's
  /// constructor). Off for a run that continues a drape the engine produced (the settling
  /// phase of a to-rest run), which its own contact and CCD kept as it was; with
  /// ClothModelOptions::body_edge_contact off such a state can hold body-edge crossings
  /// (the default shawl had 21 crossing triangle pairs at 2 s without the edge pairs).
  bool check_body_start = true;
  /// Threads of the cloth's force, Jacobian and energy evaluations
  /// (ClothSubsystem::set_threads): 1 or 2; 0 = 2 when the machine has at least two
  /// hardware threads, else 1. The trajectory is the same bit for bit whatever the count.
  /// Use 1 when running several drapes side by side (parameter sweeps).
  int threads = 0;
};

/// Rest criteria: the cloth is at rest when both hold.
struct RestTolerances {
  double rms_speed_m_s = 2e-3;  ///< root-mean-square node speed (mass-weighted), m/s
  /// max over nodes of |F_i| / (m_i g + |C_i| + |S_i|): the net force against the node's load
  /// (its weight plus the obstacle contact force C_i it bears, barrier + friction + contact
  /// damping, plus its self-contact force S_i)
  double max_relative_force = 2e-2;
};

class Drape {
 public:
  /// Builds the problem on `scene` (which must outlive the Drape). Refuses (InvalidInput,
  /// before any time is spent) a start where a node is inside an obstacle's contact offset,
  /// naming the node, the obstacle and the gap.
  Drape(Scene& scene, DrapeOptions options = {});
  ~Drape();

  /// Integrates to t_s. On failure throws SimulationError (naming the failure and the time);
  /// x(), v(), time_s() then hold the last accepted state.
  void advance_to(double t_s);
  /// Integrates until time_s() >= t_s without stopping exactly there, never past t_stop_s
  /// (>= t_s, where it does stop exactly; CVODE: CvodeIntegrator::advance_past; implicit
  /// Euler: as advance_to(t_s)). For progress displays, with t_stop_s the next time at which
  /// a state is wanted. Same errors as advance_to.
  void advance_past(double t_s, double t_stop_s);

  double time_s() const;
  const Eigen::VectorXd& x() const;  ///< 3 #V, m
  const Eigen::VectorXd& v() const;  ///< 3 #V, m/s
  IntegratorStats stats() const;
  const Scene& scene() const { return scene_; }
  const DrapeOptions& options() const { return options_; }
  long inadmissible_states() const { return problem_->inadmissible_states(); }
  /// Of those, the converged steps refused by continuous collision detection alone.
  long ccd_refusals() const { return problem_->ccd_refusals(); }
  /// Converged steps refused by the energy guard (DrapeOptions::energy_growth_limit).
  long energy_refusals() const { return problem_->energy_refusals(); }
  /// Self-contact Verlet list upkeep so far (rebuilds, swaps, near refreshes; zeros
  /// without self-collision).
  SelfContactUpkeep self_contact_upkeep() const { return problem_->self_contact_upkeep(); }

  /// Kinetic energy 1/2 sum m_i |v_i|^2, J.
  double kinetic_energy_J() const;
  /// Mass-weighted RMS speed sqrt(2 KE / M), m/s.
  double rms_speed_m_s() const;
  /// max over nodes of |F_i(x, v)| / (m_i g + |C_i| + |S_i|): the net force (elastic +
  /// gravity + contact + self-contact + friction + damping) relative to the node's load, its
  /// weight plus the obstacle contact force C_i and the self-contact force S_i it bears; 0 at
  /// equilibrium.
  double max_relative_force() const;
  bool at_rest(const RestTolerances& tol = {}) const;
  /// The obstacles posed at the current time, with their velocities.
  std::vector<PosedObstacle> obstacles() const;
  /// Force (N) and moment about each body origin (N*m) the cloth exerts on each obstacle
  /// now, world frame: #obstacles x 6 [fx fy fz mx my mz].
  Eigen::MatrixXd obstacle_reactions_N() const;
  /// CVODE only (empty otherwise): indices into [x; v] (6 #V) of the components whose local
  /// error limited the last step, largest first; for diagnosing slow runs.
  std::vector<Eigen::Index> step_limiting_components(int count) const;

 private:
  // Throws InvalidInput unless t_s is finite and >= time_s() (advance_to, advance_past).
  void check_target(double t_s) const;
  // Throws InvalidInput when the start x0 (3 #V, m) crosses itself or is within the
  // self-contact thickness somewhere.
  void check_self_start(const SelfContactBarrier& self, const Eigen::VectorXd& x0) const;
  // Throws InvalidInput when a mesh obstacle's triangles cross the cloth's at x0 (3 #V, m),
  // or an analytic obstacle's sharp edge passes through a cloth triangle.
  void check_body_start(const std::vector<PosedObstacle>& obstacles,
                        const Eigen::VectorXd& x0) const;

  Scene& scene_;
  DrapeOptions options_;
  std::unique_ptr<ClothProblem> problem_;
  std::unique_ptr<CvodeIntegrator> cvode_;
  std::unique_ptr<ImplicitEuler> euler_;
};

}  // namespace fabricdrape
