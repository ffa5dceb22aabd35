// A Newton nonlinear solver for CVODE that refuses a converged iterate outside the problem's
// admissible set.
//
// CVODE accepts a step at y_n = y_pred + ycor as soon as its Newton iteration has converged;
// f is never evaluated at that final iterate (CVODE 6.4 User Guide, sec. 2.1: the corrector
// is stopped by a convergence test on the last correction). A barrier problem, whose f is
// only defined where every gap is > 0, could therefore accept a state with a node inside an
// obstacle. This solver is SUNDIALS' own Newton solver (SUNNonlinSol_Newton) behind a thin
// forwarding layer whose solve() checks the converged iterate and reports a recoverable
// convergence failure (SUN_NLS_CONV_RECVR) when it is not admissible, so CVODE retries the
// step with a smaller step size (CVODE 6.4 User Guide, sec. 2.1, "convergence failure").
//
// The same layer also recovers from iterates at which the system cannot be evaluated (a BDF
// predictor or a Newton update through a barrier) and from refused converged iterates
// instead of failing the step at once: see sys_wrap and solve in admissible_newton.cpp.
//
// Everything here is SUNDIALS-typed and lives only in libfabricdrape_cvode (see
// cvode_integrator.hpp for why).
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <functional>

namespace fabricdrape::detail {

/// Callback: true if the state y (CVODE's vector, 2n) is admissible.
using AdmissibleFn = std::function<bool(N_Vector y)>;

/// Callback: writes the last accepted state (2n) into y.
using LastAcceptedFn = std::function<void(N_Vector y)>;

/// Callback: the largest fraction f in [0, 1] of the straight path from `from` to `to`
/// (CVODE vectors, 2n; the positions are the first n) along which the problem stays
/// admissible (SecondOrderProblem::safe_fraction).
using SafeFractionFn = std::function<double(N_Vector from, N_Vector to)>;

/// How the solver recovers from iterates at which the system cannot be evaluated (see
/// sys_wrap in admissible_newton.cpp). Without last_accepted: no recovery, every such
/// iterate fails the solve.
struct NewtonRecovery {
  LastAcceptedFn last_accepted;
  /// Restart at an inadmissible BDF predictor y_p: the iteration starts from
  /// y_a + restart_fraction f (y_p - y_a), y_a the last accepted state and f the safe fraction
  /// of the path y_a -> y_p (1 without safe_fraction), or from y_a itself if that start
  /// cannot be evaluated either. restart_fraction in [0, 1).
  bool restart_predictors = true;
  double restart_fraction = 0.5;
  SafeFractionFn safe_fraction;
  /// Restart once from y_a + restart_fraction f (y_c - y_a) when the converged iterate y_c
  /// is refused by the admissible callback (f the safe fraction of y_a -> y_c).
  bool restart_refused = true;
  /// Halve an inadmissible Newton update up to 3 times.
  bool backtrack_updates = false;
};

/// Why a solve failed (the last cause seen in it).
enum class NewtonFailure {
  predictor_inadmissible,  ///< the system could not be evaluated at the BDF predictor
  iterate_inadmissible,    ///< ... at a later Newton iterate (after any halvings)
  diverged,  ///< the iteration did not converge (CVODE's convergence test), or its linear
             ///< setup or solve failed recoverably
  refused,                 ///< it converged to a state the admissible callback refused
};

/// Callback: told the cause just before a solve reports a recoverable failure (CVODE then
/// renews the Jacobian or cuts the step), e.g. to choose the step cut.
using FailureFn = std::function<void(NewtonFailure)>;

/// Creates the solver for vectors like `y` (the solver owns clones). The returned object
/// is freed with SUNNonlinSolFree (which also frees the inner Newton solver). Returns
/// nullptr if SUNDIALS cannot allocate it.
SUNNonlinearSolver make_admissible_newton(N_Vector y, SUNContext ctx, AdmissibleFn admissible,
                                          NewtonRecovery recovery = {},
                                          FailureFn on_failure = {});

/// How often a solver made above recovered from an iterate it could not evaluate.
struct AdmissibleNewtonRecoveries {
  long restarts = 0;    ///< iterations restarted towards the last accepted state (from an
                        ///< inadmissible predictor or a refused converged iterate)
  long backtracks = 0;  ///< halvings of a Newton update
};
AdmissibleNewtonRecoveries admissible_newton_recoveries(SUNNonlinearSolver nls);

/// Converged iterates refused as inadmissible so far by a solver made above (0 for any
/// other solver).
long admissible_newton_refusals(SUNNonlinearSolver nls);

}  // namespace fabricdrape::detail
