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
//
// It also repairs a Newton iterate at which f refused to evaluate. CVODE starts its Newton
// iteration at the BDF predictor, an extrapolation of the last steps, which puts a node
// that is landing on an obstacle inside it; f refuses that state and CVODE cuts the step by
// its convergence-failure factor (4x), although the corrected state would have been
// outside. Measured on the seed's Example 1 (50 x 50 nodes, first 0.4 s), 43 of the 48
// failed steps were of this kind. Given a projection, the residual G is then re-evaluated
// once at the projected iterate and the iteration continues from there: the step is still
// accepted only if Newton converges and the converged state is admissible, so the solution
// is CVODE's (a different starting point of the same iteration), only found more often.
//
// And it limits Newton updates that would carry a node most of the way into an obstacle.
// CVODE's Newton iteration has no line search; an update that leaves a node a small
// fraction of its gap away meets a barrier force orders of magnitude larger at the next
// residual, the next update is larger still, and CVODE sees divergence (its correction more
// than doubled) and cuts the step. Logged over the first 0.3 s of the same run, 70 of 85
// Newton failures were such divergences, with iterates at 10 to 1e12 m/s. The problem may
// shorten the update (SecondOrderProblem::limit_update); the convergence test is made on
// the full update and a shortened iterate is never declared converged, so the accepted
// state is a root of the same BDF system: this is a damped Newton step whose damping is
// the step filter of Li et al. 2020, "Incremental Potential Contact", sec. 4 (keep part of
// every gap), without IPC's energy line search.
//
// The inner solver is handed this wrapper's content as its `mem` argument, so that the
// residual, setup and solve callbacks pass through here; they forward CVODE's own memory.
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
/// Callback: moves the state y (2n) in place to one f can evaluate; true if it changed y.
using ProjectFn = std::function<bool(N_Vector y)>;
/// Callback: given the iterate y (2n) and the Newton update delta (2n), shortens delta in
/// place where it would take y too far (too close to an obstacle); true if it changed it.
using LimitFn = std::function<bool(N_Vector y, N_Vector delta)>;

/// Creates the solver for vectors like `y` (the solver owns a clone). `project` and `limit`
/// may be empty (no repair of refused iterates, no limiting of updates). The returned object
/// is freed with SUNNonlinSolFree (which also frees the inner Newton solver). Returns
/// nullptr if SUNDIALS cannot allocate it.
SUNNonlinearSolver make_admissible_newton(N_Vector y, SUNContext ctx, AdmissibleFn admissible,
                                          ProjectFn project = {}, LimitFn limit = {});

/// Converged iterates refused as inadmissible so far by a solver made above (0 for any
/// other solver).
long admissible_newton_refusals(SUNNonlinearSolver nls);

}  // namespace fabricdrape::detail
