// Tests of CvodeIntegrator against analytic / independent solutions, its error paths, and
// the symbol isolation of libfabricdrape_cvode.
#include "fabricdrape/integrate/cvode_integrator.hpp"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/integrate/sundials_info.hpp"
#include "integrate/test_problems.hpp"

namespace fabricdrape {
namespace {

using namespace testing_problems;
using Eigen::VectorXd;

CvodeOptions tight() {
  CvodeOptions o;
  o.rtol = 1e-8;
  o.atol_position_m = 1e-10;
  o.atol_velocity_m_s = 1e-10;
  return o;
}

// Three independent oscillators: omega = sqrt(k/m) = 5, 5, 4 rad/s.
LinearProblem harmonic(bool declare_symmetric) {
  VectorXd m(3);
  m << 1.0, 2.0, 0.5;
  return LinearProblem(m, diagonal({25.0, 50.0, 8.0}), SparseMatrixD(3, 3), VectorXd::Zero(3),
                       declare_symmetric);
}

TEST(CvodeIntegrator, HarmonicOscillatorMatchesCosSin) {
  LinearProblem p = harmonic(false);  // symmetry detected numerically
  VectorXd x0(3), v0(3);
  x0 << 1.0, 0.5, -0.2;
  v0 << 0.0, 1.0, 0.0;
  const VectorXd omega = (VectorXd(3) << 5.0, 5.0, 4.0).finished();
  CvodeIntegrator cv(p, 0.0, x0, v0, tight());
  double worst = 0.0;
  for (double t : {0.5, 1.0, 2.0, 3.5, 5.0}) {
    cv.advance_to(t);
    ASSERT_DOUBLE_EQ(cv.t(), t);
    for (int i = 0; i < 3; ++i) {
      const double xe = x0[i] * std::cos(omega[i] * t) + v0[i] / omega[i] * std::sin(omega[i] * t);
      const double ve = -x0[i] * omega[i] * std::sin(omega[i] * t) + v0[i] * std::cos(omega[i] * t);
      const double amp = std::hypot(x0[i], v0[i] / omega[i]);
      worst = std::max(worst, std::abs(cv.x()[i] - xe) / amp);
      worst = std::max(worst, std::abs(cv.v()[i] - ve) / (amp * omega[i]));
    }
  }
  // rtol 1e-8 per step; global error over 5 s (4 periods) stays below 1e-6 of the amplitude.
  EXPECT_LT(worst, 1e-6);
  const IntegratorStats s = cv.stats();
  EXPECT_EQ(p.accepted, s.steps);  // the hook saw every accepted step
  EXPECT_TRUE(p.monotone);
  EXPECT_GT(s.factorizations, 0);
  EXPECT_EQ(s.ldlt_factorizations, s.factorizations);  // symmetric: LDL^T only
  EXPECT_LT(s.jacobian_evals, s.steps);                // CVODE reuses Jacobians
  EXPECT_GE(s.linear_solves, s.nonlinear_iterations);
  EXPECT_DOUBLE_EQ(s.current_time_s, 5.0);
  std::printf("[ harmonic ] rel err %.3g, steps %ld, rhs %ld, jac %ld, fact %ld, solves %ld, "
              "newton %ld, ncf %ld, etf %ld\n",
              worst, s.steps, s.rhs_evals, s.jacobian_evals, s.factorizations, s.linear_solves,
              s.nonlinear_iterations, s.nonlinear_convergence_failures, s.error_test_failures);
}

TEST(CvodeIntegrator, LastOrderIsTheBdfOrderInUse) {
  // A smooth problem at a tight tolerance runs at a high BDF order (the error of order q
  // falls as h^(q+1), so CVODE's order selection raises q; CVODE 6.4 User Guide, sec. 2.1);
  // with max_order 1 it is BDF1 throughout. Before any step there is no order yet.
  const VectorXd x0 = (VectorXd(3) << 1.0, 0.5, -0.2).finished();
  LinearProblem p = harmonic(true);
  CvodeIntegrator cv(p, 0.0, x0, VectorXd::Zero(3), tight());
  EXPECT_EQ(cv.stats().last_order, 0);
  cv.advance_to(2.0);
  const int q = cv.stats().last_order;
  std::printf("[ order ] last BDF order at rtol 1e-8: %d\n", q);
  EXPECT_GE(q, 3);
  EXPECT_LE(q, 5);
  CvodeOptions one = tight();
  one.max_order = 1;
  LinearProblem p1 = harmonic(true);
  CvodeIntegrator cv1(p1, 0.0, x0, VectorXd::Zero(3), one);
  cv1.advance_to(0.05);
  EXPECT_EQ(cv1.stats().last_order, 1);
}

TEST(CvodeIntegrator, DampedOscillatorMatchesAnalytic) {
  // m = 1 kg, k = 100 N/m, c = 2 N s/m: omega0 = 10 rad/s, zeta = 0.1.
  LinearProblem p(VectorXd::Ones(1), diagonal({100.0}), diagonal({2.0}), VectorXd::Zero(1), true);
  CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), tight());
  const double w0 = 10.0, zeta = 0.1, wd = w0 * std::sqrt(1 - zeta * zeta);
  double worst = 0.0;
  for (double t = 0.25; t <= 3.0 + 1e-12; t += 0.25) {
    cv.advance_to(t);
    const double xe = std::exp(-zeta * w0 * t) * (std::cos(wd * t) + zeta * w0 / wd * std::sin(wd * t));
    worst = std::max(worst, std::abs(cv.x()[0] - xe));
  }
  EXPECT_LT(worst, 1e-6);  // amplitude 1 m
}

