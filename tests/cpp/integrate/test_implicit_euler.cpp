// Tests of the fixed-step backward Euler baseline.
#include "fabricdrape/integrate/implicit_euler.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "fabricdrape/common/error.hpp"
#include "integrate/test_problems.hpp"

namespace fabricdrape {
namespace {

using namespace testing_problems;
using Eigen::VectorXd;

ImplicitEulerOptions with_step(double h) {
  ImplicitEulerOptions o;
  o.step_s = h;
  o.newton_tolerance_m_s = 1e-12;
  o.newton_rtol = 0.0;  // the absolute test only, as these tests were written for
  return o;
}

// Oscillator m = 1 kg, k = 25 N/m (omega = 5 rad/s), x0 = 1 m: error at t = 1 s.
double oscillator_error(double h) {
  LinearProblem p(VectorXd::Ones(1), diagonal({25.0}), SparseMatrixD(1, 1), VectorXd::Zero(1), true);
  ImplicitEuler ie(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), with_step(h));
  ie.advance_to(1.0);
  EXPECT_DOUBLE_EQ(ie.t(), 1.0);
  EXPECT_EQ(p.accepted, ie.stats().steps);
  return std::abs(ie.x()[0] - std::cos(5.0));
}

TEST(ImplicitEuler, FirstOrderConvergence) {
  const double e1 = oscillator_error(2e-3), e2 = oscillator_error(1e-3), e3 = oscillator_error(5e-4);
  std::printf("[ IE order ] errors %.4g %.4g %.4g, ratios %.4f %.4f\n", e1, e2, e3, e1 / e2, e2 / e3);
  // Global error O(h): halving h halves the error, within 10 %.
  EXPECT_NEAR(e1 / e2, 2.0, 0.2);
  EXPECT_NEAR(e2 / e3, 2.0, 0.2);
}

TEST(ImplicitEuler, LinearProblemConvergesInTwoNewtonIterationsPerStep) {
  LinearProblem p(VectorXd::Ones(1), diagonal({25.0}), diagonal({1.0}), VectorXd::Zero(1), true);
  ImplicitEuler ie(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), with_step(1e-2));
  for (int i = 0; i < 10; ++i) ie.step();
  const IntegratorStats s = ie.stats();
  EXPECT_NEAR(ie.t(), 0.1, 1e-14);
  EXPECT_EQ(s.steps, 10);
  EXPECT_EQ(s.last_order, 1);  // backward Euler is BDF1
  // Exact Newton matrix: the first update is exact, the second confirms it (|dv| ~ 1e-16).
  EXPECT_EQ(s.nonlinear_iterations, 20);
  EXPECT_EQ(s.factorizations, 20);
  EXPECT_EQ(s.ldlt_factorizations, 20);
  EXPECT_EQ(s.symbolic_analyses, 1);
  // One backward Euler step of a linear system, by hand: (M + h D + h^2 S) v1 = M v0 - h S x0.
  LinearProblem q(VectorXd::Ones(1), diagonal({25.0}), diagonal({1.0}), VectorXd::Zero(1), true);
  ImplicitEuler one(q, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), with_step(1e-2));
  one.step();
  const double v1 = (0.0 - 1e-2 * 25.0 * 1.0) / (1.0 + 1e-2 * 1.0 + 1e-4 * 25.0);
  EXPECT_NEAR(one.v()[0], v1, 1e-15);
  EXPECT_NEAR(one.x()[0], 1.0 + 1e-2 * v1, 1e-15);
}

