// Variable-step, variable-order BDF integration of M a = F(t, x, v) with SUNDIALS CVODE.
//
// The state is y = [x; v] (2n). Newton's linear systems are solved exactly through the
// reduced n x n matrix M - gamma C - gamma^2 K (derivation in cvode_integrator.cpp), so the
// cost per factorisation is that of one sparse n x n factorisation, not 2n x 2n. No SUNDIALS
// type appears here (pimpl): SUNDIALS lives only inside libfabricdrape_cvode with hidden
// symbols, because Debian's libSimTKmath exports an older CPodes under the same names.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "fabricdrape/integrate/export.hpp"
#include "fabricdrape/integrate/integrator_stats.hpp"
#include "fabricdrape/integrate/second_order_problem.hpp"

namespace fabricdrape {

/// The weighted norm of CVODE's error test and Newton convergence test.
/// - rms: CVODE's own, the weighted RMS over all 2 #dofs components, in which one
///   component's error counts 1/sqrt(2 #dofs). Measured on the default shawl (432 nodes):
///   after a 0.8 ms force pulse (1,200 m/s^2) on a free corner node, BDF's extrapolated
///   history kept accelerating it at 300-1,000 m/s^2 against its force of -10 m/s^2 for
///   eight steps, to 3.8 m/s, each step passing the RMS error test (0.5) while that node's
///   own error was about 15 tolerances. docs/engine.md, "At rest".
/// - per_node: the largest weighted RMS over the coordinate triples (a node's position, a
///   node's velocity). No node may be wrong by more than the tolerance; on a drape in motion
///   every landing node then sets the step (Example 1 took 8,245 steps to 0.6 s, against 787).
/// - blended: max(rms, per_node / kBlendedNormNodeFactor): the RMS test, but no node's error
///   may exceed kBlendedNormNodeFactor tolerances. Measured on Example 1 with self-collision
///   (50 x 50, 0.1 s stops): with the RMS norm a node was launched at 127 m/s within 0.25 ms
///   off a cloth pair at a 0.9 um gap (the barrier can give about 4 m/s per unit of pair
///   weight) and drove another pair to a gap of 1e-17 m, where the run stalled; with the
///   blended norm that run passed.
///   No norm prevents such stalls by itself (py/sphere.py's Example 1 stalled with blended
///   and passed with rms): the steps that launched those nodes added energy, which the
///   drape's energy guard now refuses (ClothProblem). Without self-collision Example 1 took
///   1,712-1,877 steps with blended against 2,400-3,330 with rms (three start heights
///   each). docs/engine.md.
enum class ErrorNorm { rms, per_node, blended };
/// The per-node allowance of ErrorNorm::blended, in tolerances.
inline constexpr double kBlendedNormNodeFactor = 10.0;

/// Accepted steps in a row shorter than CvodeOptions::stall_step_s that end an integration.
inline constexpr int kStallSteps = 20;

/// Settings of CvodeIntegrator. The error test is per component
/// |err_i| <= rtol |y_i| + atol_i with atol_i = atol_position_m for x, atol_velocity_m_s for v.
struct CvodeOptions {
  double rtol = 1e-5;               ///< relative tolerance, > 0 (dimensionless)
  double atol_position_m = 1e-6;    ///< absolute tolerance on positions, > 0, m
  double atol_velocity_m_s = 1e-5;  ///< absolute tolerance on velocities, > 0, m/s
  double max_step_s = 0.0;          ///< largest step, s; 0 = unlimited
  double initial_step_s = 0.0;      ///< first step, s; 0 = CVODE's own estimate
  /// Stall guard, s (>= 0; 0 = off): when kStallSteps accepted steps in a row are shorter
  /// than this, advance_to/advance_past stop with SimulationError (naming the last refused
  /// trial state) and keep the last accepted state. Why: measured on Example 1 with
  /// self-collision (50 x 50, 0.1 s stops), a node reached a cloth triangle at a gap of
  /// about 1e-17 m at t = 0.4829 s; every longer trial step was refused (gap <= 0), CVODE
  /// went on with accepted steps of 1e-20 s and took 17,000 of them in 15 minutes without
  /// advancing. No cloth dynamics needs steps below 1e-10 s (the stiffest contact in the
  /// examples resolves at about 1e-6 s). Not CVODE's hmin (CVodeSetMinStep): that also
  /// bounds the single short step that lands on a stop time, and so changes ordinary runs
  /// (the harmonic oscillator test's error went from 0.95e-6 to 1.54e-6 with hmin 1e-10).
  double stall_step_s = 1e-10;
  long max_num_steps = 100000;      ///< max accepted steps per advance_to() call, > 0
  int max_order = 5;                ///< max BDF order, 1..5
  /// CVODE's BDF stability limit detection (CVodeSetStabLimDet): lowers the order when
  /// an oscillatory mode sits near the edge of BDF3-5's stability region.
  bool stability_limit_detection = false;
  /// When the problem cannot be evaluated at the BDF predictor y_p (ForceStatus::
  /// inadmissible: an extrapolation through a barrier), restart the Newton iteration within
  /// the step instead of failing it: from y_a + predictor_restart_fraction f (y_p - y_a),
  /// y_a the last accepted state and f the problem's safe fraction of the straight path
  /// y_a -> y_p (SecondOrderProblem::safe_fraction), or from y_a if that start cannot be
  /// evaluated either; the Jacobian is then evaluated at the start (admissible_newton.hpp).
  /// Off: such a predictor fails the attempt, and CVODE cuts the step by
  /// convergence_failure_step_factor. Measured on Example 1 with self-collision (50 x 50,
  /// 2 s, four sphere radii): 2,641 steps in all against 4,095 off, and 3,234 with the
  /// restart from y_a itself (fraction 0); Newton failures 688 against 1,536
  /// (docs/engine.md, Integration).
  bool restart_inadmissible_predictors = true;
  /// In [0, 1): where on the safe part of the path a restart starts (0: y_a), here and for
  /// restart_refused_iterates.
  double predictor_restart_fraction = 0.5;
  /// When the converged Newton iterate y_c is refused (admissible(): its straight path from
  /// y_a crosses a barrier, or the energy guard), iterate once more, with the same Newton
  /// matrix, from y_a + predictor_restart_fraction f (y_c - y_a), f the safe fraction of
  /// y_a -> y_c, before failing the attempt; that result is checked the same way. Measured on
  /// Example 1 with self-collision (two sphere radii, with the predictor restart): 1,068
  /// steps against 1,254 off, 1,162 factorisations against 1,358; both restarts, four radii:
  /// 2,114 steps against 4,095 with neither (docs/engine.md).
  bool restart_refused_iterates = true;
  /// When a later Newton update cannot be evaluated, halve it up to 3 times before failing
  /// the attempt. Off by default: with the restart from y_a, Example 1 with self-collision
  /// took 12 % fewer steps but 26 % more right-hand sides and 10 % more time (four radii,
  /// docs/engine.md); with the blended norm it stalled (refused CCD steps, and a converged
  /// state that added 0.0026 J in a 3e-12 s step).
  bool backtrack_inadmissible_updates = false;
  int max_nonlinear_iterations = 3;  ///< Newton iterations per step before it fails (CVODE: 3)
  double nonlinear_convergence_coefficient = 0.1;  ///< CVODE's Newton tolerance factor (0.1)
  /// Factor on the step size after a Newton failure, in (0, 1) (CVODE's eta_cf,
  /// CVodeSetEtaConvFail; CVODE's default 0.25): when the BDF predictor could not be
  /// evaluated, when the converged state was refused (admissible()), and after every further
  /// failure of the same step, whatever its cause.
  double convergence_failure_step_factor = 0.25;
  /// Factor on the step size, in (0, 1), after the first Newton failure of a step when the
  /// iteration diverged or one of its updates could not be evaluated (its cause is then the
  /// Newton matrix or the step's length, not a barrier the predicted state already crossed).
  /// Measured on Example 1 (50 x 50 cloth on a sphere, 2 s, radii 0.1248-0.1252 m, nine
  /// runs, 2026-12-22): 0.5 took 13,439 steps and 10,299 factorisations in all against
  /// 14,454 and 11,052 with 0.25 (-7 %; 7 of the 9 runs fewer steps); 0.7 fewer steps again
  /// but more Jacobians and factorisations than 0.5 (five runs). A milder cut after every
  /// failure stalls: with 0.5 for refused predictors too, Example 1 stopped at t = 0.45 s
  /// after ten refused predictors in a row (docs/engine.md).
  double divergence_step_factor = 0.5;
  /// The norm of CVODE's error test and Newton convergence test (ErrorNorm); needs
  /// 3 | #dofs for per_node and blended, else CVODE's RMS is kept.
  ErrorNorm error_norm = ErrorNorm::rms;
  /// CVODE's vector operations from this library (serial_vector_ops.hpp) instead of
  /// SUNDIALS's, which Debian 12 builds without optimisation. The same arithmetic: a run
  /// takes bit for bit the same steps either way (false is kept for that comparison and for
  /// benchmarks).
  bool compiled_vector_ops = true;
};

/// CVODE (BDF, Newton) on a SecondOrderProblem, with a sparse direct solve of the reduced
/// Newton matrix (SimplicialLDLT if K and C are symmetric, else SparseLU). CVODE decides
/// when to re-evaluate the Jacobians and refactorise (its linear-solver setup); both happen
/// only there.
///
/// Errors: every CVODE failure throws SimulationError naming the CVODE flag (e.g.
/// CV_TOO_MUCH_WORK, CV_CONV_FAILURE, CV_ERR_FAILURE, CV_REPTD_RHSFUNC_ERR) with the time and
/// step size and CVODE's own message (CVODE prints nothing to stderr). An exception thrown by
/// the problem is rethrown unchanged. In both cases t(), x(), v() still hold the last
/// accepted state, and the integrator can continue from it (e.g. after reinit()).
/// ForceStatus::inadmissible and non-finite forces make CVODE retry with a smaller step.
///
/// The problem must outlive the integrator. Not copyable; not thread-safe.
class FABRICDRAPE_CVODE_API CvodeIntegrator {
 public:
  /// Starts at t0 (s) with x0 (n, m) and v0 (n, m/s). Throws InvalidInput on wrong sizes,
  /// non-finite values, non-positive masses or invalid options (all violations at once).
  CvodeIntegrator(SecondOrderProblem& problem, double t0_s,
                  const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                  const Eigen::Ref<const Eigen::VectorXd>& v0_m_s,
                  const CvodeOptions& options = CvodeOptions());
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Integrates up to exactly t_out (s, >= t()). Internally one CVODE step at a time with
  /// t_out as stop time (CV_ONE_STEP + CVodeSetStopTime, rather than CV_NORMAL's
  /// interpolation) so that on_step_accepted sees every accepted state and the final state
  /// is an integrated one at t_out. Throws SimulationError after max_num_steps steps.
  void advance_to(double t_out_s);