// One oscillating node among `nodes` (3 dofs each, the others at rest at x = 0 and staying
// there): the global error of the moving node after 2 s (4 periods at 20 rad/s) against
// cos/sin, relative to its amplitude, and the step count.
struct LoneNodeRun {
  double error;
  long steps;
};
LoneNodeRun lone_oscillating_node(int nodes, ErrorNorm norm) {
  const int n = 3 * nodes;
  const double omega = 20.0;
  LinearProblem p(VectorXd::Ones(n), diagonal(std::vector<double>(n, omega * omega)),
                  SparseMatrixD(n, n), VectorXd::Zero(n), true);
  VectorXd x0 = VectorXd::Zero(n), v0 = VectorXd::Zero(n);
  x0.head<3>() << 0.0, 0.0, 2e-2;  // m; only the triple's last coordinate moves
  CvodeOptions o;
  o.rtol = 1e-4;
  o.atol_position_m = 1e-6;
  o.atol_velocity_m_s = 1e-5;
  o.error_norm = norm;
  CvodeIntegrator cv(p, 0.0, x0, v0, o);
  cv.advance_to(2.0);
  const double amp = x0.head<3>().norm();
  const VectorXd xe = x0.head<3>() * std::cos(omega * 2.0);
  return {(cv.x().head<3>() - xe).norm() / amp, cv.stats().steps};
}

TEST(CvodeIntegrator, PerNodeAndBlendedNormsBoundOneNodesError) {
  // CVODE's RMS norm over 2 * 3 * 600 components lets the one moving node carry an error
  // sqrt(600) = 24.5 times larger per step than it could alone; the per-node norm (largest
  // RMS of a node's position or velocity triple) gives it the accuracy it has alone. The
  // reference is the analytic solution; alone, both norms agree (one node: RMS over 6
  // components against the larger of two triples, within sqrt(2)).
  // The blended norm lets the node carry at most kBlendedNormNodeFactor = 10 tolerances
  // (the RMS norm here: up to sqrt(3600 / 3) = 34.6), so its error lies in between.
  const LoneNodeRun alone = lone_oscillating_node(1, ErrorNorm::rms);
  const LoneNodeRun rms = lone_oscillating_node(600, ErrorNorm::rms);
  const LoneNodeRun node = lone_oscillating_node(600, ErrorNorm::per_node);
  const LoneNodeRun blended = lone_oscillating_node(600, ErrorNorm::blended);
  std::printf("[ lone node ] error alone %.3g (%ld steps), among 600 nodes: RMS norm %.3g "
              "(%ld steps), per-node norm %.3g (%ld steps), blended %.3g (%ld steps)\n",
              alone.error, alone.steps, rms.error, rms.steps, node.error, node.steps,
              blended.error, blended.steps);
  EXPECT_GT(rms.error, 5.0 * alone.error);  // the diluted test: much less accurate
  EXPECT_LT(node.error, 2.0 * alone.error);
  EXPECT_GT(node.error, 0.25 * alone.error);
  EXPECT_LT(rms.steps, node.steps);
  EXPECT_LT(blended.error, 0.7 * rms.error);
  EXPECT_GT(blended.error, 1.5 * node.error);
  EXPECT_LT(blended.steps, node.steps);
}

TEST(CvodeIntegrator, StepReturnsIncreasingTimesAndReinitRestarts) {
  LinearProblem p = harmonic(true);
  VectorXd x0 = VectorXd::Ones(3), v0 = VectorXd::Zero(3);
  CvodeIntegrator cv(p, 0.0, x0, v0, tight());
  double last = 0.0;
  int n = 0;
  while (cv.t() < 0.5) {
    const double t = cv.step();
    EXPECT_GT(t, last);
    EXPECT_DOUBLE_EQ(t, cv.t());
    last = t;
    ++n;
  }
  EXPECT_EQ(cv.stats().steps, n);
  // Restart from a new state at t = 10 s; compare with the analytic solution from there.
  cv.reinit(10.0, VectorXd::Zero(3), VectorXd::Ones(3));
  EXPECT_EQ(cv.stats().steps, 0);
  cv.advance_to(11.0);
  EXPECT_NEAR(cv.x()[0], std::sin(5.0) / 5.0, 1e-6);
  EXPECT_NEAR(cv.x()[2], std::sin(4.0) / 4.0, 1e-6);
}

