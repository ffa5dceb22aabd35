// SelfContactWork against SelfContactBarrier's own value, gradient and Hessian, bit for
// bit, with one thread and with two (each taking chunks from the counter, the results read
// from inside a task while the other may still be evaluating), on two sheets with tens of
// thousands of candidates; and an inadmissible state (value +inf, the same error as
// add_gradient).
#include "fabricdrape/contact/self_contact_work.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/task_pair.hpp"
#include "support/crumpled_sheets.hpp"

using namespace fabricdrape;

namespace {

struct Case {
  test::Crumpled c;
  SelfContactCandidates cand;
};

// Two sheets (3.1 and 3.0 mm node spacing) one above the other, the upper one
// rotated and its heights jittered: thousands of candidates, hundreds of active pairs.
Case crumpled_case(double separation_m) {
  const ClothMesh a = make_rectangle(0.09, 0.09, 30, 30), b = make_rectangle(0.07, 0.07, 24, 24);
  Case k{{test::two_sheets(a, b), {}, {}}, {}};
  k.c.x.resize(3 * k.c.mesh.num_nodes());
  test::place(a, 0, 0, 0, 0, k.c.x);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  const double ca = std::cos(0.3), sa = std::sin(0.3);
  for (int i = 0; i < b.num_nodes(); ++i) {
    const double u = b.pattern_uv_m()(i, 0), v = b.pattern_uv_m()(i, 1);
    k.c.x.segment<3>(3 * (a.num_nodes() + i)) = Eigen::Vector3d(
        0.004 + ca * u - sa * v, separation_m + 0.1e-3 * U(rng), 0.0045 + sa * u + ca * v);
  }
  k.c.mass = Eigen::VectorXd::Constant(k.c.mesh.num_nodes(), 1e-4);
  return k;
}

}  // namespace

TEST(SelfContactWork, ValueGradientAndHessianEqualOnePassWithOneThreadOrTwo) {
  const SelfContactParameters P;
  Case k = crumpled_case(P.thickness_m + 0.8e-3);
  const SelfContactBarrier B(k.c.mesh, k.c.mass);
  ASSERT_TRUE(B.admissible(k.c.x));
  B.candidates(k.c.x, k.cand);
  const size_t n = k.cand.point_triangle.size() + k.cand.edge_edge.size();
  std::vector<SelfContactPair> active;
  B.active_pairs(k.c.x, active);
  std::printf("[ measured ] %zu candidates (%zu chunks), %zu active pairs\n", n,
              (n + kSelfContactChunkPairs - 1) / kSelfContactChunkPairs, active.size());
  ASSERT_GT(n, 4 * kSelfContactChunkPairs);  // several chunks
  ASSERT_GT(active.size(), 100u);
  const double E = B.value(k.c.x, k.cand);
  Eigen::VectorXd g = Eigen::VectorXd::Constant(k.c.x.size(), 0.25);  // added to, not set
  Eigen::VectorXd g_ref = g;
  B.add_gradient(k.c.x, k.cand, g_ref);
  TaskPair two(2);
  for (int threads = 1; threads <= 2; ++threads) {
    SCOPED_TRACE(threads);
    SelfContactWork v(B, k.c.x, k.cand, SelfContactWork::What::value);
    SelfContactWork d(B, k.c.x, k.cand, SelfContactWork::What::gradient);
    if (threads == 1) {
      v.work();
      d.work();
    } else {
      two.run([&] { v.work(); d.work(); }, [&] { d.work(); v.work(); });
    }
    EXPECT_EQ(v.value(), E);
    Eigen::VectorXd gw = g;
    d.add_gradient(gw);
    EXPECT_TRUE((gw.array() == g_ref.array()).all());
  }
  // The Hessian's triplets, PSD-projected, in the same order; factor -1 as K = -H.
  Triplets h_ref;
  B.add_hessian(k.c.x, k.cand, h_ref, true);
  for (int threads = 1; threads <= 2; ++threads) {
    SCOPED_TRACE(threads);
    SelfContactWork h(B, k.c.x, k.cand, SelfContactWork::What::hessian, true);
    Triplets got = {Eigen::Triplet<double>(0, 0, 7.0)};  // appended to, not replaced
    if (threads == 1)
      h.append_hessian(got, -1.0);
    else  // the caller reads the result inside its task, while the helper may still work
      two.run([&] { h.append_hessian(got, -1.0); }, [&] { h.work(); });
    ASSERT_EQ(got.size(), h_ref.size() + 1);
    for (size_t i = 0; i < h_ref.size(); ++i) {
      ASSERT_EQ(got[i + 1].row(), h_ref[i].row());
      ASSERT_EQ(got[i + 1].col(), h_ref[i].col());
      ASSERT_EQ(got[i + 1].value(), -h_ref[i].value());
    }
  }
}

TEST(SelfContactWork, InadmissibleStateGivesInfinityAndTheFirstPairsError) {
  const SelfContactParameters P;
  Case k = crumpled_case(P.thickness_m + 0.8e-3);
  const SelfContactBarrier B(k.c.mesh, k.c.mass);
  B.candidates(k.c.x, k.cand);
  // The upper layer pushed into the lower one: many pairs with gap <= 0.
  Eigen::VectorXd y = k.c.x;
  for (int i = 900; i < k.c.mesh.num_nodes(); ++i) y[3 * i + 1] -= 0.8e-3 + 0.5 * P.thickness_m;
  EXPECT_EQ(B.value(y, k.cand), std::numeric_limits<double>::infinity());
  std::string serial;
  try {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(y.size());
    B.add_gradient(y, k.cand, g);
    FAIL() << "an inadmissible state was evaluated";
  } catch (const SimulationError& e) {
    serial = e.what();
  }
  TaskPair two(2);
  SelfContactWork v(B, y, k.cand, SelfContactWork::What::value);
  SelfContactWork d(B, y, k.cand, SelfContactWork::What::gradient);
  two.run([&] { v.work(); d.work(); }, [&] { d.work(); v.work(); });
  EXPECT_EQ(v.value(), std::numeric_limits<double>::infinity());
  Eigen::VectorXd g = Eigen::VectorXd::Zero(y.size());
  try {
    d.add_gradient(g);
    FAIL() << "an inadmissible state was evaluated";
  } catch (const SimulationError& e) {
    EXPECT_EQ(std::string(e.what()), serial);  // the first pair in candidate order
  }
  EXPECT_TRUE((g.array() == 0.0).all());  // nothing added
  // Non-finite positions: +inf, as the barrier's value().
  y = k.c.x;
  y[5] = std::numeric_limits<double>::quiet_NaN();
  SelfContactWork nan(B, y, k.cand, SelfContactWork::What::value);
  nan.work();
  EXPECT_EQ(nan.value(), std::numeric_limits<double>::infinity());
}
