// Fixed-step backward (implicit) Euler for M a = F(t, x, v): the benchmark baseline for
// CvodeIntegrator, on the same SecondOrderProblem interface and with the same stats.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

#include "fabricdrape/integrate/export.hpp"
#include "fabricdrape/integrate/integrator_stats.hpp"
#include "fabricdrape/integrate/second_order_problem.hpp"

namespace fabricdrape {

/// Settings of ImplicitEuler.
struct ImplicitEulerOptions {
  double step_s = 1e-3;                  ///< fixed step h, > 0, s
  /// Newton stops when the update satisfies
  ///   max_i |dv_i| <= newton_tolerance_m_s + newton_rtol * max_i |v_i|
  /// (tolerance > 0, m/s; rtol >= 0). The resulting position error per step is at most h
  /// times the right-hand side. The relative part keeps the test meaningful for a cloth
  /// falling at metres per second, where an absolute 1e-9 m/s is below rounding of the
  /// Newton matrix's solve and Newton could not stop.
  double newton_tolerance_m_s = 1e-6;
  double newton_rtol = 1e-5;  ///< dimensionless, >= 0
  int max_newton_iterations = 20;        ///< > 0; more means SimulationError
};

/// Backward Euler, one step from (t, x, v) with step h:
///     x' = x + h v',   M (v' - v) = h F(t + h, x', v')
/// solved for v' by Newton on g(v') = M (v' - v) - h F(t + h, x + h v', v') with the exact
/// Jacobian dg/dv' = M - h C - h^2 K (Baraff & Witkin 1998, "Large steps in cloth
/// simulation", eq. 18 is its first iteration). The Jacobians are re-evaluated and the
/// matrix refactorised at every iteration (full Newton), LDL^T if K and C are symmetric,
/// else LU. First-order accurate: the global error is O(h).
///
/// There is no step-size control: an inadmissible state, non-finite forces, a singular
/// matrix or no convergence within max_newton_iterations throw SimulationError (naming t,
/// h and the reason) and leave t(), x(), v() at the last accepted state. Exceptions thrown
/// by the problem propagate unchanged, with the same guarantee.
///
/// The problem must outlive the integrator. Not copyable; not thread-safe.
class FABRICDRAPE_CVODE_API ImplicitEuler {
 public:
  /// Starts at t0 (s) with x0 (n, m), v0 (n, m/s). Throws InvalidInput on wrong sizes,
  /// non-finite values, non-positive masses or invalid options (all violations at once).
  ImplicitEuler(SecondOrderProblem& problem, double t0_s,
                const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                const Eigen::Ref<const Eigen::VectorXd>& v0_m_s,
                const ImplicitEulerOptions& options = ImplicitEulerOptions());
  ~ImplicitEuler();
  ImplicitEuler(const ImplicitEuler&) = delete;
  ImplicitEuler& operator=(const ImplicitEuler&) = delete;

  /// Steps with h = options.step_s up to exactly t_out (s, >= t()); the last step is
  /// shortened to land on t_out (a remainder below 1e-9 h is merged into the previous step).
  void advance_to(double t_out_s);

  /// Takes one step of options.step_s and returns the reached time, s.
  double step();

  /// Restarts at (t, x, v) (sizes as in the constructor); resets the stats.
  void reinit(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
              const Eigen::Ref<const Eigen::VectorXd>& v_m_s);

  double t() const;                  ///< time of the last accepted state, s
  const Eigen::VectorXd& x() const;  ///< positions of the last accepted state, n, m
  const Eigen::VectorXd& v() const;  ///< velocities of the last accepted state, n, m/s
  IntegratorStats stats() const;     ///< counters and timings since construction/reinit
  const ImplicitEulerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fabricdrape