TEST(CvodeIntegrator, StiffChainOf1000NodesIsFastAndMatchesModalSolution) {
  const Eigen::Index n = 1000;
  const double m = 1e-3, k = 1e5, c = 100.0, g = 9.81;
  ASSERT_LT(chain_eigen_residual(n), 1e-10);  // the analytic eigenpairs are right
  const SparseMatrixD T = chain_matrix(n);
  LinearProblem p(VectorXd::Constant(n, m), k * T, c * T, VectorXd::Constant(n, -m * g), true);
  CvodeOptions o;
  o.rtol = 1e-6;
  o.atol_position_m = 1e-9;
  o.atol_velocity_m_s = 1e-7;
  const auto t0 = std::chrono::steady_clock::now();
  CvodeIntegrator cv(p, 0.0, VectorXd::Zero(n), VectorXd::Zero(n), o);
  cv.advance_to(1.0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const VectorXd ref = chain_reference(n, m, k, c, g, 1.0);
  const double sag = ref.cwiseAbs().maxCoeff();
  const double err = (cv.x() - ref).lpNorm<Eigen::Infinity>();
  const IntegratorStats s = cv.stats();
  std::printf("[ chain ] n %ld, wall %.3f s, steps %ld, rhs %ld, jac %ld, fact %ld (symbolic %ld), "
              "solves %ld, newton %ld, ncf %ld, etf %ld, last h %.3g s; times: forces %.3f, "
              "jac %.3f, fact %.3f, solve %.3f s; max err %.3g m of %.3g m\n",
              static_cast<long>(n), wall, s.steps, s.rhs_evals, s.jacobian_evals, s.factorizations,
              s.symbolic_analyses, s.linear_solves, s.nonlinear_iterations,
              s.nonlinear_convergence_failures, s.error_test_failures, s.last_step_s,
              s.forces_time_s, s.jacobians_time_s, s.factorization_time_s, s.solve_time_s, err, sag);
  EXPECT_LT(err, 1e-4 * sag);
  EXPECT_EQ(s.symbolic_analyses, 1);  // constant pattern: one symbolic analysis
  EXPECT_LT(wall, 2.0);               // stack notes: sparse direct 0.09-0.12 s on this machine
}

TEST(CvodeIntegrator, NonSymmetricDampingUsesLuAndMatchesMatrixExponential) {
  // Gyroscopic + viscous damping D = [[c, g], [-g, c]]: dF/dv = -D is not symmetric.
  SparseMatrixD D(2, 2);
  D.insert(0, 0) = 0.5;
  D.insert(0, 1) = 3.0;
  D.insert(1, 0) = -3.0;
  D.insert(1, 1) = 0.5;
  const VectorXd mass = (VectorXd(2) << 1.0, 2.0).finished();
  LinearProblem p(mass, diagonal({20.0, 60.0}), D, VectorXd::Zero(2), false);
  const VectorXd x0 = (VectorXd(2) << 1.0, -0.5).finished(), v0 = (VectorXd(2) << 0.0, 2.0).finished();
  CvodeIntegrator cv(p, 0.0, x0, v0, tight());
  cv.advance_to(2.0);
  // Reference: y(t) = exp(A t) y0 with A = [[0, I], [-M^-1 S, -M^-1 D]] (Eigen's Pade expm).
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  A.block<2, 2>(0, 2).setIdentity();
  Eigen::Matrix2d S = Eigen::Vector2d(20.0, 60.0).asDiagonal();
  Eigen::Matrix2d Dd = Eigen::Matrix2d(D);
  Eigen::Matrix2d Minv = mass.cwiseInverse().asDiagonal();
  A.block<2, 2>(2, 0) = -Minv * S;
  A.block<2, 2>(2, 2) = -Minv * Dd;
  Eigen::Vector4d y0;
  y0 << x0, v0;
  const Eigen::Matrix4d At = A * 2.0;
  const Eigen::Vector4d ye = At.exp() * y0;
  EXPECT_LT((cv.x() - ye.head<2>()).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LT((cv.v() - ye.tail<2>()).lpNorm<Eigen::Infinity>(), 1e-5);
  const IntegratorStats s = cv.stats();
  EXPECT_GT(s.factorizations, 0);
  EXPECT_EQ(s.ldlt_factorizations, 0);  // all LU
}

// CVODE with the library's compiled vector operations (the default) and with SUNDIALS's own
// serial ones (which Debian builds unoptimised): the same steps and the same final state,
// bit for bit. Three runs that use different operations: the stiff chain (linear sums,
// norms, the Nordsieck updates of orders up to 5), the bouncing ball with refused trial
// states (step cuts and order changes), and ticks passed with advance_past (interpolation,
// N_VLinearCombination), with the per-node norm.
TEST(CvodeIntegrator, CompiledVectorOpsGiveBitIdenticalRuns) {
  struct Outcome {
    IntegratorStats s;
    double t;
    VectorXd x, v;
  };
  auto expect_identical = [](const Outcome& a, const Outcome& b) {
    EXPECT_EQ(a.s.steps, b.s.steps);
    EXPECT_EQ(a.s.rhs_evals, b.s.rhs_evals);
    EXPECT_EQ(a.s.jacobian_evals, b.s.jacobian_evals);
    EXPECT_EQ(a.s.factorizations, b.s.factorizations);
    EXPECT_EQ(a.s.nonlinear_convergence_failures, b.s.nonlinear_convergence_failures);
    EXPECT_EQ(a.s.error_test_failures, b.s.error_test_failures);
    EXPECT_EQ(a.t, b.t);
    ASSERT_EQ(a.x.size(), b.x.size());
    EXPECT_TRUE((a.x.array() == b.x.array()).all());
    EXPECT_TRUE((a.v.array() == b.v.array()).all());
  };
  for (int scenario = 0; scenario < 3; ++scenario) {
    SCOPED_TRACE(scenario);
    Outcome out[2];
    for (int compiled = 0; compiled < 2; ++compiled) {
      CvodeOptions o;
      o.compiled_vector_ops = compiled == 1;
      if (scenario == 0) {
        const Eigen::Index n = 300;
        const SparseMatrixD T = chain_matrix(n);
        LinearProblem p(VectorXd::Constant(n, 1e-3), 1e5 * T, 100.0 * T,
                        VectorXd::Constant(n, -9.81e-3), true);
        o.rtol = 1e-6;
        o.atol_position_m = 1e-9;
        o.atol_velocity_m_s = 1e-7;
        CvodeIntegrator cv(p, 0.0, VectorXd::Zero(n), VectorXd::Zero(n), o);
        cv.advance_to(0.5);
        out[compiled] = {cv.stats(), cv.t(), cv.x(), cv.v()};
      } else if (scenario == 1) {
        BouncingBall p;
        o.rtol = 1e-7;
        o.atol_position_m = 1e-9;
        o.atol_velocity_m_s = 1e-7;
        o.initial_step_s = 1.0;
        CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), o);
        cv.advance_to(2.0);
        EXPECT_GT(p.inadmissible_calls, 0);
        out[compiled] = {cv.stats(), cv.t(), cv.x(), cv.v()};
      } else {
        const Eigen::Index n = 30;  // 10 nodes of 3 dofs: the per-node norm applies
        const SparseMatrixD T = chain_matrix(n);
        LinearProblem p(VectorXd::Constant(n, 0.01), 50.0 * T, 0.05 * T,
                        VectorXd::Constant(n, -0.0981), true);
        o.error_norm = ErrorNorm::per_node;
        CvodeIntegrator cv(p, 0.0, VectorXd::LinSpaced(n, 0.0, 0.1), VectorXd::Zero(n), o);
        for (int k = 1; k <= 40; ++k) cv.advance_past(0.025 * k, 1.0);
        out[compiled] = {cv.stats(), cv.t(), cv.x(), cv.v()};
      }
    }
    EXPECT_GT(out[1].s.steps, 10);
    expect_identical(out[0], out[1]);
  }
}

