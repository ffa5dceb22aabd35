// CVODE 6.4 driver for M a = F(t, x, v); see cvode_integrator.hpp.
//
// Linear algebra. CVODE integrates y' = f(t, y) with y = [x; v] and f = [v; M^-1 F]. Its
// Newton iteration needs solves with I - gamma J, where gamma = h * l1 (step size times the
// BDF coefficient) and
//     J = df/dy = [[0, I], [M^-1 K, M^-1 C]],   K = dF/dx, C = dF/dv.
// Writing d = [dx; dv] and r = [r_x; r_v], (I - gamma J) d = r reads
//     dx - gamma dv                           = r_x                  (1)
//     -gamma M^-1 K dx + dv - gamma M^-1 C dv = r_v                  (2)
// (1) gives dx = r_x + gamma dv. Multiply (2) by M and substitute dx:
//     M dv - gamma C dv - gamma K (r_x + gamma dv) = M r_v
//     (M - gamma C - gamma^2 K) dv = M r_v + gamma K r_x             (3)
// so one n x n solve with A = M - gamma C - gamma^2 K gives dv exactly, then dx from (1).
// For a conservative force K = -Hessian and for viscous damping C = -D, so A = M + gamma D +
// gamma^2 H, symmetric positive definite when H and D are (hence LDL^T); friction or
// follower forces make K or C non-symmetric (hence LU). Standard in implicit cloth: Baraff &
// Witkin 1998, "Large steps in cloth simulation", eq. 18 is the same reduction for backward
// Euler (gamma = h).
//
// How the custom linear solver is driven. SUNDIALS' SUNLINEARSOLVER_MATRIX_EMBEDDED type
// was considered: CVLS then disables its setup call altogether (cvLsInitialize sets
// cv_lsetup = NULL for that type, and cvLsSetup returns at once), so CVODE could not tell
// the solver when to re-evaluate the Jacobian or refactorise; the solver would have to
// refactorise on every solve. Instead this file uses CVLS's documented matrix-based path:
// a SUNLINEARSOLVER_DIRECT solver with a placeholder SUNMatrix and a user linear-system
// function (CVodeSetLinSysFn). CVODE calls that function in its setup with gamma and
// jok (may the old Jacobian be reused?), exactly as for its own matrices; we evaluate K, C
// when !jok and then factorise A(gamma) in SUNLinSolSetup. Between setups CVODE keeps using
// the old factorisation and corrects for a changed gamma itself (CVLS "solution scaling"
// for BDF, factor 2 / (1 + gamma / gamma_setup)). The placeholder matrix carries no data:
// with a user linsys function CVLS never touches it.
#include "fabricdrape/integrate/initial_state.hpp"  // first: error types with default visibility

#include "fabricdrape/integrate/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <string>

#include "fabricdrape/integrate/admissible_newton.hpp"
#include "fabricdrape/integrate/reduced_system.hpp"
#include "fabricdrape/integrate/serial_vector_ops.hpp"

namespace fabricdrape {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// "CV_TOO_MUCH_WORK" for -1 etc.; CVodeGetReturnFlagName returns a malloc'ed string.
std::string flag_name(int flag) {
  char* name = CVodeGetReturnFlagName(flag);
  if (name == nullptr) return "CVODE flag " + std::to_string(flag);
  std::string s(name);
  std::free(name);
  return s;
}

/// Far-future stop time used to switch the stop time off (SUNDIALS 6.4 has no
/// CVodeClearStopTime). Finite so that CVODE's (tstop - t) * h tests stay finite.
constexpr double kNoStopTime = 1e300;


// CVODE's weighted norm replaced (CvodeOptions::error_norm, ErrorNorm): per node, the
// largest weighted RMS sqrt(sum_k (x_k w_k)^2 / 3) over consecutive triples of components;
// blended, the larger of CVODE's RMS over all components and the per-node norm divided by
// kBlendedNormNodeFactor. NaN if any component is NaN (CVODE then fails the test, as with
// its own norm).
template <bool Blended>
realtype node_wrms_norm(N_Vector xv, N_Vector wv) {
  const double* x = N_VGetArrayPointer(xv);
  const double* w = N_VGetArrayPointer(wv);
  const sunindextype len = N_VGetLength(xv);
  double worst = 0.0, sum = 0.0;
  for (sunindextype i = 0; i + 2 < len; i += 3) {
    const double a = x[i] * w[i], b = x[i + 1] * w[i + 1], c = x[i + 2] * w[i + 2];
    const double s = a * a + b * b + c * c;
    if (std::isnan(s)) return s;
    worst = std::max(worst, s);
    sum += s;
  }
  const double node = std::sqrt(worst / 3.0);
  if (!Blended) return node;
  return std::max(len > 0 ? std::sqrt(sum / static_cast<double>(len)) : 0.0,
                  node / kBlendedNormNodeFactor);
}
}  // namespace

