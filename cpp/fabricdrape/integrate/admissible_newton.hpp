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
// predictor or a Newton update through a barrier) instead of failing the step at once: see
// sys_wrap in admissible_newton.cpp.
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

/// Callback: writes the last accepted state (2n) into y. Empty: no recovery (neither the
/// restart from it nor the halving of updates, see sys_wrap in admissible_newton.cpp).
using LastAcceptedFn = std::function<void(N_Vector y)>;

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
                                          LastAcceptedFn last_accepted = {},
                                          FailureFn on_failure = {});

/// How often a solver made above recovered from an iterate it could not evaluate.
struct AdmissibleNewtonRecoveries {
  long restarts = 0;    ///< inadmissible predictors replaced by the last accepted state
  long backtracks = 0;  ///< halvings of a Newton update
};
AdmissibleNewtonRecoveries admissible_newton_recoveries(SUNNonlinearSolver nls);

/// Converged iterates refused as inadmissible so far by a solver made above (0 for any
/// other solver).
long admissible_newton_refusals(SUNNonlinearSolver nls);

}  // namespace fabricdrape::detail