TEST(CvodeIntegrator, StepsAroundInadmissibleRegion) {
  BouncingBall p;
  CvodeOptions o;
  o.rtol = 1e-7;
  o.atol_position_m = 1e-9;
  o.atol_velocity_m_s = 1e-7;
  o.initial_step_s = 1.0;  // a first trial step that falls deep into the floor
  CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), o);
  const double e0 = p.energy(1.0, 0.0);
  cv.advance_to(2.0);  // about two bounces
  EXPECT_GT(p.inadmissible_calls, 0);      // trial states were rejected ...
  EXPECT_EQ(p.accepted_inadmissible, 0);   // ... and never accepted
  // Elastic penalty contact conserves energy: an independent check of the path.
  EXPECT_NEAR(p.energy(cv.x()[0], cv.v()[0]), e0, 1e-3 * e0);
  std::printf("[ bounce ] inadmissible trial evaluations %ld, steps %ld, ncf %ld\n",
              p.inadmissible_calls, cv.stats().steps, cv.stats().nonlinear_convergence_failures);
}

TEST(CvodeIntegrator, ConvergedIterateOutsideAdmissibleSetIsNeverAccepted) {
  // forces() never refuses, so without the check of the converged Newton iterate CVODE
  // would fall through the fence at x = 0 (t = sqrt(2 * 0.1 / 9.81) = 0.143 s) unhindered.
  // With the check, CVODE approaches the fence in ever smaller steps (each overshooting
  // trial is refused and retried 4x smaller), so the step budget runs out there.
  FenceProblem p;
  CvodeOptions o = tight();
  o.max_num_steps = 300;
  CvodeIntegrator cv(p, 0.0, VectorXd::Constant(1, 0.1), VectorXd::Zero(1), o);
  EXPECT_THROW(cv.advance_to(1.0), SimulationError);  // cannot get past the fence
  EXPECT_GT(cv.stats().inadmissible_iterates, 0);
  EXPECT_EQ(cv.stats().inadmissible_iterates, p.refused);
  EXPECT_EQ(p.accepted_beyond_fence, 0);
  EXPECT_GE(cv.x()[0], 0.0);
  EXPECT_NEAR(cv.t(), std::sqrt(2 * 0.1 / 9.81), 1e-3);  // stopped at the fence
}