struct CvodeIntegrator::Impl {
  SecondOrderProblem& problem;
  CvodeOptions options;
  Eigen::Index n;
  Eigen::VectorXd masses, inv_masses;

  // Last accepted state (what the accessors return).
  double t = 0.0;
  Eigen::VectorXd x, v;

  // SUNDIALS objects, owned.
  SUNContext ctx = nullptr;
  void* cvode = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix placeholder = nullptr;
  SUNLinearSolver ls = nullptr;
  SUNNonlinearSolver nls = nullptr;
  detail::AdmissibleNewtonRecoveries recoveries_at_reinit;  // the solver's counts then
  int failures_this_step = 0;  // failed attempts of the step in progress
  double t_trial = 0.0;  // time of the last rhs evaluation: the time of the step in progress

  // Linear algebra state: Jacobians of the last evaluation and the factorisation of
  // A = M - gamma_setup C - gamma_setup^2 K.
  Eigen::SparseMatrix<double> K, C;
  bool have_jacobians = false;
  bool force_jacobians = false;          // evaluate K, C at the next setup whatever jok says
  bool force_jacobians_pending = false;  // the LSetup frequency is raised for that setup
  bool symmetric = false;
  double gamma_setup = 0.0;
  detail::ReducedSystem reduced;
  Eigen::VectorXd rhs_n, dv_n;

  IntegratorStats own;            // counters kept here (the rest come from CVODE)
  std::exception_ptr pending;     // exception thrown inside a callback
  std::string last_cvode_message; // from the error handler

  Impl(SecondOrderProblem& p, const CvodeOptions& o, Eigen::VectorXd m)
      : problem(p),
        options(o),
        n(p.num_dofs()),
        masses(std::move(m)),
        reduced(masses),
        rhs_n(masses.size()),
        dv_n(masses.size()) {
    inv_masses = masses.cwiseInverse();
  }

  ~Impl() {
    if (cvode) CVodeFree(&cvode);
    if (ls) SUNLinSolFree(ls);
    if (nls) SUNNonlinSolFree(nls);
    if (placeholder) SUNMatFreeEmpty(placeholder);
    if (y) N_VDestroy(y);
    if (abstol) N_VDestroy(abstol);
    if (ctx) SUNContext_Free(&ctx);
  }

  // ---- CVODE callbacks: no exception may leave them ------------------------------------

  static int rhs(realtype t, N_Vector yv, N_Vector ydot, void* user_data) {
    auto* s = static_cast<Impl*>(user_data);
    try {
      const Eigen::Index n = s->n;
      const double* yp = N_VGetArrayPointer(yv);
      double* dp = N_VGetArrayPointer(ydot);
      Eigen::Map<const Eigen::VectorXd> x(yp, n), v(yp + n, n);
      Eigen::Map<Eigen::VectorXd> xdot(dp, n), vdot(dp + n, n);
      xdot = v;
      s->t_trial = t;
      const auto t0 = Clock::now();
      const ForceStatus status = s->problem.forces(t, x, v, vdot);
      s->own.forces_time_s += seconds_since(t0);
      ++s->own.rhs_evals;
      if (status != ForceStatus::ok) return 1;
      vdot.array() *= s->inv_masses.array();
      if (!vdot.allFinite()) return 1;  // a NaN is treated like an inadmissible state
      return 0;
    } catch (...) {
      s->pending = std::current_exception();
      return -1;
    }
  }

