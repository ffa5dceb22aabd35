// See admissible_newton.hpp. Every op except solve() forwards to SUNDIALS' Newton solver.
#include "fabricdrape/integrate/admissible_newton.hpp"

#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <exception>
#include <optional>

namespace fabricdrape::detail {
namespace {

struct Content {
  SUNNonlinearSolver inner = nullptr;
  AdmissibleFn admissible;
  LastAcceptedFn last_accepted;
  FailureFn on_failure;
  N_Vector y_trial = nullptr;  // y_pred + ycor, the iterate being checked
  N_Vector ycor_ok = nullptr;  // the last correction at which the system could be evaluated
  long refusals = 0;
  long restarts = 0;
  long backtracks = 0;
  // CVODE's callbacks and memory for the solve in progress: the inner solver calls ours
  // with this Content as its `mem`, and ours forward to CVODE's with cvode_mem.
  SUNNonlinSolSysFn sys = nullptr;
  SUNNonlinSolLSetupFn lsetup = nullptr;
  SUNNonlinSolLSolveFn lsolve = nullptr;
  void* cvode_mem = nullptr;
  N_Vector y0 = nullptr;       // the predictor of the solve in progress
  bool have_ok = false;        // ycor_ok holds an evaluable correction of this attempt
  // The cause of the last evaluation failure of this attempt, if any.
  std::optional<NewtonFailure> eval_failure;
};

/// Halvings of a Newton update that left the admissible set, before the failure is passed on.
constexpr int kMaxBacktracks = 3;

Content* content(SUNNonlinearSolver s) { return static_cast<Content*>(s->content); }
SUNNonlinearSolver inner(SUNNonlinearSolver s) { return content(s)->inner; }

SUNNonlinearSolver_Type get_type(SUNNonlinearSolver) { return SUNNONLINEARSOLVER_ROOTFIND; }
int initialize(SUNNonlinearSolver s) { return SUNNonlinSolInitialize(inner(s)); }
int setup(SUNNonlinearSolver s, N_Vector y, void* mem) { return SUNNonlinSolSetup(inner(s), y, mem); }

// The residual at ycor, with two recoveries when the state y0 + ycor cannot be evaluated
// (the problem's f reports a recoverable failure: a node in an obstacle, a cloth pair at a
// gap <= 0):
// - at the start of an attempt (ycor = 0: the BDF predictor itself left the admissible set,
//   an extrapolation through a barrier) the iteration starts from the last accepted state
//   instead, ycor = y_accepted - y0, which is admissible;
// - later (a Newton update overshot into the barrier) the update is halved, up to
//   kMaxBacktracks times, as barrier methods' line searches do (Li et al. 2020, IPC, sec. 3).
// Both are off when the solver was made without a last_accepted callback.
// Either changes only where the iteration starts or how far it steps, not the equations it
// solves, and the converged iterate is still checked by solve() below. The failure is
// passed on when neither recovers (CVODE then renews the Jacobian or shrinks the step).
int sys_wrap(N_Vector ycor, N_Vector res, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  int flag = c.sys(ycor, res, c.cvode_mem);
  const bool at_predictor = flag > 0 && N_VMaxNorm(ycor) == 0.0;
  if (at_predictor && c.last_accepted) {
    c.last_accepted(c.y_trial);
    N_VLinearSum(1.0, c.y_trial, -1.0, c.y0, ycor);
    ++c.restarts;
    flag = c.sys(ycor, res, c.cvode_mem);
  } else if (flag > 0 && c.have_ok && c.last_accepted) {
    for (int k = 0; k < kMaxBacktracks && flag > 0; ++k) {
      N_VLinearSum(0.5, ycor, 0.5, c.ycor_ok, ycor);
      ++c.backtracks;
      flag = c.sys(ycor, res, c.cvode_mem);
    }
  }
  if (flag == 0) {
    N_VScale(1.0, ycor, c.ycor_ok);
    c.have_ok = true;
  } else if (flag > 0) {
    c.eval_failure =
        at_predictor ? NewtonFailure::predictor_inadmissible : NewtonFailure::iterate_inadmissible;
  }
  return flag;
}
int lsetup_wrap(booleantype jbad, booleantype* jcur, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  return c.lsetup(jbad, jcur, c.cvode_mem);
}
int lsolve_wrap(N_Vector b, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  return c.lsolve(b, c.cvode_mem);
}

int solve(SUNNonlinearSolver s, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
          booleantype call_lsetup, void* mem) {
  Content& c = *content(s);
  c.cvode_mem = mem;
  c.y0 = y0;
  c.have_ok = false;
  c.eval_failure.reset();
  const int flag = SUNNonlinSolSolve(inner(s), y0, ycor, w, tol, call_lsetup, &c);
  if (flag > 0 && c.on_failure)
    c.on_failure(c.eval_failure.value_or(NewtonFailure::diverged));
  if (flag != SUN_NLS_SUCCESS) return flag;
  N_VLinearSum(1.0, y0, 1.0, ycor, c.y_trial);  // the state CVODE would accept
  bool ok = false;
  try {
    ok = c.admissible(c.y_trial);
  } catch (...) {
    if (c.on_failure) c.on_failure(NewtonFailure::refused);
    return SUN_NLS_CONV_RECVR;  // treated like an inadmissible state; never across C
  }
  if (ok) return SUN_NLS_SUCCESS;
  ++c.refusals;
  if (c.on_failure) c.on_failure(NewtonFailure::refused);
  return SUN_NLS_CONV_RECVR;
}

int free_solver(SUNNonlinearSolver s) {
  if (s == nullptr) return 0;
  if (Content* c = content(s)) {
    SUNNonlinSolFree(c->inner);
    if (c->y_trial) N_VDestroy(c->y_trial);
    if (c->ycor_ok) N_VDestroy(c->ycor_ok);
    delete c;
  }
  s->content = nullptr;
  SUNNonlinSolFreeEmpty(s);
  return 0;
}

int set_sys_fn(SUNNonlinearSolver s, SUNNonlinSolSysFn f) {
  content(s)->sys = f;
  return SUNNonlinSolSetSysFn(inner(s), f ? sys_wrap : nullptr);
}
int set_lsetup_fn(SUNNonlinearSolver s, SUNNonlinSolLSetupFn f) {
  content(s)->lsetup = f;
  return SUNNonlinSolSetLSetupFn(inner(s), f ? lsetup_wrap : nullptr);
}
int set_lsolve_fn(SUNNonlinearSolver s, SUNNonlinSolLSolveFn f) {
  content(s)->lsolve = f;
  return SUNNonlinSolSetLSolveFn(inner(s), f ? lsolve_wrap : nullptr);
}
int set_ctest_fn(SUNNonlinearSolver s, SUNNonlinSolConvTestFn f, void* data) {
  return SUNNonlinSolSetConvTestFn(inner(s), f, data);
}
int set_max_iters(SUNNonlinearSolver s, int m) { return SUNNonlinSolSetMaxIters(inner(s), m); }
int get_num_iters(SUNNonlinearSolver s, long* n) { return SUNNonlinSolGetNumIters(inner(s), n); }
int get_cur_iter(SUNNonlinearSolver s, int* i) { return SUNNonlinSolGetCurIter(inner(s), i); }
int get_num_conv_fails(SUNNonlinearSolver s, long* n) {
  return SUNNonlinSolGetNumConvFails(inner(s), n);
}

}  // namespace

SUNNonlinearSolver make_admissible_newton(N_Vector y, SUNContext ctx, AdmissibleFn admissible,
                                          LastAcceptedFn last_accepted, FailureFn on_failure) {
  SUNNonlinearSolver in = SUNNonlinSol_Newton(y, ctx);
  if (in == nullptr) return nullptr;
  SUNNonlinearSolver s = SUNNonlinSolNewEmpty(ctx);
  N_Vector trial = N_VClone(y);
  N_Vector ok = N_VClone(y);
  if (s == nullptr || trial == nullptr || ok == nullptr) {
    SUNNonlinSolFree(in);
    if (s) SUNNonlinSolFreeEmpty(s);
    if (trial) N_VDestroy(trial);
    if (ok) N_VDestroy(ok);
    return nullptr;
  }
  auto* c = new Content;
  c->inner = in;
  c->admissible = std::move(admissible);
  c->last_accepted = std::move(last_accepted);
  c->on_failure = std::move(on_failure);
  c->y_trial = trial;
  c->ycor_ok = ok;
  s->content = c;
  s->ops->gettype = get_type;
  s->ops->initialize = initialize;
  s->ops->setup = setup;
  s->ops->solve = solve;
  s->ops->free = free_solver;
  s->ops->setsysfn = set_sys_fn;
  s->ops->setlsetupfn = set_lsetup_fn;
  s->ops->setlsolvefn = set_lsolve_fn;
  s->ops->setctestfn = set_ctest_fn;
  s->ops->setmaxiters = set_max_iters;
  s->ops->getnumiters = get_num_iters;
  s->ops->getcuriter = get_cur_iter;
  s->ops->getnumconvfails = get_num_conv_fails;
  return s;
}

long admissible_newton_refusals(SUNNonlinearSolver nls) {
  if (nls == nullptr || nls->ops->solve != solve || nls->content == nullptr) return 0;
  return content(nls)->refusals;
}

AdmissibleNewtonRecoveries admissible_newton_recoveries(SUNNonlinearSolver nls) {
  if (nls == nullptr || nls->ops->solve != solve || nls->content == nullptr) return {};
  return {content(nls)->restarts, content(nls)->backtracks};
}

}  // namespace fabricdrape::detail