// The stall that options.stall_step_s ends: every trial step past the fence is refused, so
// CVODE approaches it in ever shorter accepted steps. With the default guard (1e-10 s) the
// run stops with a clear error after a few hundred steps; without it (0) the whole step
// budget goes (a 100,000-step budget took 15 minutes on Example 1's stall).
TEST(CvodeIntegrator, StallGuardEndsARunStuckAtAnInadmissibleWall) {
  auto run = [](double stall_step_s, long max_steps, std::string* msg) {
    FenceProblem p;
    CvodeOptions o = tight();
    o.stall_step_s = stall_step_s;
    o.max_num_steps = max_steps;
    CvodeIntegrator cv(p, 0.0, VectorXd::Constant(1, 0.1), VectorXd::Zero(1), o);
    try {
      cv.advance_to(1.0);
      ADD_FAILURE() << "expected SimulationError";
    } catch (const SimulationError& e) {
      *msg = e.what();
    }
    EXPECT_EQ(p.accepted_beyond_fence, 0);
    EXPECT_NEAR(cv.t(), std::sqrt(2 * 0.1 / 9.81), 1e-3);  // the last accepted state
    return cv.stats().steps;
  };
  std::string msg;
  ASSERT_EQ(CvodeOptions().stall_step_s, 1e-10);
  const long guarded = run(1e-10, 100000, &msg);
  std::printf("[ stall ] %ld steps: %s\n", guarded, msg.c_str());
  EXPECT_LT(guarded, 2000);
  EXPECT_NE(msg.find("stalled"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stall_step_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("keeps the last accepted state"), std::string::npos) << msg;
  // The guard off: the step budget runs out instead (a smaller budget than the default:
  // without the guard the step size underflows to 0 after about 850 steps here, and CVODE
  // then loops inside one step).
  const long unguarded = run(0.0, 300, &msg);
  EXPECT_EQ(unguarded, 300);
  EXPECT_NE(msg.find("CV_TOO_MUCH_WORK"), std::string::npos) << msg;
  CvodeOptions bad;
  bad.stall_step_s = -1.0;
  FenceProblem p;
  EXPECT_THROW(CvodeIntegrator(p, 0.0, VectorXd::Constant(1, 0.1), VectorXd::Zero(1), bad),
               InvalidInput);
}

TEST(CvodeIntegrator, InadmissibleEverywhereAfterSomeTimeGivesClearError) {
  FailingOscillator p;
  p.mode = FailingOscillator::Mode::inadmissible;
  p.t_fail_s = 0.5;
  CvodeOptions o = tight();
  o.max_num_steps = 2000;
  CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), o);
  try {
    cv.advance_to(1.0);
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    std::printf("[ inadmissible ] %s\n", msg.c_str());
    // The stall guard (options.stall_step_s) ends this run: every trial past t_fail_s is
    // refused, so the accepted steps shrink towards it. The message names the time and the
    // problem's reason for the refusals.
    EXPECT_NE(msg.find("stalled"), std::string::npos) << msg;
    EXPECT_NE(msg.find("t = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("fixture refuses every t > t_fail_s"), std::string::npos) << msg;
  }
  EXPECT_LE(cv.t(), 0.5);
  EXPECT_GT(cv.t(), 0.45);
  EXPECT_NEAR(cv.x()[0], std::cos(5.0 * cv.t()), 1e-6);  // the last accepted state
}

TEST(CvodeIntegrator, AdvancePastDoesNotStopButLandsOnItsStopTime) {
  // The oscillator above followed with 100 ticks of 0.05 s up to 5 s: advance_past never
  // stops at a tick (t ends in [tick, stop]), lands exactly on the stop time 5 s with the
  // same accuracy against cos/sin, and takes fewer steps than 100 exact stops.
  const VectorXd omega = (VectorXd(3) << 5.0, 5.0, 4.0).finished();
  VectorXd x0(3), v0(3);
  x0 << 1.0, 0.5, -0.2;
  v0 << 0.0, 1.0, 0.0;
  auto run = [&](bool exact, long& steps) {
    LinearProblem p = harmonic(true);
    CvodeIntegrator cv(p, 0.0, x0, v0, tight());
    for (int k = 1; k <= 100; ++k) {
      const double tick = 0.05 * k;
      if (exact) {
        cv.advance_to(tick);
        EXPECT_DOUBLE_EQ(cv.t(), tick);
      } else {
        cv.advance_past(tick, 5.0);
        EXPECT_GE(cv.t(), tick);
        EXPECT_LE(cv.t(), 5.0);
      }
    }
    EXPECT_EQ(cv.t(), 5.0);  // the stop time itself, not a step beyond it
    steps = cv.stats().steps;
    double worst = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double xe = x0[i] * std::cos(omega[i] * 5.0) + v0[i] / omega[i] * std::sin(omega[i] * 5.0);
      worst = std::max(worst, std::abs(cv.x()[i] - xe) / std::hypot(x0[i], v0[i] / omega[i]));
    }
    return worst;
  };
  long exact_steps = 0, past_steps = 0;
  const double e_exact = run(true, exact_steps), e_past = run(false, past_steps);
  std::printf("[ advance_past ] 100 ticks: %ld steps with exact stops, %ld without; errors "
              "%.2e, %.2e\n", exact_steps, past_steps, e_exact, e_past);
  // rtol 1e-8 per step: the global error over 4 periods stays below 1e-5 of the amplitude
  // (the exact stops' extra short steps make that run slightly more accurate).
  EXPECT_LT(e_past, 1e-5);
  EXPECT_LT(e_exact, 1e-5);
  EXPECT_LT(past_steps, exact_steps);
  LinearProblem p = harmonic(true);
  CvodeIntegrator cv(p, 0.0, x0, v0, tight());
  EXPECT_THROW(cv.advance_past(1.0, 0.5), InvalidInput);  // stop before the target
}