TEST(ImplicitEuler, NonSymmetricDampingUsesLuAndConverges) {
  SparseMatrixD D(2, 2);
  D.insert(0, 0) = 0.5;
  D.insert(0, 1) = 3.0;
  D.insert(1, 0) = -3.0;
  D.insert(1, 1) = 0.5;
  const VectorXd mass = (VectorXd(2) << 1.0, 2.0).finished();
  const VectorXd x0 = (VectorXd(2) << 1.0, -0.5).finished(), v0 = (VectorXd(2) << 0.0, 2.0).finished();
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.block<2, 2>(0, 2).setIdentity();
  A.block<2, 2>(2, 0) = -Eigen::Matrix2d(mass.cwiseInverse().asDiagonal()) *
                        Eigen::Matrix2d(Eigen::Vector2d(20.0, 60.0).asDiagonal());
  A.block<2, 2>(2, 2) = -Eigen::Matrix2d(mass.cwiseInverse().asDiagonal()) * Eigen::Matrix2d(D);
  Eigen::Vector4d y0;
  y0 << x0, v0;
  const Eigen::Matrix4d A1 = A * 1.0;
  const Eigen::Vector4d ye = A1.exp() * y0;
  double err[2];
  int k = 0;
  for (double h : {1e-3, 5e-4}) {
    LinearProblem p(mass, diagonal({20.0, 60.0}), D, VectorXd::Zero(2), false);
    ImplicitEuler ie(p, 0.0, x0, v0, with_step(h));
    ie.advance_to(1.0);
    EXPECT_EQ(ie.stats().ldlt_factorizations, 0);
    EXPECT_GT(ie.stats().factorizations, 0);
    err[k++] = (ie.x() - ye.head<2>()).lpNorm<Eigen::Infinity>();
  }
  EXPECT_LT(err[1], 0.05);
  EXPECT_NEAR(err[0] / err[1], 2.0, 0.2);
}

TEST(ImplicitEuler, StiffChainBenchmark) {
  const Eigen::Index n = 1000;
  const double m = 1e-3, k = 1e5, c = 100.0, g = 9.81;
  const SparseMatrixD T = chain_matrix(n);
  LinearProblem p(VectorXd::Constant(n, m), k * T, c * T, VectorXd::Constant(n, -m * g), true);
  ImplicitEulerOptions o = with_step(1e-3);
  o.newton_tolerance_m_s = 1e-9;
  const auto t0 = std::chrono::steady_clock::now();
  ImplicitEuler ie(p, 0.0, VectorXd::Zero(n), VectorXd::Zero(n), o);
  ie.advance_to(1.0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const VectorXd ref = chain_reference(n, m, k, c, g, 1.0);
  const double err = (ie.x() - ref).lpNorm<Eigen::Infinity>();
  const IntegratorStats s = ie.stats();
  std::printf("[ IE chain ] h 1e-3, wall %.3f s, steps %ld, newton %ld, fact %ld, max err %.3g m of %.3g m\n",
              wall, s.steps, s.nonlinear_iterations, s.factorizations, err, ref.cwiseAbs().maxCoeff());
  EXPECT_EQ(s.steps, 1000);
  // First order with h = 1e-3 s: the lowest mode (7.9 rad/s) is damped numerically by
  // about omega^2 h t / 2 = 3 %; the error stays below 10 % of the sag.
  EXPECT_LT(err, 0.1 * ref.cwiseAbs().maxCoeff());
  EXPECT_LT(wall, 5.0);
}

TEST(ImplicitEuler, InadmissibleStateIsAnErrorAndStateIsKept) {
  FailingOscillator p;
  p.mode = FailingOscillator::Mode::inadmissible;
  p.t_fail_s = 0.305;  // between steps, robust to round-off in t
  ImplicitEuler ie(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), with_step(0.01));
  try {
    ie.advance_to(1.0);
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_NE(std::string(e.what()).find("inadmissible"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(ie.t(), 0.3, 1e-9);  // 30 steps accepted; the 31st ends at 0.31 > 0.305
}

TEST(ImplicitEuler, ExceptionFromForcesPropagates) {
  FailingOscillator p;
  p.mode = FailingOscillator::Mode::throw_error;
  p.t_fail_s = 0.305;
  ImplicitEuler ie(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), with_step(0.01));
  EXPECT_THROW(
      {
        try {
          ie.advance_to(1.0);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("fixture exploded"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
  EXPECT_NEAR(ie.t(), 0.3, 1e-9);
}

TEST(ImplicitEuler, InvalidOptionsAreReported) {
  FailingOscillator p;
  ImplicitEulerOptions o;
  o.step_s = 0.0;
  o.max_newton_iterations = 0;
  EXPECT_THROW(ImplicitEuler(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), o), InvalidInput);
}

}  // namespace
}  // namespace fabricdrape
