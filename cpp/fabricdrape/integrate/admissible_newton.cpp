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
  NewtonRecovery recovery;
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
  SUNNonlinSolConvTestFn ctest = nullptr;
  void* ctest_data = nullptr;
  void* cvode_mem = nullptr;
  bool restarted = false;      // the iteration in progress started away from the predictor
  N_Vector y_a = nullptr;      // the last accepted state, for restarts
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
// gap <= 0), chosen by NewtonRecovery:
// - restart_predictors: at the start of an attempt (ycor = 0: the BDF predictor y_p itself
//   left the admissible set, an extrapolation through a barrier) the iteration starts at
//   y_s = y_a + r f (y_p - y_a) instead, y_a the last accepted state, f the safe fraction of
//   the straight path y_a -> y_p and r = restart_fraction; if y_s cannot be evaluated
//   either (a barrier the path test does not trace), at y_a. The barrier's linearisation
//   at y_s sees the pair that stopped the predictor before the first update; from y_a the
//   first update is the predictor's extrapolation again (measured: Example 1 with
//   self-collision, four sphere radii, 2,641 steps with r = 0.5 against 3,234 with r = 0
//   and 4,095 without restarts, docs/engine.md).
// - backtrack_updates: later (a Newton update overshot into the barrier) the update is
//   halved, up to kMaxBacktracks times, as barrier methods' line searches do (Li et al.
//   2020, IPC, sec. 3).
// Either changes only where the iteration starts or how far it steps, not the equations it
// solves, and the converged iterate is still checked by solve() below. The failure is
// passed on when neither recovers (CVODE then renews the Jacobian or shrinks the step).
// A restart towards `target` (the predictor or a refused iterate): writes the last
// accepted state y_a into c.y_a, counts the restart and returns r f, f the safe fraction of
// y_a -> target and r = restart_fraction (0 if that is not in [0, 1)). The start is then
// y_a + r f (target - y_a).
double begin_restart(Content& c, N_Vector target) {
  const NewtonRecovery& r = c.recovery;
  r.last_accepted(c.y_a);
  double f = r.restart_fraction * (r.safe_fraction ? r.safe_fraction(c.y_a, target) : 1.0);
  if (!(f >= 0.0 && f < 1.0)) f = 0.0;
  ++c.restarts;
  c.restarted = true;
  return f;
}

int sys_wrap(N_Vector ycor, N_Vector res, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  const NewtonRecovery& r = c.recovery;
  const bool at_start = N_VMaxNorm(ycor) == 0.0;  // at the BDF predictor y_p
  int flag = c.sys(ycor, res, c.cvode_mem);
  const bool at_predictor = flag > 0 && at_start;
  if (at_predictor && r.last_accepted && r.restart_predictors) {
    const double f = begin_restart(c, c.y0);
    N_VLinearSum(1.0 - f, c.y_a, f - 1.0, c.y0, ycor);  // y_s - y_p = (1 - f)(y_a - y_p)
    flag = c.sys(ycor, res, c.cvode_mem);
    if (flag > 0 && f > 0.0) {
      N_VLinearSum(1.0, c.y_a, -1.0, c.y0, ycor);  // y_a - y_p
      flag = c.sys(ycor, res, c.cvode_mem);
    }
  } else if (flag == 0 && at_start) {
    c.restarted = false;  // (re)started at the predictor, e.g. CVODE's retry with a new Jacobian
  } else if (flag > 0 && c.have_ok && r.last_accepted && r.backtrack_updates) {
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
// CVODE's convergence test, which takes the norm of the first update as the norm of the
// whole correction y - y_p when it passes at the first iteration (cvode_nls.c,
// cvNlsConvTest: acnrm = del for m = 0), and CVODE's local error estimate is that norm. After
// a restart the correction is not the first update (it includes y_s - y_p), so a pass at the
// first iteration would hide the predictor's error from the error test: the iteration goes
// on to a second update, whose test takes the norm of the whole correction.
int ctest_wrap(SUNNonlinearSolver nls, N_Vector ycor, N_Vector del, realtype tol, N_Vector ewt,
               void* mem) {
  Content& c = *static_cast<Content*>(mem);
  const int flag = c.ctest(nls, ycor, del, tol, ewt, c.ctest_data);
  int m = 0;
  if (flag == SUN_NLS_SUCCESS && c.restarted && SUNNonlinSolGetCurIter(nls, &m) == 0 && m == 0)
    return SUN_NLS_CONTINUE;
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

// Runs the inner Newton solver and checks its converged iterate y_c with the admissible
// callback. With NewtonRecovery::restart_refused, a refused y_c (its path from the last
// accepted state y_a crosses a barrier, or the energy guard refuses it) gets one more
// iteration, with the same Newton matrix, from y_a + r f (y_c - y_a) (f the safe fraction of
// y_a -> y_c, r = restart_fraction): an iterate that went through a barrier solved the
// step's equations on its far side, and a start on the near side can reach the solution
// there. Its result is checked the same way.
int solve(SUNNonlinearSolver s, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
          booleantype call_lsetup, void* mem) {
  Content& c = *content(s);
  const NewtonRecovery& r = c.recovery;
  c.cvode_mem = mem;
  c.y0 = y0;
  c.have_ok = false;
  c.restarted = false;
  c.eval_failure.reset();
  for (int attempt = 0;; ++attempt) {
    const int flag =
        SUNNonlinSolSolve(inner(s), y0, ycor, w, tol, attempt == 0 ? call_lsetup : SUNFALSE, &c);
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
    if (attempt == 0 && r.restart_refused && r.last_accepted) {
      const double f = begin_restart(c, c.y_trial);
      N_VLinearSum(1.0 - f, c.y_a, f, c.y_trial, ycor);  // y_s = y_a + f (y_c - y_a)
      N_VLinearSum(1.0, ycor, -1.0, y0, ycor);         // ycor = y_s - y_p
      c.have_ok = false;
      continue;
    }
    if (c.on_failure) c.on_failure(NewtonFailure::refused);
    return SUN_NLS_CONV_RECVR;
  }
}

int free_solver(SUNNonlinearSolver s) {
  if (s == nullptr) return 0;
  if (Content* c = content(s)) {
    SUNNonlinSolFree(c->inner);
    if (c->y_trial) N_VDestroy(c->y_trial);
    if (c->ycor_ok) N_VDestroy(c->ycor_ok);
    if (c->y_a) N_VDestroy(c->y_a);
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
  content(s)->ctest = f;
  content(s)->ctest_data = data;
  return SUNNonlinSolSetConvTestFn(inner(s), f ? ctest_wrap : nullptr, content(s));
}
int set_max_iters(SUNNonlinearSolver s, int m) { return SUNNonlinSolSetMaxIters(inner(s), m); }
int get_num_iters(SUNNonlinearSolver s, long* n) { return SUNNonlinSolGetNumIters(inner(s), n); }
int get_cur_iter(SUNNonlinearSolver s, int* i) { return SUNNonlinSolGetCurIter(inner(s), i); }
int get_num_conv_fails(SUNNonlinearSolver s, long* n) {
  return SUNNonlinSolGetNumConvFails(inner(s), n);
}

}  // namespace

SUNNonlinearSolver make_admissible_newton(N_Vector y, SUNContext ctx, AdmissibleFn admissible,
                                          NewtonRecovery recovery, FailureFn on_failure) {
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
  c->recovery = std::move(recovery);
  c->y_a = N_VClone(y);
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
