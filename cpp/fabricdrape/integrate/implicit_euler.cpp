#include "fabricdrape/integrate/initial_state.hpp"  // first: error types with default visibility

#include "fabricdrape/integrate/implicit_euler.hpp"

#include <chrono>
#include <cmath>
#include <string>

#include "fabricdrape/integrate/reduced_system.hpp"

namespace fabricdrape {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

struct ImplicitEuler::Impl {
  SecondOrderProblem& problem;
  ImplicitEulerOptions options;
  Eigen::Index n;
  Eigen::VectorXd masses;
  double t = 0.0;
  Eigen::VectorXd x, v;
  // Work buffers, sized once.
  Eigen::VectorXd v_new, x_new, F, g, dv, v_try, F_try;
  Eigen::SparseMatrix<double> K, C;
  detail::ReducedSystem reduced;
  IntegratorStats stats;

  Impl(SecondOrderProblem& p, const ImplicitEulerOptions& o, Eigen::VectorXd m)
      : problem(p), options(o), n(p.num_dofs()), masses(std::move(m)), reduced(masses) {
    v_new.resize(n);
    x_new.resize(n);
    F.resize(n);
    g.resize(n);
    dv.resize(n);
    F_try.resize(n);
  }

  [[noreturn]] void fail(double h, const std::string& why) const {
    const std::string refusal = problem.last_refusal();
    throw SimulationError("ImplicitEuler step from t = " + format_number(t) +
                          " s with h = " + format_number(h) + " s failed: " + why +
                          (refusal.empty() ? "" : " (last refused trial state: " + refusal + ")") +
                          ". The integrator keeps the last accepted state, t = " +
                          format_number(t) + " s.");
  }

  // Forces at the velocity guess vv (x = x_old + h vv); false if inadmissible/non-finite.
  bool eval_forces(double t1, double h, const Eigen::VectorXd& vv, Eigen::VectorXd& out) {
    x_new = x + h * vv;
    const auto t0 = Clock::now();
    const ForceStatus status = problem.forces(t1, x_new, vv, out);
    stats.forces_time_s += seconds_since(t0);
    ++stats.rhs_evals;
    return status == ForceStatus::ok && out.allFinite();
  }

