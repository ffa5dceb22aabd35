// Small SecondOrderProblem fixtures with analytic or independent reference solutions, shared
// by test_cvode_integrator.cpp and test_implicit_euler.cpp.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "fabricdrape/integrate/second_order_problem.hpp"

namespace fabricdrape {
namespace testing_problems {

using SparseMatrixD = Eigen::SparseMatrix<double>;

/// F = load - S x - D v with constant S (stiffness, N/m) and D (damping, N s/m):
/// K = -S, C = -D. Records accepted steps.
class LinearProblem : public SecondOrderProblem {
 public:
  LinearProblem(Eigen::VectorXd masses, SparseMatrixD S, SparseMatrixD D, Eigen::VectorXd load,
                bool declare_symmetric)
      : m_(std::move(masses)), S_(std::move(S)), D_(std::move(D)), load_(std::move(load)),
        declare_symmetric_(declare_symmetric) {
    S_.makeCompressed();
    D_.makeCompressed();
  }
  Eigen::Index num_dofs() const override { return m_.size(); }
  Eigen::VectorXd masses_kg() const override { return m_; }
  ForceStatus forces(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>& v,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    F = load_;
    F.noalias() -= S_ * x;
    F.noalias() -= D_ * v;
    return ForceStatus::ok;
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>&,
                              const Eigen::Ref<const Eigen::VectorXd>&, SparseMatrixD& K,
                              SparseMatrixD& C) override {
    K = -S_;
    C = -D_;
    return ForceStatus::ok;
  }
  bool jacobians_symmetric() const override { return declare_symmetric_; }
  void on_step_accepted(double t, const Eigen::Ref<const Eigen::VectorXd>&,
                        const Eigen::Ref<const Eigen::VectorXd>&) override {
    if (!(t > last_accepted_t)) monotone = false;
    last_accepted_t = t;
    ++accepted;
  }

  long accepted = 0;
  double last_accepted_t = -std::numeric_limits<double>::infinity();
  bool monotone = true;