  // CVLsLinSysFn: CVODE's setup asks for A = I - gamma J; we keep A in reduced form.
  static int linsys(realtype t, N_Vector yv, N_Vector /*fy*/, SUNMatrix /*A*/,
                    booleantype jok, booleantype* jcur, realtype gamma, void* user_data,
                    N_Vector, N_Vector, N_Vector) {
    auto* s = static_cast<Impl*>(user_data);
    try {
      if (!jok || !s->have_jacobians || s->force_jacobians) {
        s->force_jacobians = false;
        const Eigen::Index n = s->n;
        const double* yp = N_VGetArrayPointer(yv);
        Eigen::Map<const Eigen::VectorXd> x(yp, n), v(yp + n, n);
        s->have_jacobians = false;
        const auto t0 = Clock::now();
        ForceStatus status = s->problem.force_jacobians(t, x, v, s->K, s->C);
        ++s->own.jacobian_evals;
        // The predictor y is inadmissible (an extrapolation through a barrier): the Newton
        // iteration then starts from the last accepted state (admissible_newton.cpp), and
        // the Newton matrix, an approximation anyway, is taken there.
        if (status == ForceStatus::inadmissible && s->options.restart_inadmissible_predictors) {
          status = s->problem.force_jacobians(t, s->x, s->v, s->K, s->C);
          ++s->own.jacobian_evals;
          ++s->own.jacobians_at_accepted_state;
        }
        s->own.jacobians_time_s += seconds_since(t0);
        if (status != ForceStatus::ok) return 1;
        if (s->K.rows() != n || s->K.cols() != n ||
            !(s->C.nonZeros() == 0 || (s->C.rows() == n && s->C.cols() == n)))
          throw SimulationError("SecondOrderProblem::force_jacobians returned K of " +
                                std::to_string(s->K.rows()) + " x " +
                                std::to_string(s->K.cols()) + " and C of " +
                                std::to_string(s->C.rows()) + " x " +
                                std::to_string(s->C.cols()) + ", expected " +
                                std::to_string(n) + " x " + std::to_string(n));
        bool finite[2] = {true, true};
        run_pair(s->problem.lanes(), [&] { finite[0] = detail::all_finite(s->K); },
                 [&] { finite[1] = detail::all_finite(s->C); });
        if (!finite[0] || !finite[1]) return 1;
        s->symmetric = s->problem.jacobians_symmetric() ||
                       (detail::is_symmetric(s->K) && detail::is_symmetric(s->C));
        s->have_jacobians = true;
        *jcur = SUNTRUE;
      } else {
        *jcur = SUNFALSE;
      }
      s->gamma_setup = gamma;
      return 0;
    } catch (...) {
      s->pending = std::current_exception();
      return -1;
    }
  }