TEST(CvodeIntegrator, CvodeOwnFailureFlagAndMessageAreReported) {
  // Inadmissible for every t > 0: CVODE itself gives up on the first step (its own flag,
  // not the step budget of advance_to) and its message goes into the exception.
  FailingOscillator p;
  p.mode = FailingOscillator::Mode::inadmissible;
  p.t_fail_s = 0.0;
  CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), tight());
  try {
    cv.advance_to(1.0);
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    std::printf("[ first step ] %s\n", msg.c_str());
    EXPECT_NE(msg.find("CV_"), std::string::npos);
    EXPECT_EQ(msg.find("max_num_steps"), std::string::npos);
    EXPECT_NE(msg.find("CVODE::CVode"), std::string::npos);  // CVODE's own text
    // and the problem's reason for refusing the trial states
    EXPECT_NE(msg.find("last refused trial state: fixture refuses every t > t_fail_s"),
              std::string::npos);
  }
  EXPECT_EQ(cv.t(), 0.0);
  EXPECT_EQ(cv.x()[0], 1.0);
}

TEST(CvodeIntegrator, ExceptionFromForcesComesOutUnchangedAndStateIsKept) {
  FailingOscillator p;
  p.mode = FailingOscillator::Mode::throw_error;
  p.t_fail_s = 0.3;
  CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), tight());
  bool caught = false;
  try {
    cv.advance_to(1.0);
  } catch (const SimulationError&) {
    ADD_FAILURE() << "the problem's exception was replaced by a SimulationError";
  } catch (const std::runtime_error& e) {
    caught = true;
    EXPECT_NE(std::string(e.what()).find("fixture exploded"), std::string::npos);
  }
  EXPECT_TRUE(caught);
  EXPECT_LE(cv.t(), 0.3);
  EXPECT_GT(cv.t(), 0.2);
  EXPECT_NEAR(cv.x()[0], std::cos(5.0 * cv.t()), 1e-6);
  // The integrator can go on from the kept state once the problem behaves.
  p.mode = FailingOscillator::Mode::none;
  cv.advance_to(1.0);
  EXPECT_NEAR(cv.x()[0], std::cos(5.0), 1e-6);
}

TEST(CvodeIntegrator, DivergentProblemReportsFlagAndKeepsLastGoodState) {
  BlowUp p;
  CvodeOptions o = tight();
  o.max_num_steps = 500;
  CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Constant(1, 1.0 / std::sqrt(2.0)), o);
  try {
    cv.advance_to(2.0);  // past the blow-up at sqrt(2) s
    FAIL() << "expected SimulationError";
  } catch (const SimulationError& e) {
    const std::string msg = e.what();
    std::printf("[ blow-up ] %s\n", msg.c_str());
    EXPECT_NE(msg.find("CV_"), std::string::npos);
  }
  EXPECT_LT(cv.t(), std::sqrt(2.0));
  ASSERT_TRUE(std::isfinite(cv.x()[0]));
  EXPECT_NEAR(cv.x()[0] / BlowUp::exact_x(cv.t()), 1.0, 1e-3);
}