 private:
  Eigen::VectorXd m_;
  SparseMatrixD S_, D_;
  Eigen::VectorXd load_;
  bool declare_symmetric_;
};

inline SparseMatrixD diagonal(const std::vector<double>& d) {
  SparseMatrixD A(static_cast<Eigen::Index>(d.size()), static_cast<Eigen::Index>(d.size()));
  for (size_t i = 0; i < d.size(); ++i)
    A.insert(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) = d[i];
  A.makeCompressed();
  return A;
}

/// Fixed-free chain of n point masses on one axis: node 1 hangs from a wall by a spring,
/// node i from node i-1; springs k (N/m) with parallel dampers c (N s/m). Returns the
/// matrix T with S = k T, D = c T: T_ii = 2 (i < n), T_nn = 1, T_i,i+1 = T_i+1,i = -1.
inline SparseMatrixD chain_matrix(Eigen::Index n) {
  std::vector<Eigen::Triplet<double>> trip;
  for (Eigen::Index i = 0; i < n; ++i) {
    trip.emplace_back(i, i, i + 1 < n ? 2.0 : 1.0);
    if (i + 1 < n) {
      trip.emplace_back(i, i + 1, -1.0);
      trip.emplace_back(i + 1, i, -1.0);
    }
  }
  SparseMatrixD T(n, n);
  T.setFromTriplets(trip.begin(), trip.end());
  return T;
}

/// Independent reference for the hanging chain released from x = 0, v = 0 under gravity g:
/// static sag x_s(i) = -(m g / k) sum_{j=1..i} (n - j + 1), plus the modal solution. The
/// eigenpairs of the fixed-free T are analytic: phi_j(i) = sin((2j-1) i pi / (2n+1)),
/// lambda_j = 4 sin^2((2j-1) pi / (2(2n+1))) (i, j = 1..n). With proportional damping every
/// mode obeys m q'' + c lambda q' + k lambda q = 0, q(0) = q0, q'(0) = 0, whose solution is
/// q(t) = q0 (r1 e^{r2 t} - r2 e^{r1 t}) / (r1 - r2) with r1,2 the (complex) roots.
inline Eigen::VectorXd chain_reference(Eigen::Index n, double m, double k, double c, double g,
                                       double t) {
  const double pi = std::acos(-1.0);
  Eigen::VectorXd xs(n);
  double acc = 0.0;
  for (Eigen::Index i = 1; i <= n; ++i) {
    acc += static_cast<double>(n - i + 1);
    xs[i - 1] = -(m * g / k) * acc;
  }
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);  // x - xs
  Eigen::VectorXd phi(n);
  for (Eigen::Index j = 1; j <= n; ++j) {
    const double a = (2.0 * j - 1.0) * pi / (2.0 * n + 1.0);
    for (Eigen::Index i = 1; i <= n; ++i) phi[i - 1] = std::sin(a * i);
    const double s = std::sin(a / 2.0);
    const double lambda = 4.0 * s * s;
    const double q0 = phi.dot(-xs) / phi.squaredNorm();
    using cd = std::complex<double>;
    const cd disc = std::sqrt(cd(c * c * lambda * lambda - 4.0 * m * k * lambda, 0.0));
    const cd r1 = (-c * lambda + disc) / (2.0 * m), r2 = (-c * lambda - disc) / (2.0 * m);
    const double q = (q0 * (r1 * std::exp(r2 * t) - r2 * std::exp(r1 * t)) / (r1 - r2)).real();
    u += q * phi;
  }
  return xs + u;
}

/// Max residual |T phi_j - lambda_j phi_j| over a few j, to check the analytic eigenpairs.
inline double chain_eigen_residual(Eigen::Index n) {
  const double pi = std::acos(-1.0);
  const SparseMatrixD T = chain_matrix(n);
  double worst = 0.0;
  for (Eigen::Index j : {Eigen::Index(1), Eigen::Index(2), n / 2, n}) {
    Eigen::VectorXd phi(n);
    const double a = (2.0 * j - 1.0) * pi / (2.0 * n + 1.0);
    for (Eigen::Index i = 1; i <= n; ++i) phi[i - 1] = std::sin(a * i);
    const double s = std::sin(a / 2.0);
    worst = std::max(worst, (T * phi - 4.0 * s * s * phi).lpNorm<Eigen::Infinity>());
  }
  return worst;
}

/// A point mass falling under gravity (g = 9.81 m/s^2) whose forces are defined everywhere
/// but whose admissible() refuses x < 0: only an integrator that asks admissible() about
/// the states it accepts can be stopped at the fence. Counts accepted states with x < 0.
class FenceProblem : public SecondOrderProblem {
 public:
  long accepted_beyond_fence = 0;
  long refused = 0;
  /// Every forces() call's x; each refusal's x, the last accepted x then, and the number of
  /// forces() calls before it.
  std::vector<double> evaluations;
  struct Refusal {
    double x, x_accepted;
    size_t evaluations_before;
  };
  std::vector<Refusal> refusals;
  double x_accepted = 0.1;  // the tests start at x = 0.1
  Eigen::Index num_dofs() const override { return 1; }
  Eigen::VectorXd masses_kg() const override { return Eigen::VectorXd::Ones(1); }
  ForceStatus forces(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    evaluations.push_back(x[0]);
    F[0] = -9.81;
    return ForceStatus::ok;
  }
  /// Exact: the path x0 -> x1 leaves x >= 0 where it crosses 0.
  double safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                       const Eigen::Ref<const Eigen::VectorXd>& x1) override {
    return x1[0] >= 0 ? 1.0 : x0[0] / (x0[0] - x1[0]);
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>&,
                              const Eigen::Ref<const Eigen::VectorXd>&, SparseMatrixD& K,
                              SparseMatrixD& C) override {
    K.resize(1, 1);
    K.setZero();
    C.resize(0, 0);
    return ForceStatus::ok;
  }
  bool admissible(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>&) override {
    if (x[0] >= 0) return true;
    ++refused;
    refusals.push_back({x[0], x_accepted, evaluations.size()});
    return false;
  }
  void on_step_accepted(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>&) override {
    if (x[0] < 0) ++accepted_beyond_fence;
    x_accepted = x[0];
  }
};

/// Ball of mass 1 kg on one axis under gravity, on a penalty floor (force k * (-x) for
/// x < 0). States deeper than `limit_m` are inadmissible; accepted states deeper are counted.
class BouncingBall : public SecondOrderProblem {
 public:
  double k = 1e5, g = 9.81, limit_m = 0.05;
  long inadmissible_calls = 0;
  long accepted_inadmissible = 0;
  /// Every forces() call's x, and the last accepted x before it.
  struct Evaluation {
    double x, x_accepted;
  };
  std::vector<Evaluation> evaluations;
  double x_accepted = 1.0;  // the tests start at x = 1
  Eigen::Index num_dofs() const override { return 1; }
  Eigen::VectorXd masses_kg() const override { return Eigen::VectorXd::Ones(1); }
  ForceStatus forces(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    evaluations.push_back({x[0], x_accepted});
    if (x[0] < -limit_m) {
      ++inadmissible_calls;
      return ForceStatus::inadmissible;
    }
    F[0] = -g + (x[0] < 0 ? -k * x[0] : 0.0);
    return ForceStatus::ok;
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>&, SparseMatrixD& K,
                              SparseMatrixD& C) override {
    if (x[0] < -limit_m) {
      ++inadmissible_calls;
      return ForceStatus::inadmissible;
    }
    K = diagonal({x[0] < 0 ? -k : 0.0});
    C.resize(1, 1);
    return ForceStatus::ok;
  }
  void on_step_accepted(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>&) override {
    if (x[0] < -limit_m) ++accepted_inadmissible;
    x_accepted = x[0];
  }
  /// Exact: the path x0 -> x1 leaves the admissible set x >= -limit_m where it crosses it.
  double safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                       const Eigen::Ref<const Eigen::VectorXd>& x1) override {
    return x1[0] >= -limit_m ? 1.0 : (x0[0] + limit_m) / (x0[0] - x1[0]);
  }
  double energy(double x, double v) const {
    return g * x + 0.5 * v * v + (x < 0 ? 0.5 * k * x * x : 0.0);
  }
};