  static SUNLinearSolver_Type ls_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
  static SUNLinearSolver_ID ls_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }

  static int ls_setup(SUNLinearSolver S, SUNMatrix) {
    auto* s = static_cast<Impl*>(S->content);
    try {
      const double g = s->gamma_setup;
      // Singular A: recoverable, CVODE retries with a smaller step (smaller gamma).
      return s->reduced.factorize(s->K, s->C, g, g * g, s->symmetric, s->own,
                                  s->problem.lanes())
                 ? SUNLS_SUCCESS
                 : SUNLS_PACKAGE_FAIL_REC;
    } catch (...) {
      s->pending = std::current_exception();
      return SUNLS_PACKAGE_FAIL_UNREC;
    }
  }

  // Solves (I - gamma_setup J) d = b exactly via (3) and (1) above.
  static int ls_solve(SUNLinearSolver S, SUNMatrix, N_Vector xv, N_Vector bv, realtype) {
    auto* s = static_cast<Impl*>(S->content);
    try {
      const Eigen::Index n = s->n;
      const double g = s->gamma_setup;
      const double* bp = N_VGetArrayPointer(bv);
      double* xp = N_VGetArrayPointer(xv);
      Eigen::Map<const Eigen::VectorXd> r_x(bp, n), r_v(bp + n, n);
      Eigen::Map<Eigen::VectorXd> d_x(xp, n), d_v(xp + n, n);
      s->rhs_n = s->masses.cwiseProduct(r_v);
      if (s->symmetric) {
        // K = K^T (symmetric Jacobians), so entry i of K r_x is column i's dot product
        // with r_x: two independent halves of the rows, side by side when the problem has
        // a helper thread (the same bits either way; the last bits may differ from Eigen's
        // column-major product).
        const Eigen::SparseMatrix<double>& K = s->K;
        double* out = s->rhs_n.data();
        run_halves(s->problem.lanes(), static_cast<int>(n), [&](int lo, int hi, int) {
          for (int j = lo; j < hi; ++j) {
            double acc = out[j];
            for (Eigen::SparseMatrix<double>::InnerIterator it(K, j); it; ++it)
              acc += it.value() * (g * r_x[it.index()]);
            out[j] = acc;
          }
        });
      } else {
        s->rhs_n.noalias() += g * (s->K * r_x);
      }
      if (!s->reduced.solve(s->rhs_n, s->dv_n, s->own)) return SUNLS_PACKAGE_FAIL_REC;
      d_v = s->dv_n;
      d_x = r_x + g * s->dv_n;
      return SUNLS_SUCCESS;
    } catch (...) {
      s->pending = std::current_exception();
      return SUNLS_PACKAGE_FAIL_UNREC;
    }
  }

  static int ls_free(SUNLinearSolver S) {
    S->content = nullptr;  // the content is this Impl, owned elsewhere
    SUNLinSolFreeEmpty(S);
    return 0;
  }

  static SUNMatrix_ID mat_id(SUNMatrix) { return SUNMATRIX_CUSTOM; }

  static void error_handler(int error_code, const char* module, const char* function,
                            char* msg, void* eh_data) {
    // Called from C; must not throw. Warnings (error_code > 0) are kept as well.
    auto* s = static_cast<Impl*>(eh_data);
    try {
      s->last_cvode_message = std::string(module ? module : "") + "::" +
                              (function ? function : "") + ": " + (msg ? msg : "") +
                              (error_code > 0 ? " (warning)" : "");
    } catch (...) {
    }
  }

  // The converged Newton iterate of the step in progress: admissible? (admissible_newton.hpp)
  bool admissible_iterate(N_Vector yv) {
    const double* yp = N_VGetArrayPointer(yv);
    Eigen::Map<const Eigen::VectorXd> x(yp, n), v(yp + n, n);
    const bool ok = problem.admissible(t_trial, x, v);
    if (!ok) ++own.inadmissible_iterates;
    return ok;
  }

  // ---- helpers --------------------------------------------------------------------------

  void check(int flag, const char* call) {
    if (flag < 0)
      throw SimulationError(std::string(call) + " failed with " + flag_name(flag) +
                            (last_cvode_message.empty() ? "" : ": " + last_cvode_message));
  }

  void load_y(const Eigen::Ref<const Eigen::VectorXd>& x0,
              const Eigen::Ref<const Eigen::VectorXd>& v0) {
    double* yp = N_VGetArrayPointer(y);
    Eigen::Map<Eigen::VectorXd>(yp, n) = x0;
    Eigen::Map<Eigen::VectorXd>(yp + n, n) = v0;
  }

  void accept(double t_reached) {
    const double* yp = N_VGetArrayPointer(y);
    t = t_reached;
    x = Eigen::Map<const Eigen::VectorXd>(yp, n);
    v = Eigen::Map<const Eigen::VectorXd>(yp + n, n);
    ++own.steps;
    failures_this_step = 0;
    problem.on_step_accepted(t, x, v);
    // A problem whose Jacobian went stale (e.g. contacts made or released since it was
    // evaluated) gets a fresh one at the next step: CVODE would otherwise keep a far too
    // stiff (or too soft) Newton matrix for up to 20 steps, and a too stiff one makes the
    // Newton corrections tiny, so the iteration "converges" to the wrong dynamics.
    // CVodeSetLSetupFrequency(1) makes the next step call the linear-system setup, where
    // force_jacobians overrides CVODE's permission to reuse the old Jacobian.
    if (force_jacobians_pending) {  // the forced setup has happened: back to the default
      CVodeSetLSetupFrequency(cvode, 0);
      force_jacobians_pending = false;
    }
    if (problem.jacobian_stale()) {
      force_jacobians = true;
      force_jacobians_pending = true;
      ++own.forced_jacobian_updates;
      CVodeSetLSetupFrequency(cvode, 1);
    }
  }

  /// Called by the nonlinear solver just before it reports a failed attempt of the step:
  /// counts it and sets the step cut CVODE applies next (CvodeOptions::
  /// divergence_step_factor, convergence_failure_step_factor).
  void newton_failed(detail::NewtonFailure why) {
    using detail::NewtonFailure;
    const bool divergence =
        why == NewtonFailure::diverged || why == NewtonFailure::iterate_inadmissible;
    if (why == NewtonFailure::predictor_inadmissible) ++own.inadmissible_predictors;
    if (divergence) ++own.newton_divergences;
    const double eta = divergence && failures_this_step == 0
                           ? options.divergence_step_factor
                           : options.convergence_failure_step_factor;
    ++failures_this_step;
    CVodeSetEtaConvFail(cvode, eta);  // read by CVODE when it handles this failure
  }

  /// After a failed CVode call: rethrow the callback's exception, else a SimulationError.
  [[noreturn]] void fail(int flag, const char* what) {
    // CVode wrote its last good solution into y; our copy (t, x, v) is that state already.
    if (pending) {
      std::exception_ptr e = pending;
      pending = nullptr;
      std::rethrow_exception(e);
    }
    double h_last = 0.0, h_cur = 0.0, t_cur = t;
    CVodeGetLastStep(cvode, &h_last);
    CVodeGetCurrentStep(cvode, &h_cur);
    CVodeGetCurrentTime(cvode, &t_cur);
    std::ostringstream os;
    os << "CVODE " << what << " failed with " << flag_name(flag) << " at t = "
       << format_number(t_cur) << " s (step size tried " << format_number(h_cur)
       << " s, last accepted step " << format_number(h_last) << " s)";
    if (!last_cvode_message.empty()) os << ": " << last_cvode_message;
    const std::string refusal = problem.last_refusal();
    if (!refusal.empty()) os << " (last refused trial state: " << refusal << ")";
    os << ". The integrator keeps the last accepted state, t = " << format_number(t) << " s.";
    throw SimulationError(os.str());
  }

  // CvodeIntegrator::advance_to (t_stop = t_out: CVODE stops there) and advance_past.
  void advance(double t_out_s, double t_stop_s);

  int one_step(double tout) {
    last_cvode_message.clear();
    pending = nullptr;
    realtype tret = t;
    const int flag = CVode(cvode, tout, y, &tret, CV_ONE_STEP);
    if (flag < 0) return flag;
    accept(tret);
    return flag;
  }
};