  void take_step(double h) {
    const double t1 = t + h;
    // Initial guess: the old velocity; if that already leaves the admissible set (a node
    // would enter an obstacle), v = 0, whose position x_old was accepted.
    v_new = v;
    if (!eval_forces(t1, h, v_new, F)) {
      v_new.setZero();
      if (!eval_forces(t1, h, v_new, F)) {
        ++stats.nonlinear_convergence_failures;
        fail(h, "the problem reported an inadmissible state at the last accepted positions");
      }
    }
    for (int it = 1; it <= options.max_newton_iterations; ++it) {
      ++stats.nonlinear_iterations;
      g = masses.cwiseProduct(v_new - v) - h * F;
      auto t0 = Clock::now();
      ForceStatus status = problem.force_jacobians(t1, x + h * v_new, v_new, K, C);
      stats.jacobians_time_s += seconds_since(t0);
      ++stats.jacobian_evals;
      if (status != ForceStatus::ok || !detail::all_finite(K) || !detail::all_finite(C)) {
        ++stats.nonlinear_convergence_failures;
        fail(h, "the Jacobians are inadmissible or non-finite");
      }
      if (K.rows() != n || K.cols() != n ||
          !(C.nonZeros() == 0 || (C.rows() == n && C.cols() == n)))
        fail(h, "force_jacobians returned matrices of the wrong size (expected " +
                    std::to_string(n) + " x " + std::to_string(n) + ")");
      const bool symmetric = problem.jacobians_symmetric() ||
                             (detail::is_symmetric(K) && detail::is_symmetric(C));
      if (!reduced.factorize(K, C, h, h * h, symmetric, stats, problem.lanes())) {
        ++stats.nonlinear_convergence_failures;
        fail(h, "the matrix M - h C - h^2 K is singular");
      }
      g = -g;
      if (!reduced.solve(g, dv, stats)) {
        ++stats.nonlinear_convergence_failures;
        fail(h, "the Newton update is not finite");
      }
      // Backtrack (halve) the update until the state is admissible, as barrier methods do
      // (Li et al. 2020, IPC, sec. 4): a barrier's Newton step may overshoot into an obstacle.
      double alpha = 1.0;
      bool ok = false;
      // The path from the accepted state is checked too (SecondOrderProblem::admissible:
      // continuous collision detection), as IPC's line search does (Li et al. 2020, sec. 4.2).
      for (int k = 0; k < 30 && !ok; ++k, alpha *= 0.5) {
        v_try = v_new + alpha * dv;
        ok = eval_forces(t1, h, v_try, F_try) && problem.admissible(t1, x_new, v_try);
      }
      if (!ok) {
        ++stats.nonlinear_convergence_failures;
        fail(h, "every Newton update (halved 30 times) leads to an inadmissible state");
      }
      alpha *= 2.0;  // the alpha that was accepted
      v_new.swap(v_try);
      F.swap(F_try);
      const double tol = options.newton_tolerance_m_s +
                         options.newton_rtol * v_new.lpNorm<Eigen::Infinity>();
      if (alpha == 1.0 && dv.lpNorm<Eigen::Infinity>() <= tol) {
        x = x + h * v_new;
        v = v_new;
        t = t1;
        ++stats.steps;
        stats.last_step_s = h;
        stats.last_order = 1;
        stats.current_time_s = t;
        problem.on_step_accepted(t, x, v);
        return;
      }
    }
    ++stats.nonlinear_convergence_failures;
    fail(h, "Newton did not converge in " + std::to_string(options.max_newton_iterations) +
                " iterations (tolerance " + format_number(options.newton_tolerance_m_s) +
                " m/s + " + format_number(options.newton_rtol) + " * max|v|)");
  }
};

ImplicitEuler::ImplicitEuler(SecondOrderProblem& problem, double t0_s,
                             const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                             const Eigen::Ref<const Eigen::VectorXd>& v0_m_s,
                             const ImplicitEulerOptions& options) {
  ViolationList violations("ImplicitEuler");
  const Eigen::Index n = problem.num_dofs();
  Eigen::VectorXd masses = problem.masses_kg();
  detail::check_state(violations, n, masses, t0_s, x0_m, v0_m_s);
  violations.require_positive("options.step_s", options.step_s, "s");
  violations.require_positive("options.newton_tolerance_m_s", options.newton_tolerance_m_s,
                              "m/s");
  violations.require_non_negative("options.newton_rtol", options.newton_rtol, "");
  if (options.max_newton_iterations <= 0)
    violations.add("options.max_newton_iterations",
                   std::to_string(options.max_newton_iterations), "must be > 0");
  violations.throw_if_any();
  impl_ = std::make_unique<Impl>(problem, options, std::move(masses));
  impl_->t = t0_s;
  impl_->x = x0_m;
  impl_->v = v0_m_s;
  impl_->stats.current_time_s = t0_s;
}

ImplicitEuler::~ImplicitEuler() = default;

void ImplicitEuler::advance_to(double t_out_s) {
  Impl& s = *impl_;
  if (!std::isfinite(t_out_s) || t_out_s < s.t)
    throw InvalidInput("ImplicitEuler::advance_to",
                       {{"t_out", format_number(t_out_s) + " s",
                         "must be finite and >= t() = " + format_number(s.t) + " s"}});
  const double h = s.options.step_s;
  while (s.t < t_out_s) {
    const double remaining = t_out_s - s.t;
    if (remaining <= h * (1.0 + 1e-9)) {
      s.take_step(remaining);
      s.t = t_out_s;  // exact landing despite round-off in t + h
      s.stats.current_time_s = s.t;
      break;
    }
    s.take_step(h);
  }
}

double ImplicitEuler::step() {
  impl_->take_step(impl_->options.step_s);
  return impl_->t;
}

void ImplicitEuler::reinit(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                           const Eigen::Ref<const Eigen::VectorXd>& v_m_s) {
  Impl& s = *impl_;
  ViolationList violations("ImplicitEuler::reinit");
  detail::check_state(violations, s.n, s.masses, t_s, x_m, v_m_s);
  violations.throw_if_any();
  s.t = t_s;
  s.x = x_m;
  s.v = v_m_s;
  s.stats = IntegratorStats();
  s.stats.current_time_s = t_s;
}

double ImplicitEuler::t() const { return impl_->t; }
const Eigen::VectorXd& ImplicitEuler::x() const { return impl_->x; }
const Eigen::VectorXd& ImplicitEuler::v() const { return impl_->v; }
IntegratorStats ImplicitEuler::stats() const { return impl_->stats; }
const ImplicitEulerOptions& ImplicitEuler::options() const { return impl_->options; }

}  // namespace fabricdrape