/// Harmonic oscillator (m = 1 kg, k = 25 N/m) whose forces fail after t_fail_s: either
/// inadmissible or by throwing std::runtime_error("fixture exploded ...").
class FailingOscillator : public SecondOrderProblem {
 public:
  enum class Mode { none, inadmissible, throw_error };
  Mode mode = Mode::none;
  double t_fail_s = 0.3;
  Eigen::Index num_dofs() const override { return 1; }
  Eigen::VectorXd masses_kg() const override { return Eigen::VectorXd::Ones(1); }
  ForceStatus forces(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    if (t > t_fail_s && mode == Mode::throw_error)
      throw std::runtime_error("fixture exploded at t = " + std::to_string(t));
    if (t > t_fail_s && mode == Mode::inadmissible) return ForceStatus::inadmissible;
    F[0] = -25.0 * x[0];
    return ForceStatus::ok;
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>&,
                              const Eigen::Ref<const Eigen::VectorXd>&, SparseMatrixD& K,
                              SparseMatrixD& C) override {
    K = diagonal({-25.0});
    C.resize(1, 1);
    return ForceStatus::ok;
  }
  std::string last_refusal() const override {
    return mode == Mode::inadmissible ? "fixture refuses every t > t_fail_s" : "";
  }
};

/// x'' = x^3 (m = 1 kg, F = x^3 N): from x0 = 1 m, v0 = 1/sqrt(2) m/s the exact solution
/// x(t) = 1 / (1 - t / sqrt(2)) (energy v^2/2 - x^4/4 = 0) blows up at t = sqrt(2) s.
class BlowUp : public SecondOrderProblem {
 public:
  Eigen::Index num_dofs() const override { return 1; }
  Eigen::VectorXd masses_kg() const override { return Eigen::VectorXd::Ones(1); }
  ForceStatus forces(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    F[0] = x[0] * x[0] * x[0];
    return ForceStatus::ok;
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>&, SparseMatrixD& K,
                              SparseMatrixD& C) override {
    K = diagonal({3.0 * x[0] * x[0]});
    C.resize(1, 1);
    return ForceStatus::ok;
  }
  static double exact_x(double t) { return 1.0 / (1.0 - t / std::sqrt(2.0)); }
};

/// Spring (m = 1 kg, k = 1e4 N/m) that records the time of every force evaluation (trial
/// times, in order, each with the number of steps accepted before it) and of every accepted
/// step. Two ways to fail a step attempt:
/// - `soft_jacobian`: force_jacobians reports K = 0, so CVODE's simplified Newton iteration
///   contracts by h^2 k / m per iteration and diverges for h > 0.014 s;
/// - forces at t > `t_refuse_s` are inadmissible, so every BDF predictor past it is refused.
class StepProbe : public SecondOrderProblem {
 public:
  static constexpr double k = 1e4;
  bool soft_jacobian = false;
  double t_refuse_s = std::numeric_limits<double>::infinity();
  std::vector<double> trial_times, accepted_times;
  std::vector<size_t> accepted_before_trial;
  Eigen::Index num_dofs() const override { return 1; }
  Eigen::VectorXd masses_kg() const override { return Eigen::VectorXd::Ones(1); }
  ForceStatus forces(double t, const Eigen::Ref<const Eigen::VectorXd>& x,
                     const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> F) override {
    trial_times.push_back(t);
    accepted_before_trial.push_back(accepted_times.size());
    if (t > t_refuse_s) return ForceStatus::inadmissible;
    F[0] = -k * x[0];
    return ForceStatus::ok;
  }
  ForceStatus force_jacobians(double, const Eigen::Ref<const Eigen::VectorXd>&,
                              const Eigen::Ref<const Eigen::VectorXd>&, SparseMatrixD& K,
                              SparseMatrixD& C) override {
    K = diagonal({soft_jacobian ? 0.0 : -k});
    C.resize(1, 1);
    return ForceStatus::ok;
  }
  void on_step_accepted(double t, const Eigen::Ref<const Eigen::VectorXd>&,
                        const Eigen::Ref<const Eigen::VectorXd>&) override {
    accepted_times.push_back(t);
  }
  /// The first trial time after `t_s` that differs from it, or NaN.
  double next_trial_after(double t_s) const {
    for (size_t i = 0; i + 1 < trial_times.size(); ++i)
      if (trial_times[i] == t_s) {
        for (size_t j = i + 1; j < trial_times.size(); ++j)
          if (trial_times[j] != t_s) return trial_times[j];
      }
    return std::numeric_limits<double>::quiet_NaN();
  }
};

}  // namespace testing_problems
}  // namespace fabricdrape