  /// Integrates until t() >= t_out (s, >= t()) without making CVODE stop at t_out, but never
  /// past t_stop (s, >= t_out; CVODE lands exactly on it when a step would cross it): t()
  /// ends in [t_out, min(t_out + h, t_stop)]. For following a run (a progress display)
  /// without shortening steps (every exact stop shortens one and changes gamma: 100 ticks
  /// over 4 periods of an oscillator took 846 steps with exact stops, 538 without). On a
  /// chaotic drape the output schedule mostly changes which trajectory is taken: Example 1
  /// (2 s) took 2,540 steps with exact stops every 0.02 s, 1,840 every 0.1 s and 3,308 with
  /// free 0.02 s ticks. Same errors as advance_to.
  void advance_past(double t_out_s, double t_stop_s);

  /// Takes one CVODE step (CV_ONE_STEP, no stop time) and returns the reached time, s.
  /// `horizon_s` (> 0) is how far the caller expects to integrate; CVODE uses it only to
  /// estimate the very first step size when options.initial_step_s is 0 (with no horizon
  /// its estimate is unbounded).
  double step(double horizon_s = 1.0);

  /// Restarts at (t, x, v) (sizes as in the constructor), keeping problem and options;
  /// CVODE's history (order, step size) and all stats are reset.
  void reinit(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
              const Eigen::Ref<const Eigen::VectorXd>& v_m_s);

  double t() const;                ///< time of the last accepted state, s
  const Eigen::VectorXd& x() const;  ///< positions of the last accepted state, n, m
  const Eigen::VectorXd& v() const;  ///< velocities of the last accepted state, n, m/s
  IntegratorStats stats() const;   ///< counters and timings since construction/reinit
  /// Indices into y = [x; v] (2n) of the `count` components with the largest weighted local
  /// error estimate of the last step (what limits the step size), largest first.
  std::vector<Eigen::Index> step_limiting_components(int count) const;
  const CvodeOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fabricdrape