CvodeIntegrator::CvodeIntegrator(SecondOrderProblem& problem, double t0_s,
                                 const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                                 const Eigen::Ref<const Eigen::VectorXd>& v0_m_s,
                                 const CvodeOptions& options) {
  ViolationList violations("CvodeIntegrator");
  const Eigen::Index n = problem.num_dofs();
  Eigen::VectorXd masses = problem.masses_kg();
  detail::check_state(violations, n, masses, t0_s, x0_m, v0_m_s);
  violations.require_positive("options.rtol", options.rtol, "");
  violations.require_positive("options.atol_position_m", options.atol_position_m, "m");
  violations.require_positive("options.atol_velocity_m_s", options.atol_velocity_m_s, "m/s");
  violations.require_non_negative("options.max_step_s", options.max_step_s, "s");
  violations.require_non_negative("options.initial_step_s", options.initial_step_s, "s");
  violations.require_non_negative("options.stall_step_s", options.stall_step_s, "s");
  if (options.max_num_steps <= 0)
    violations.add("options.max_num_steps", std::to_string(options.max_num_steps), "must be > 0");
  if (options.max_nonlinear_iterations < 1)
    violations.add("options.max_nonlinear_iterations",
                   std::to_string(options.max_nonlinear_iterations), "must be >= 1");
  if (!(options.convergence_failure_step_factor > 0 && options.convergence_failure_step_factor < 1))
    violations.add("options.convergence_failure_step_factor",
                   format_number(options.convergence_failure_step_factor), "must be in (0, 1)");
  if (!(options.predictor_restart_fraction >= 0 && options.predictor_restart_fraction < 1))
    violations.add("options.predictor_restart_fraction",
                   format_number(options.predictor_restart_fraction), "must be in [0, 1)");
  if (!(options.divergence_step_factor > 0 && options.divergence_step_factor < 1))
    violations.add("options.divergence_step_factor",
                   format_number(options.divergence_step_factor), "must be in (0, 1)");
  violations.require_positive("options.nonlinear_convergence_coefficient",
                              options.nonlinear_convergence_coefficient, "");
  if (options.max_order < 1 || options.max_order > 5)
    violations.add("options.max_order", std::to_string(options.max_order),
                   "must be in 1..5 (BDF)");
  violations.throw_if_any();

  impl_ = std::make_unique<Impl>(problem, options, std::move(masses));
  Impl& s = *impl_;
  s.t = t0_s;
  s.x = x0_m;
  s.v = v0_m_s;

  if (SUNContext_Create(nullptr, &s.ctx) != 0) throw SimulationError("SUNContext_Create failed");
  s.y = N_VNew_Serial(2 * n, s.ctx);
  s.abstol = N_VNew_Serial(2 * n, s.ctx);
  s.cvode = CVodeCreate(CV_BDF, s.ctx);
  if (!s.y || !s.abstol || !s.cvode) throw SimulationError("CVODE allocation failed");
  // Every vector CVODE makes is a clone of y and inherits its operations.
  if (options.compiled_vector_ops) detail::install_compiled_vector_ops(s.y);
  if (n % 3 == 0 && options.error_norm == ErrorNorm::per_node)
    s.y->ops->nvwrmsnorm = &node_wrms_norm<false>;
  if (n % 3 == 0 && options.error_norm == ErrorNorm::blended)
    s.y->ops->nvwrmsnorm = &node_wrms_norm<true>;
  s.check(CVodeSetErrHandlerFn(s.cvode, &Impl::error_handler, &s), "CVodeSetErrHandlerFn");
  s.load_y(x0_m, v0_m_s);
  s.check(CVodeInit(s.cvode, &Impl::rhs, t0_s, s.y), "CVodeInit");
  s.check(CVodeSetUserData(s.cvode, &s), "CVodeSetUserData");
  {
    double* ap = N_VGetArrayPointer(s.abstol);
    Eigen::Map<Eigen::VectorXd>(ap, n).setConstant(options.atol_position_m);
    Eigen::Map<Eigen::VectorXd>(ap + n, n).setConstant(options.atol_velocity_m_s);
  }
  s.check(CVodeSVtolerances(s.cvode, options.rtol, s.abstol), "CVodeSVtolerances");

  s.placeholder = SUNMatNewEmpty(s.ctx);
  s.ls = SUNLinSolNewEmpty(s.ctx);
  if (!s.placeholder || !s.ls) throw SimulationError("SUNDIALS allocation failed");
  s.placeholder->ops->getid = &Impl::mat_id;
  s.ls->content = &s;
  s.ls->ops->gettype = &Impl::ls_type;
  s.ls->ops->getid = &Impl::ls_id;
  s.ls->ops->setup = &Impl::ls_setup;
  s.ls->ops->solve = &Impl::ls_solve;
  s.ls->ops->free = &Impl::ls_free;
  s.check(CVodeSetLinearSolver(s.cvode, s.ls, s.placeholder), "CVodeSetLinearSolver");
  s.check(CVodeSetLinSysFn(s.cvode, &Impl::linsys), "CVodeSetLinSysFn");
  detail::NewtonRecovery recovery;
  recovery.restart_predictors = options.restart_inadmissible_predictors;
  recovery.restart_fraction = options.predictor_restart_fraction;
  recovery.restart_refused = options.restart_refused_iterates;
  recovery.backtrack_updates = options.backtrack_inadmissible_updates;
  if (recovery.restart_predictors || recovery.restart_refused || recovery.backtrack_updates) {
    recovery.last_accepted = [&s](N_Vector yv) {
      double* yp = N_VGetArrayPointer(yv);
      Eigen::Map<Eigen::VectorXd>(yp, s.n) = s.x;
      Eigen::Map<Eigen::VectorXd>(yp + s.n, s.n) = s.v;
    };
    recovery.safe_fraction = [&s](N_Vector from, N_Vector to) {
      const Eigen::Map<const Eigen::VectorXd> x0(N_VGetArrayPointer(from), s.n),
          x1(N_VGetArrayPointer(to), s.n);
      return s.problem.safe_fraction(x0, x1);
    };
  }
  s.nls = detail::make_admissible_newton(
      s.y, s.ctx, [&s](N_Vector yv) { return s.admissible_iterate(yv); }, std::move(recovery),
      [&s](detail::NewtonFailure why) { s.newton_failed(why); });
  if (!s.nls) throw SimulationError("SUNDIALS allocation failed (nonlinear solver)");
  s.check(CVodeSetNonlinearSolver(s.cvode, s.nls), "CVodeSetNonlinearSolver");

  s.check(CVodeSetMaxNumSteps(s.cvode, options.max_num_steps), "CVodeSetMaxNumSteps");
  s.check(CVodeSetMaxOrd(s.cvode, options.max_order), "CVodeSetMaxOrd");
  s.check(CVodeSetStabLimDet(s.cvode, options.stability_limit_detection ? SUNTRUE : SUNFALSE),
          "CVodeSetStabLimDet");
  s.check(CVodeSetMaxNonlinIters(s.cvode, options.max_nonlinear_iterations),
          "CVodeSetMaxNonlinIters");
  s.check(CVodeSetNonlinConvCoef(s.cvode, options.nonlinear_convergence_coefficient),
          "CVodeSetNonlinConvCoef");
  s.check(CVodeSetEtaConvFail(s.cvode, options.convergence_failure_step_factor),
          "CVodeSetEtaConvFail");
  if (options.max_step_s > 0) s.check(CVodeSetMaxStep(s.cvode, options.max_step_s), "CVodeSetMaxStep");
  if (options.initial_step_s > 0)
    s.check(CVodeSetInitStep(s.cvode, options.initial_step_s), "CVodeSetInitStep");
}

CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::advance_to(double t_out_s) { impl_->advance(t_out_s, t_out_s); }
void CvodeIntegrator::advance_past(double t_out_s, double t_stop_s) {
  if (!(t_stop_s >= t_out_s))  // also NaN
    throw InvalidInput("CvodeIntegrator::advance_past",
                       {{"t_stop", format_number(t_stop_s) + " s",
                         "must be >= t_out = " + format_number(t_out_s) + " s"}});
  impl_->advance(t_out_s, t_stop_s);
}

void CvodeIntegrator::Impl::advance(double t_out_s, double t_stop_s) {
  Impl& s = *this;
  const bool exact = t_stop_s == t_out_s;
  if (!std::isfinite(t_out_s) || t_out_s < s.t)
    throw InvalidInput(exact ? "CvodeIntegrator::advance_to" : "CvodeIntegrator::advance_past",
                       {{"t_out", format_number(t_out_s) + " s",
                         "must be finite and >= t() = " + format_number(s.t) + " s"}});
  if (t_out_s == s.t) return;
  s.check(CVodeSetStopTime(s.cvode, std::isfinite(t_stop_s) ? t_stop_s : kNoStopTime),
          "CVodeSetStopTime");
  long taken = 0;
  int tiny = 0;  // accepted steps in a row below options.stall_step_s
  while (true) {
    const int flag = s.one_step(t_out_s);
    if (flag < 0) s.fail(flag, exact ? "advance_to" : "advance_past");
    ++taken;
    if (flag == CV_TSTOP_RETURN || s.t >= t_out_s) break;
    double h_last = 0.0;
    CVodeGetLastStep(s.cvode, &h_last);
    tiny = std::fabs(h_last) < s.options.stall_step_s ? tiny + 1 : 0;
    if (tiny >= kStallSteps) {
      const std::string refusal = s.problem.last_refusal();
      throw SimulationError(
          "CVODE " + std::string(exact ? "advance_to" : "advance_past") + " stalled at t = " +
          format_number(s.t) + " s: " + std::to_string(kStallSteps) +
          " accepted steps in a row shorter than options.stall_step_s = " +
          format_number(s.options.stall_step_s) + " s (last " + format_number(h_last) +
          " s)" + (refusal.empty() ? "" : "; last refused trial state: " + refusal) +
          ". The integrator keeps the last accepted state.");
    }
    // CV_ONE_STEP never hits CVODE's own mxstep limit, so the step budget is counted here.
    if (taken >= s.options.max_num_steps) {
      double h_cur = 0.0;
      CVodeGetCurrentStep(s.cvode, &h_cur);
      throw SimulationError(
          "CVODE advance_to failed with CV_TOO_MUCH_WORK: " + std::to_string(taken) +
          " steps (options.max_num_steps) did not reach t_out = " + format_number(t_out_s) +
          " s; stopped at t = " + format_number(s.t) + " s with step size " +
          format_number(h_cur) + " s. The integrator keeps the last accepted state.");
    }
  }
}