// The step cut after a failed attempt depends on why it failed: a Newton divergence (the
// Newton matrix is far too soft here) cuts the first attempt by divergence_step_factor,
// every later failure of the step by convergence_failure_step_factor; a refused BDF
// predictor always by convergence_failure_step_factor. The trial times show the cuts: a
// BDF step from t_n of length h evaluates the forces at t_n + h.
TEST(CvodeIntegrator, StepCutsFollowTheCauseOfTheNewtonFailure) {
  const double h0 = 0.03;  // h0^2 k / m = 9: the simplified Newton iteration diverges
  for (double factor : {0.5, 0.3}) {
    StepProbe p;
    p.soft_jacobian = true;
    CvodeOptions o;
    o.initial_step_s = h0;
    o.divergence_step_factor = factor;
    CvodeIntegrator cv(p, 0.0, VectorXd::Constant(1, 0.01), VectorXd::Zero(1), o);
    cv.advance_past(1e-9, 1.0);  // one step
    ASSERT_EQ(p.accepted_times.size(), 1u);
    const double t1 = p.next_trial_after(h0);
    EXPECT_NEAR(t1, factor * h0, 1e-12 * h0) << "divergence_step_factor " << factor;
    // 0.015 s still diverges (h^2 k / m = 2.25); that second failure is cut by 0.25
    if (factor == 0.5) EXPECT_NEAR(p.next_trial_after(t1), 0.25 * t1, 1e-12 * h0);
    EXPECT_GE(cv.stats().newton_divergences, 1);
    EXPECT_EQ(cv.stats().inadmissible_predictors, 0);
    EXPECT_NEAR(cv.t(), p.accepted_times[0], 0.0);
  }
  {
    StepProbe p;  // exact Jacobian; every predictor past t = 0.05 s is refused
    p.t_refuse_s = 0.05;
    CvodeOptions o;
    o.max_step_s = 0.004;
    CvodeIntegrator cv(p, 0.0, VectorXd::Constant(1, 0.01), VectorXd::Zero(1), o);
    EXPECT_THROW(cv.advance_to(0.1), SimulationError);
    double first_refused = std::numeric_limits<double>::quiet_NaN(), tn = 0.0;
    for (size_t i = 0; i < p.trial_times.size(); ++i)
      if (p.trial_times[i] > 0.05) {
        first_refused = p.trial_times[i];
        ASSERT_GT(p.accepted_before_trial[i], 0u);
        tn = p.accepted_times[p.accepted_before_trial[i] - 1];  // the step started there
        break;
      }
    ASSERT_TRUE(std::isfinite(first_refused));
    const double h = first_refused - tn, t1 = p.next_trial_after(first_refused);
    EXPECT_NEAR((t1 - tn) / h, 0.25, 1e-9);  // convergence_failure_step_factor
    EXPECT_GT(cv.stats().inadmissible_predictors, 0);
    EXPECT_EQ(cv.stats().newton_divergences, 0);
  }
}

TEST(CvodeIntegrator, InvalidInputListsAllViolations) {
  LinearProblem p = harmonic(true);
  CvodeOptions o;
  o.rtol = -1.0;
  o.max_order = 7;
  o.convergence_failure_step_factor = 1.0;
  o.divergence_step_factor = 0.0;
  try {
    CvodeIntegrator cv(p, 0.0, VectorXd::Ones(2), VectorXd::Zero(3), o);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 5u);  // x size, rtol, max_order, two step factors
    EXPECT_NE(std::string(e.what()).find("convergence_failure_step_factor"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("divergence_step_factor"), std::string::npos);
  }
}

// Debian's libSimTKmath exports SUNDIALS-named symbols (docs/stack.md): the CVODE library
// must neither import nor export any. Locates the library through dladdr on one of its
// exported functions and runs `nm -D` on it.
TEST(CvodeIntegrator, LibraryNeitherImportsNorExportsSundialsSymbols) {
  Dl_info info{};
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&sundials_version), &info), 0);
  ASSERT_NE(info.dli_fname, nullptr);
  const std::string lib = info.dli_fname;
  ASSERT_NE(lib.find("fabricdrape_cvode"), std::string::npos) << lib;
  for (const char* which : {"--undefined-only", "--defined-only"}) {
    const std::string cmd = std::string("nm -D ") + which + " '" + lib + "' 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char line[4096];
    int lines = 0;
    std::string offending;
    while (std::fgets(line, sizeof line, pipe)) {
      ++lines;
      std::string l(line);
      const auto sp = l.find_last_of(' ');
      const std::string sym = l.substr(sp + 1);
      if (sym.rfind("N_V", 0) == 0 || sym.rfind("SUN", 0) == 0 || sym.rfind("CVode", 0) == 0 ||
          sym.rfind("cvode", 0) == 0)
        offending += sym;
    }
    const int rc = pclose(pipe);
    ASSERT_EQ(rc, 0) << "nm failed: " << cmd;
    EXPECT_GT(lines, 0) << which;
    EXPECT_TRUE(offending.empty()) << which << ":\n" << offending;
  }
  EXPECT_EQ(sundials_version().rfind("6.4", 0), 0u);
}

