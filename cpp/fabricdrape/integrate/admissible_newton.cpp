// See admissible_newton.hpp. Every op except solve() forwards to SUNDIALS' Newton solver.
#include "fabricdrape/integrate/admissible_newton.hpp"

#include <sunnonlinsol/sunnonlinsol_newton.h>

#include <exception>

namespace fabricdrape::detail {
namespace {

struct Content {
  SUNNonlinearSolver inner = nullptr;
  AdmissibleFn admissible;
  N_Vector y_trial = nullptr;  // y_pred + ycor, the iterate being checked
  long refusals = 0;
};

Content* content(SUNNonlinearSolver s) { return static_cast<Content*>(s->content); }
SUNNonlinearSolver inner(SUNNonlinearSolver s) { return content(s)->inner; }

SUNNonlinearSolver_Type get_type(SUNNonlinearSolver) { return SUNNONLINEARSOLVER_ROOTFIND; }
int initialize(SUNNonlinearSolver s) { return SUNNonlinSolInitialize(inner(s)); }
int setup(SUNNonlinearSolver s, N_Vector y, void* mem) { return SUNNonlinSolSetup(inner(s), y, mem); }

int solve(SUNNonlinearSolver s, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol,
          booleantype call_lsetup, void* mem) {
  const int flag = SUNNonlinSolSolve(inner(s), y0, ycor, w, tol, call_lsetup, mem);
  if (flag != SUN_NLS_SUCCESS) return flag;
  Content& c = *content(s);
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
    delete c;
  }
  s->content = nullptr;
  SUNNonlinSolFreeEmpty(s);
  return 0;
}

int set_sys_fn(SUNNonlinearSolver s, SUNNonlinSolSysFn f) { return SUNNonlinSolSetSysFn(inner(s), f); }
int set_lsetup_fn(SUNNonlinearSolver s, SUNNonlinSolLSetupFn f) {
  return SUNNonlinSolSetLSetupFn(inner(s), f);
}
int set_lsolve_fn(SUNNonlinearSolver s, SUNNonlinSolLSolveFn f) {
  return SUNNonlinSolSetLSolveFn(inner(s), f);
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

SUNNonlinearSolver make_admissible_newton(N_Vector y, SUNContext ctx, AdmissibleFn admissible) {
  SUNNonlinearSolver in = SUNNonlinSol_Newton(y, ctx);
  if (in == nullptr) return nullptr;
  SUNNonlinearSolver s = SUNNonlinSolNewEmpty(ctx);
  N_Vector trial = N_VClone(y);
  if (s == nullptr || trial == nullptr) {
    SUNNonlinSolFree(in);
    if (s) SUNNonlinSolFreeEmpty(s);
    if (trial) N_VDestroy(trial);
    return nullptr;
  }
  s->content = new Content{in, std::move(admissible), trial, 0};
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