double CvodeIntegrator::step(double horizon_s) {
  Impl& s = *impl_;
  if (!(std::isfinite(horizon_s) && horizon_s > 0))
    throw InvalidInput("CvodeIntegrator::step",
                       {{"horizon_s", format_number(horizon_s) + " s", "must be finite and > 0 s"}});
  s.check(CVodeSetStopTime(s.cvode, kNoStopTime), "CVodeSetStopTime");
  const int flag = s.one_step(s.t + horizon_s);
  if (flag < 0) s.fail(flag, "step");
  return s.t;
}

void CvodeIntegrator::reinit(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                             const Eigen::Ref<const Eigen::VectorXd>& v_m_s) {
  Impl& s = *impl_;
  ViolationList violations("CvodeIntegrator::reinit");
  detail::check_state(violations, s.n, s.masses, t_s, x_m, v_m_s);
  violations.throw_if_any();
  s.load_y(x_m, v_m_s);
  s.check(CVodeReInit(s.cvode, t_s, s.y), "CVodeReInit");
  s.t = t_s;
  s.x = x_m;
  s.v = v_m_s;
  s.have_jacobians = false;
  s.failures_this_step = 0;
  s.own = IntegratorStats();
  s.recoveries_at_reinit = detail::admissible_newton_recoveries(s.nls);
}

