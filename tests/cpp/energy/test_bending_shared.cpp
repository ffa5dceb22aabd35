// BendingEnergy::Shared against BendingEnergy::value() and add_gradient(), bit for bit, with
// one thread and with two taking chunks of hinges, and its errors (a collapsed hinge: the
// message of the first bad hinge, as the serial pass throws it).
#include "fabricdrape/energy/bending_shared.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/fabric/fabric.hpp"
#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

// A 40 x 40-node sheet (4,485 interior hinges: 18 chunks) on random smooth waves.
Eigen::VectorXd wavy(const ClothMesh& mesh, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 6.28);
  const double a = U(rng), b = U(rng);
  Eigen::VectorXd x(3 * mesh.num_nodes());
  for (int i = 0; i < mesh.num_nodes(); ++i) {
    const double u = mesh.pattern_uv_m()(i, 0), v = mesh.pattern_uv_m()(i, 1);
    x.segment<3>(3 * i) << u, 0.02 * std::sin(20 * u + a) * std::cos(15 * v + b), v;
  }
  return x;
}

}  // namespace

TEST(BendingShared, ValueAndGradientEqualTheSerialPassWithOneThreadOrTwo) {
  const ClothMesh mesh = make_rectangle(0.5, 0.5, 40, 40, 0.3);
  const BendingEnergy E(mesh, {Fabric(test::seed_cotton1_reciprocal()).C_bending()});
  const Eigen::VectorXd x = wavy(mesh, 3);
  const double value = E.value(x);
  Eigen::VectorXd g_ref = Eigen::VectorXd::Constant(x.size(), 0.5);  // added to, not set
  const Eigen::VectorXd g0 = g_ref;
  E.add_gradient(x, g_ref);
  ASSERT_GT(value, 0.0);
  TaskPair two(2);
  for (int threads = 1; threads <= 2; ++threads) {
    SCOPED_TRACE(threads);
    BendingEnergy::Shared v(E, x, false), d(E, x, true);
    double got = 0.0;
    Eigen::VectorXd g = g0;
    if (threads == 1) {
      got = v.finish_value();
      d.finish_gradient(g);
    } else {
      // The helper finishes, the caller only helps: the helper waits for the caller's chunks.
      two.run([&] { v.work(); d.work(); }, [&] { got = v.finish_value(); d.finish_gradient(g); });
    }
    EXPECT_EQ(got, value);
    EXPECT_TRUE((g.array() == g_ref.array()).all());
  }
}

TEST(BendingShared, ACollapsedHingeThrowsTheSerialPassesError) {
  const ClothMesh mesh = make_rectangle(0.5, 0.5, 40, 40);
  const BendingEnergy E(mesh, {Fabric(test::seed_cotton1_reciprocal()).C_bending()});
  Eigen::VectorXd x = wavy(mesh, 4);
  // Two far-apart nodes collapsed onto neighbours: bad hinges in two different chunks.
  x.segment<3>(3 * 1500) = x.segment<3>(3 * 1501);
  x.segment<3>(3 * 200) = x.segment<3>(3 * 201);
  std::string serial;
  try {
    (void)E.value(x);
    FAIL() << "a collapsed hinge was evaluated";
  } catch (const SimulationError& e) {
    serial = e.what();
  }
  TaskPair two(2);
  BendingEnergy::Shared v(E, x, false);
  std::string shared;
  two.run([&] { v.work(); }, [&] {
    try {
      (void)v.finish_value();
    } catch (const SimulationError& e) {
      shared = e.what();
    }
  });
  EXPECT_EQ(shared, serial);
  EXPECT_THROW(BendingEnergy::Shared(E, Eigen::VectorXd::Zero(5), true), InvalidInput);
}
