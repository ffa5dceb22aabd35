// Work counters and timings shared by the time integrators (CvodeIntegrator, ImplicitEuler).
#pragma once

namespace fabricdrape {

/// Counters since construction or the last reinit(). Counts are events; times are wall-clock
/// seconds (std::chrono::steady_clock) spent inside the named calls.
struct IntegratorStats {
  long steps = 0;                           ///< accepted time steps
  long rhs_evals = 0;                       ///< calls of SecondOrderProblem::forces
  long jacobian_evals = 0;                  ///< calls of SecondOrderProblem::force_jacobians
  long forced_jacobian_updates = 0;         ///< Jacobians renewed because the problem said stale
  long factorizations = 0;                  ///< numeric factorisations of M - g C - g^2 K
  long ldlt_factorizations = 0;             ///< of which symmetric LDL^T (the rest: LU)
  long cholesky_failures = 0;               ///< Cholesky attempts refused (A not SPD): LDL^T/LU used
  long symbolic_analyses = 0;               ///< symbolic analyses (pattern changed or first)
  long linear_solves = 0;                   ///< back-substitutions with the reduced matrix
  long nonlinear_iterations = 0;            ///< Newton iterations
  /// Failed Newton solves (step retried or error). For CVODE these include its Newton
  /// solver's own retries with a fresh Jacobian at the same step (CVODE's
  /// CVodeGetNumNonlinSolvConvFails), so they outnumber the step cuts: on Example 1 (1a,
  /// radius 0.125 m, every cut 0.25, 2026-12-22) 366 failures against 117 cuts
  /// (inadmissible_predictors + newton_divergences + inadmissible_iterates).
  long nonlinear_convergence_failures = 0;
  long error_test_failures = 0;             ///< local error test failures (CVODE only)
  /// Converged Newton iterates refused because the problem found them inadmissible (CVODE
  /// only; counted among nonlinear_convergence_failures, the step is retried smaller).
  long inadmissible_iterates = 0;
  /// CVODE only: failed attempts of a step (each cut the step, after CVODE's own retry with
  /// a fresh Jacobian) because the BDF predictor could not be evaluated, and because the
  /// Newton iteration diverged or one of its updates could not be evaluated. With the
  /// refused converged states (inadmissible_iterates) these are all of the step's cuts.
  long inadmissible_predictors = 0;
  long newton_divergences = 0;
  /// CVODE only (CvodeOptions::restart_inadmissible_predictors, restart_refused_iterates,
  /// backtrack_inadmissible_updates): Newton iterations restarted towards the last accepted
  /// state because the BDF predictor was inadmissible or the converged iterate was refused,
  /// halvings of Newton updates that were inadmissible, and Jacobians evaluated at the last
  /// accepted state because the Newton start was.
  long newton_restarts = 0;
  long newton_backtracks = 0;
  long jacobians_at_accepted_state = 0;
  double last_step_s = 0.0;                 ///< size of the last accepted step, s
  /// BDF order of the last accepted step (CVODE's CVodeGetLastOrder; 1 for implicit Euler;
  /// 0 before the first step).
  int last_order = 0;
  double current_time_s = 0.0;              ///< time of the last accepted state, s
  double forces_time_s = 0.0;               ///< wall time in forces(), s
  double jacobians_time_s = 0.0;            ///< wall time in force_jacobians(), s
  double factorization_time_s = 0.0;        ///< wall time assembling + factorising, s
  double solve_time_s = 0.0;                ///< wall time in back-substitutions, s
};

}  // namespace fabricdrape