double CvodeIntegrator::t() const { return impl_->t; }
const Eigen::VectorXd& CvodeIntegrator::x() const { return impl_->x; }
const Eigen::VectorXd& CvodeIntegrator::v() const { return impl_->v; }
const CvodeOptions& CvodeIntegrator::options() const { return impl_->options; }

std::vector<Eigen::Index> CvodeIntegrator::step_limiting_components(int count) const {
  const Impl& s = *impl_;
  N_Vector ele = N_VClone(s.y), ewt = N_VClone(s.y);
  std::vector<Eigen::Index> out;
  if (CVodeGetEstLocalErrors(s.cvode, ele) == CV_SUCCESS && CVodeGetErrWeights(s.cvode, ewt) == CV_SUCCESS) {
    const double* e = N_VGetArrayPointer(ele);
    const double* w = N_VGetArrayPointer(ewt);
    std::vector<std::pair<double, Eigen::Index>> r;
    for (Eigen::Index i = 0; i < 2 * s.n; ++i) r.emplace_back(std::fabs(e[i] * w[i]), i);
    const int k = std::min<int>(count, static_cast<int>(r.size()));
    std::partial_sort(r.begin(), r.begin() + k, r.end(), std::greater<>());
    for (int i = 0; i < k; ++i) out.push_back(r[i].second);
  }
  N_VDestroy(ele);
  N_VDestroy(ewt);
  return out;
}

IntegratorStats CvodeIntegrator::stats() const {
  const Impl& s = *impl_;
  IntegratorStats st = s.own;
  long v = 0;
  if (CVodeGetNumSteps(s.cvode, &v) == CV_SUCCESS) st.steps = v;
  if (CVodeGetNumNonlinSolvIters(s.cvode, &v) == CV_SUCCESS) st.nonlinear_iterations = v;
  if (CVodeGetNumNonlinSolvConvFails(s.cvode, &v) == CV_SUCCESS)
    st.nonlinear_convergence_failures = v;
  if (CVodeGetNumErrTestFails(s.cvode, &v) == CV_SUCCESS) st.error_test_failures = v;
  double h = 0.0;
  if (st.steps > 0 && CVodeGetLastStep(s.cvode, &h) == CV_SUCCESS) st.last_step_s = h;
  int q = 0;
  if (st.steps > 0 && CVodeGetLastOrder(s.cvode, &q) == CV_SUCCESS) st.last_order = q;
  st.current_time_s = s.t;
  const detail::AdmissibleNewtonRecoveries rec = detail::admissible_newton_recoveries(s.nls);
  st.newton_restarts = rec.restarts - s.recoveries_at_reinit.restarts;
  st.newton_backtracks = rec.backtracks - s.recoveries_at_reinit.backtracks;
  // rhs_evals: our count includes CVODE's internal calls (initial step estimate) exactly
  // as CVodeGetNumRhsEvals does, so keep ours.
  return st;
}

}  // namespace fabricdrape
