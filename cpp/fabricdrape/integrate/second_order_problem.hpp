// The mechanical problem an integrator advances: M a = F(t, x, v).
//
// This is the only thing the time integrators (CvodeIntegrator, ImplicitEuler) know about the
// cloth. It is header-only and free of SUNDIALS so that fabricdrape_core can implement it
// without seeing CVODE (Debian's libSimTKmath exports SUNDIALS-named symbols; docs/stack.md).
//
// Shapes and units (n = num_dofs(), e.g. 3 * #nodes):
//   t  time, s
//   x  positions, n, m        (packed like EnergyTerm: node i at x[3i..3i+2])
//   v  velocities, n, m/s
//   F  generalised forces, n, N
//   K  dF/dx, n x n, N/m      (for a conservative force, K = -Hessian of the energy)
//   C  dF/dv, n x n, N s/m    (for linear viscous damping, C = -damping matrix)
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

#include "fabricdrape/common/task_pair.hpp"

namespace fabricdrape {

/// Outcome of a force or Jacobian evaluation.
enum class ForceStatus {
  ok,            ///< the outputs are filled and finite
  inadmissible,  ///< the state is not admissible (a node deep inside an obstacle, a NaN, an
                 ///< inverted element): the integrator must retry with a smaller step
};

/// Second-order system M a = F(t, x, v) with a constant diagonal (lumped) mass matrix M.
///
/// Implementations may cache (hence non-const evaluation methods) but must not keep the
/// argument references beyond a call: integrators pass views of their internal buffers.
/// Evaluation methods may throw; the integrators carry the exception across the C solver
/// and rethrow it unchanged after the solver returned.
class SecondOrderProblem {
 public:
  virtual ~SecondOrderProblem() = default;

  /// Number of degrees of freedom n (> 0); constant for the lifetime of the problem.
  virtual Eigen::Index num_dofs() const = 0;

  /// Diagonal of the mass matrix M, n entries, kg, all finite and > 0; constant.
  virtual Eigen::VectorXd masses_kg() const = 0;

  /// Writes F(t, x, v) (n, N) into `F`, which arrives with unspecified contents.
  /// Returns ForceStatus::inadmissible instead of F when the state is not admissible.
  virtual ForceStatus forces(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                             const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                             Eigen::Ref<Eigen::VectorXd> F_N) = 0;

  /// Fills K = dF/dx (n x n, N/m) and C = dF/dv (n x n, N s/m) at (t, x, v). The matrices
  /// arrive as left by the previous call (so their storage can be reused) and must be
  /// resized to n x n; an empty C (no entries) means no velocity dependence. Keeping the
  /// sparsity pattern unchanged between calls lets the integrators reuse the symbolic
  /// factorisation. Returns ForceStatus::inadmissible like forces().
  virtual ForceStatus force_jacobians(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                                      const Eigen::Ref<const Eigen::VectorXd>& v_m_s,
                                      Eigen::SparseMatrix<double>& K_N_m,
                                      Eigen::SparseMatrix<double>& C_N_s_m) = 0;

  /// True if (t, x, v) is a state the problem accepts (for a barrier: every gap > 0), the
  /// same test forces() makes before it returns ForceStatus::inadmissible. An integrator
  /// asks it for a state it is about to accept without having evaluated forces there (CVODE's
  /// converged Newton iterate, ImplicitEuler's line-search candidate). It may also check the
  /// path from the state last passed to on_step_accepted() (continuous collision
  /// detection), so it is stricter than forces(): ask it only about candidate next states.
  /// Default: x and v finite.
  virtual bool admissible(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                          const Eigen::Ref<const Eigen::VectorXd>& v_m_s) {
    return x_m.allFinite() && v_m_s.allFinite();
  }

  /// The largest fraction f in [0, 1] of the straight path x0 -> x1 (n positions each, m;
  /// x0 admissible) along which the problem stays admissible (continuous collision
  /// detection), 1 if the whole path does or the problem does not know (the default). CVODE
  /// asks it where a BDF predictor x1 could not be evaluated, to restart its Newton
  /// iteration on the safe part of the path (CvodeOptions::restart_inadmissible_predictors).
  virtual double safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                               const Eigen::Ref<const Eigen::VectorXd>& x1_m) {
    return 1.0;
  }

  /// True if K and C are always symmetric (conservative forces, Rayleigh damping): the
  /// integrators then factorise with a symmetric LDL^T. If false (the default), they test the
  /// symmetry of every evaluated K and C and use LU when either is not symmetric.
  virtual bool jacobians_symmetric() const { return false; }

  /// A helper thread the integrators may use for their own work (the factorisation's two
  /// independent halves; CVODE's finiteness checks of K and C and, with symmetric
  /// Jacobians, the halves of K r_x), or null (the default). The problem owns it; it must outlive the
  /// integrator. Results must not depend on it (BlockCholesky::factorize).
  virtual TaskPair* lanes() { return nullptr; }

  /// Called once per accepted step with the accepted state (t in s, x n in m, v n in m/s),
  /// e.g. to update contact anchors or a progress display. Never called for trial states.
  virtual void on_step_accepted(double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                                const Eigen::Ref<const Eigen::VectorXd>& v_m_s) {}

  /// Asked after each accepted step (after on_step_accepted): true if the last evaluated
  /// K and C no longer describe the problem (say, contacts were made or released since), so
  /// the integrator must evaluate them again before the next Newton iteration rather than
  /// reuse them as CVODE's heuristics would. Default: never.
  virtual bool jacobian_stale() const { return false; }

  /// Why the last refused trial state (ForceStatus::inadmissible, or admissible() false)
  /// was refused, for the integrators' failure messages; empty if the problem does not say.
  virtual std::string last_refusal() const { return {}; }
};

}  // namespace fabricdrape
