// See admissible_newton.hpp. Every op except solve() forwards to SUNDIALS' Newton solver.
#include "fabricdrape/integrate/admissible_newton.hpp"

#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <exception>

namespace fabricdrape::detail {
namespace {

struct Content {
  SUNNonlinearSolver inner = nullptr;
  AdmissibleFn admissible;
  ProjectFn project;
  N_Vector y_trial = nullptr;  // y_pred + ycor, the iterate being checked
  long refusals = 0;
  // CVODE's own callbacks and memory: the inner solver is handed this Content as its `mem`
  // and calls the forwarding functions below, which pass CVODE's memory on.
  SUNNonlinSolSysFn sys = nullptr;
  SUNNonlinSolLSetupFn lsetup = nullptr;
  SUNNonlinSolLSolveFn lsolve = nullptr;
  void* cv_mem = nullptr;
  N_Vector y_pred = nullptr;  // the predictor of the solve in progress (CVODE's zn[0])
  N_Vector ycor = nullptr;    // the correction being iterated (CVODE's acor)
  int projections_this_solve = 0;
  // Limiting of Newton updates: the full update of the last iteration, if it was limited.
  LimitFn limit;
  N_Vector full_delta = nullptr;
  bool limited = false;
  SUNNonlinSolConvTestFn ctest = nullptr;
  void* ctest_data = nullptr;
};

Content* content(SUNNonlinearSolver s) { return static_cast<Content*>(s->content); }
SUNNonlinearSolver inner(SUNNonlinearSolver s) { return content(s)->inner; }

/// Projections per solve: the start and the iterate after a Jacobian renewal, at most.
constexpr int kMaxProjectionsPerSolve = 2;

// The residual G(ycor). When f refuses y_pred + ycor (a recoverable failure, e.g. the BDF
// predictor extrapolated a node into an obstacle) the problem may move the iterate to an
// admissible one; G is then evaluated there and the Newton iteration goes on from it,
// instead of failing the step (admissible_newton.hpp).
int forward_sys(N_Vector ycor, N_Vector res, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  int r = c.sys(ycor, res, c.cv_mem);
  if (r <= 0 || !c.project || c.projections_this_solve >= kMaxProjectionsPerSolve) return r;
  N_VLinearSum(1.0, c.y_pred, 1.0, ycor, c.y_trial);
  bool moved = false;
  try {
    moved = c.project(c.y_trial);
  } catch (...) {
    return r;  // keep the original recoverable failure; never across C
  }
  if (!moved) return r;
  ++c.projections_this_solve;
  N_VLinearSum(1.0, c.y_trial, -1.0, c.y_pred, ycor);
  return c.sys(ycor, res, c.cv_mem);
}
int forward_lsetup(booleantype jbad, booleantype* jcur, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  return c.lsetup(jbad, jcur, c.cv_mem);
}
// The Newton update b. The problem may shorten it (when it would close most of a node's gap
// to an obstacle); the full update is kept for the convergence test (forward_ctest).
int forward_lsolve(N_Vector b, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  c.limited = false;
  const int r = c.lsolve(b, c.cv_mem);
  if (r != 0 || !c.limit) return r;
  N_VLinearSum(1.0, c.y_pred, 1.0, c.ycor, c.y_trial);
  N_VScale(1.0, b, c.full_delta);
  try {
    c.limited = c.limit(c.y_trial, b);
  } catch (...) {
    N_VScale(1.0, c.full_delta, b);  // keep the full update; never across C
    c.limited = false;
  }
  return 0;
}
// CVODE's convergence test, on the full update (its rate estimate and divergence test
// then see the Newton map's own corrections). A limited iterate is never declared
// converged: the iteration goes on from it.
int forward_ctest(SUNNonlinearSolver nls, N_Vector ycor, N_Vector delta, realtype tol,
                  N_Vector ewt, void* mem) {
  Content& c = *static_cast<Content*>(mem);
  const int r = c.ctest(nls, ycor, c.limited ? c.full_delta : delta, tol, ewt, c.ctest_data);
  return (c.limited && r == SUN_NLS_SUCCESS) ? SUN_NLS_CONTINUE : r;
}

SUNNonlinearSolver_Type get_type(SUNNonlinearSolver) { return SUNNONLINEARSOLVER_ROOTFIND; }
int initialize(SUNNonlinearSolver s) { return SUNNonlinSolInitialize(inner(s)); }
int setup(SUNNonlinearSolver s, N_Vector y, void* mem) {
  content(s)->cv_mem = mem;
  return SUNNonlinSolSetup(inner(s), y, content(s));
}

int solve(SUNNonlinearSolver s, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
          booleantype call_lsetup, void* mem) {
  Content& c = *content(s);
  c.cv_mem = mem;
  c.y_pred = y0;
  c.ycor = ycor;
  c.limited = false;
  c.projections_this_solve = 0;
  const int flag = SUNNonlinSolSolve(inner(s), y0, ycor, w, tol, call_lsetup, &c);
  if (flag != SUN_NLS_SUCCESS) return flag;
  N_VLinearSum(1.0, y0, 1.0, ycor, c.y_trial);  // the state CVODE would accept
  bool ok = false;
  try {
    ok = c.admissible(c.y_trial);
  } catch (...) {
    return SUN_NLS_CONV_RECVR;  // treated like an inadmissible state; never across C
  }
  if (ok) return SUN_NLS_SUCCESS;
  ++c.refusals;
  return SUN_NLS_CONV_RECVR;
}

int free_solver(SUNNonlinearSolver s) {
  if (s == nullptr) return 0;
  if (Content* c = content(s)) {
    SUNNonlinSolFree(c->inner);
    if (c->y_trial) N_VDestroy(c->y_trial);
    if (c->full_delta) N_VDestroy(c->full_delta);
    delete c;
  }
  s->content = nullptr;
  SUNNonlinSolFreeEmpty(s);
  return 0;
}

int set_sys_fn(SUNNonlinearSolver s, SUNNonlinSolSysFn f) {
  content(s)->sys = f;
  return SUNNonlinSolSetSysFn(inner(s), forward_sys);
}
int set_lsetup_fn(SUNNonlinearSolver s, SUNNonlinSolLSetupFn f) {
  content(s)->lsetup = f;
  return SUNNonlinSolSetLSetupFn(inner(s), f ? forward_lsetup : nullptr);
}
int set_lsolve_fn(SUNNonlinearSolver s, SUNNonlinSolLSolveFn f) {
  content(s)->lsolve = f;
  return SUNNonlinSolSetLSolveFn(inner(s), f ? forward_lsolve : nullptr);
}
int set_ctest_fn(SUNNonlinearSolver s, SUNNonlinSolConvTestFn f, void* data) {
  content(s)->ctest = f;
  content(s)->ctest_data = data;
  return SUNNonlinSolSetConvTestFn(inner(s), f ? forward_ctest : nullptr, content(s));
}
int set_max_iters(SUNNonlinearSolver s, int m) { return SUNNonlinSolSetMaxIters(inner(s), m); }
int get_num_iters(SUNNonlinearSolver s, long* n) { return SUNNonlinSolGetNumIters(inner(s), n); }
int get_cur_iter(SUNNonlinearSolver s, int* i) { return SUNNonlinSolGetCurIter(inner(s), i); }
int get_num_conv_fails(SUNNonlinearSolver s, long* n) {
  return SUNNonlinSolGetNumConvFails(inner(s), n);
}

}  // namespace

SUNNonlinearSolver make_admissible_newton(N_Vector y, SUNContext ctx, AdmissibleFn admissible,
                                          ProjectFn project, LimitFn limit) {
  SUNNonlinearSolver in = SUNNonlinSol_Newton(y, ctx);
  if (in == nullptr) return nullptr;
  SUNNonlinearSolver s = SUNNonlinSolNewEmpty(ctx);
  N_Vector trial = N_VClone(y);
  N_Vector full = N_VClone(y);
  if (s == nullptr || trial == nullptr || full == nullptr) {
    SUNNonlinSolFree(in);
    if (s) SUNNonlinSolFreeEmpty(s);
    if (trial) N_VDestroy(trial);
    if (full) N_VDestroy(full);
    return nullptr;
  }
  auto* c = new Content;
  c->inner = in;
  c->admissible = std::move(admissible);
  c->project = std::move(project);
  c->y_trial = trial;
  c->full_delta = full;
  c->limit = std::move(limit);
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

}  // namespace fabricdrape::detail