// restart_inadmissible_predictors (on by default): an inadmissible BDF predictor x_p is
// not a failed attempt; the Newton iteration starts on the safe part of the path from the
// last accepted state x_a instead, at x_a + 0.5 f (x_p - x_a) with f the problem's safe
// fraction. The bouncing ball's safe fraction is exact (where the path crosses x = -limit),
// so every restart must start there, and that start is admissible. It changes how the
// iteration gets to the solution, not the solution: the ball's energy (elastic penalty
// contact, conservative) is kept within 1e-3 with and without it.
TEST(CvodeIntegrator, InadmissiblePredictorsRestartHalfwayAlongTheSafePath) {
  auto run = [](bool restart, bool backtrack, long* starts_halfway) {
    BouncingBall p;
    CvodeOptions o;
    o.rtol = 1e-7;
    o.atol_position_m = 1e-9;
    o.atol_velocity_m_s = 1e-7;
    o.restart_inadmissible_predictors = restart;
    o.restart_refused_iterates = restart;  // (the ball's admissible() never refuses)
    o.backtrack_inadmissible_updates = backtrack;
    CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), o);
    const double e0 = p.energy(1.0, 0.0);
    cv.advance_to(2.0);
    EXPECT_EQ(p.accepted_inadmissible, 0);
    EXPECT_NEAR(p.energy(cv.x()[0], cv.v()[0]), e0, 1e-3 * e0)
        << "restart " << restart << " backtrack " << backtrack;
    *starts_halfway = 0;
    for (size_t i = 0; i + 1 < p.evaluations.size(); ++i) {
      const BouncingBall::Evaluation& e = p.evaluations[i];
      if (e.x >= -p.limit_m) continue;
      const double f = (e.x_accepted + p.limit_m) / (e.x_accepted - e.x);
      const double start = e.x_accepted + 0.5 * f * (e.x - e.x_accepted);
      if (std::abs(p.evaluations[i + 1].x - start) <= 1e-12 * std::abs(start)) {
        EXPECT_GE(p.evaluations[i + 1].x, -p.limit_m);
        ++*starts_halfway;
      }
    }
    const IntegratorStats s = cv.stats();
    std::printf("[ restart %d backtrack %d ] steps %ld, Newton failures %ld, restarts %ld "
                "(%ld halfway), backtracks %ld\n",
                restart, backtrack, s.steps, s.nonlinear_convergence_failures, s.newton_restarts,
                *starts_halfway, s.newton_backtracks);
    return s;
  };
  long halfway_on = 0, halfway_off = 0, halfway_both = 0;
  const IntegratorStats on = run(true, false, &halfway_on);
  const IntegratorStats off = run(false, false, &halfway_off);
  const IntegratorStats both = run(true, true, &halfway_both);
  EXPECT_GT(on.newton_restarts, 0);
  EXPECT_EQ(halfway_on, on.newton_restarts);  // every restart started at the halfway point
  EXPECT_EQ(on.newton_backtracks, 0);
  EXPECT_EQ(off.newton_restarts + off.newton_backtracks, 0);
  EXPECT_EQ(halfway_off, 0);
  EXPECT_GT(both.newton_restarts, 0);
}

// restart_refused_iterates (on by default): a converged iterate y_c that admissible()
// refuses gets one more Newton iteration from y_a + 0.5 f (y_c - y_a) before the attempt
// fails. At the fence the dynamics are linear, so that iteration converges to the same
// refused state and the run still stops at the fence, never past it; the test checks that
// every restart starts where it should and that nothing past the fence is accepted.
TEST(CvodeIntegrator, RefusedIteratesRestartHalfwayAlongTheSafePath) {
  for (bool restart : {true, false}) {
    FenceProblem p;
    CvodeOptions o = tight();
    o.max_num_steps = 300;
    o.restart_refused_iterates = restart;
    CvodeIntegrator cv(p, 0.0, VectorXd::Constant(1, 0.1), VectorXd::Zero(1), o);
    EXPECT_THROW(cv.advance_to(1.0), SimulationError);  // cannot get past the fence
    EXPECT_EQ(p.accepted_beyond_fence, 0);
    EXPECT_NEAR(cv.t(), std::sqrt(2 * 0.1 / 9.81), 1e-3);
    long halfway = 0;
    for (const FenceProblem::Refusal& r : p.refusals) {
      if (r.evaluations_before >= p.evaluations.size()) continue;
      const double f = r.x_accepted / (r.x_accepted - r.x);
      const double start = r.x_accepted + 0.5 * f * (r.x - r.x_accepted);
      if (std::abs(p.evaluations[r.evaluations_before] - start) <= 1e-12 * std::abs(start))
        ++halfway;
    }
    const IntegratorStats s = cv.stats();
    std::printf("[ fence, restart %d ] steps %ld, refusals %ld, restarts %ld (%ld halfway)\n",
                restart, s.steps, p.refused, s.newton_restarts, halfway);
    if (restart) {
      EXPECT_GT(s.newton_restarts, 0);
      EXPECT_EQ(halfway, s.newton_restarts);
    } else {
      EXPECT_EQ(s.newton_restarts, 0);
      EXPECT_EQ(halfway, 0);
    }
  }
}

TEST(CvodeIntegrator, PredictorRestartFractionOutsideItsRangeIsRefused) {
  BouncingBall p;
  for (double bad : {-0.1, 1.0, std::nan("")}) {
    CvodeOptions o;
    o.predictor_restart_fraction = bad;
    try {
      CvodeIntegrator cv(p, 0.0, VectorXd::Ones(1), VectorXd::Zero(1), o);
      ADD_FAILURE() << "accepted predictor_restart_fraction " << bad;
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("options.predictor_restart_fraction"),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("[0, 1)"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace fabricdrape
