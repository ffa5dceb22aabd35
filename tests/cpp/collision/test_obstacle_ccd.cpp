// Obstacle CCD (collision/obstacle_ccd.hpp): a node that passes through a thin plate or a
// ball within one step is caught although both end states are outside; safe paths pass.
#include "fabricdrape/collision/obstacle_ccd.hpp"

#include <gtest/gtest.h>

#include <random>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

PosedObstacle plate() {  // a box 2 mm thick, 0.2 m wide, centred at the origin
  return PosedObstacle(Box{Eigen::Vector3d(0.1, 0.001, 0.1)}, Pose{});
}

Eigen::VectorXd node(double x, double y, double z) { return Eigen::Vector3d(x, y, z); }

TEST(ObstacleCcd, TunnelThroughThinPlateIsCaught) {
  // Both ends 5 mm off the plate's faces, on opposite sides: the end-state check passes.
  const std::vector<PosedObstacle> o{plate()};
  EXPECT_EQ(first_unsafe_obstacle_path(node(0, 0.006, 0), node(0, -0.006, 0), o, 5e-4), 0);
  // Same distance travelled beside the plate: safe.
  EXPECT_EQ(first_unsafe_obstacle_path(node(0.2, 0.006, 0), node(0.2, -0.006, 0), o, 5e-4), -1);
}

TEST(ObstacleCcd, GrazingPathAgainstSphereMatchesExactClosestApproach) {
  // A straight path past a ball of radius R at closest distance c from the centre enters
  // the offset band exactly when c - R <= offset. Random paths, exact answer from the line's closest point.
  const double R = 0.1, offset = 5e-4;
  const std::vector<PosedObstacle> o{PosedObstacle(Sphere{R}, Pose{})};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    a *= 0.3;
    b *= 0.3;
    if (a.norm() - R <= offset || b.norm() - R <= offset) continue;  // x0, x1 admissible
    const Eigen::Vector3d d = b - a;
    const double t = std::clamp(-a.dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double closest_gap = (a + t * d).norm() - R - offset;
    const int got = first_unsafe_obstacle_path(a, b, o, offset);
    // Never "safe" when the path enters (the guarantee) ...
    if (closest_gap <= 0) EXPECT_EQ(got, 0) << "path " << a.transpose() << " -> " << b.transpose();
    // ... and "safe" whenever the path clears the surface by 1 % of its length (grazing paths
    // closer than that may exhaust max_iterations = 64 and are then refused, by design).
    if (closest_gap > 1e-2 * d.norm()) {
      EXPECT_EQ(got, -1) << "path " << a.transpose() << " -> " << b.transpose()
                         << ", closest gap " << closest_gap;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST(ObstacleCcd, ReportsTheFirstUnsafeNode) {
  const std::vector<PosedObstacle> o{plate()};
  Eigen::VectorXd x0(9), x1(9);
  x0 << 0.5, 0.5, 0.5, 0.0, 0.006, 0.0, 0.01, 0.006, 0.0;
  x1 << 0.5, 0.4, 0.5, 0.0, -0.006, 0.0, 0.01, -0.006, 0.0;
  EXPECT_EQ(first_unsafe_obstacle_path(x0, x1, o, 5e-4), 1);
  EXPECT_EQ(first_unsafe_obstacle_path(x0, x0, o, 5e-4), -1);  // no motion
}

TEST(ObstacleCcd, BadInputNamesTheField) {
  const std::vector<PosedObstacle> o{plate()};
  Eigen::VectorXd x(3);
  x << 0, std::nan(""), 0;
  try {
    first_unsafe_obstacle_path(node(0, 1, 0), x, o, -1.0);
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("x1_m"), std::string::npos) << m;
    EXPECT_NE(m.find("offset_m"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace fabricdrape

namespace fabricdrape {
namespace {

TEST(ObstacleCcd, NodeCarriedByAMovingObstacleIsSafeInItsFrame) {
  // A node 1.5 mm above a plate that rises 5 mm during the step and ends 1.5 mm above it
  // again: safe in the plate's frame (it did not move relative to it), although its start
  // lies inside the plate's END pose.
  Pose up;
  up.p_WS = Eigen::Vector3d(0, 0.005, 0);
  const PosedObstacle start(Box{Eigen::Vector3d(0.1, 0.001, 0.1)}, Pose{});
  const PosedObstacle end(Box{Eigen::Vector3d(0.1, 0.001, 0.1)}, up);
  const Eigen::VectorXd x0 = Eigen::Vector3d(0, 0.0025, 0), x1 = Eigen::Vector3d(0, 0.0075, 0);
  EXPECT_EQ(first_unsafe_obstacle_path(x0, x1, {start}, {end}, 5e-4), -1);
  EXPECT_EQ(first_unsafe_obstacle_path(x0, x1, {end}, 5e-4), 0);  // end pose only: refused
  // A node that stays put while the plate rises through it is caught.
  EXPECT_EQ(first_unsafe_obstacle_path(x0, Eigen::Vector3d(0, 0.0025 - 0.01, 0).eval(),
                                       {start}, {end}, 5e-4), 0);
}

}  // namespace
}  // namespace fabricdrape

namespace fabricdrape {
namespace {

TEST(ObstacleCcd, HelperThreadFindsTheSameFirstUnsafeNode) {
  // 200 nodes on random paths near a sphere and a box: with the two halves of the nodes on
  // two threads the first unsafe node is the same as without, including steps where only
  // nodes of the second half are unsafe and steps where both halves have one.
  const std::vector<PosedObstacle> o{PosedObstacle(Sphere{0.1}, Pose{}), plate()};
  TaskPair lanes(2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int unsafe_in_second_half = 0, unsafe_in_both = 0, safe = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 200;
    Eigen::VectorXd x0(3 * n), x1(3 * n);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d a(u(rng), 0.15 + 0.1 * std::abs(u(rng)), u(rng));
      a.x() *= 0.3;
      a.z() *= 0.3;
      x0.segment<3>(3 * i) = a;
      const bool big = std::abs(u(rng)) < 0.04;  // about 8 nodes per step move far down
      x1.segment<3>(3 * i) = a + Eigen::Vector3d(0, -(big ? 0.3 : 0.02) * std::abs(u(rng)), 0);
    }
    const int serial = first_unsafe_obstacle_path(x0, x1, o, 5e-4);
    const int parallel = first_unsafe_obstacle_path(x0, x1, o, o, 5e-4, {}, &lanes);
    EXPECT_EQ(serial, parallel) << trial;
    if (serial < 0) {
      ++safe;
      continue;
    }
    const int second = first_unsafe_obstacle_path(x0.tail(3 * (n - n / 2)), x1.tail(3 * (n - n / 2)), o, 5e-4);
    if (serial >= n / 2) ++unsafe_in_second_half;
    if (serial < n / 2 && second >= 0) ++unsafe_in_both;
  }
  EXPECT_GT(unsafe_in_second_half, 5);
  EXPECT_GT(unsafe_in_both, 5);
  EXPECT_GT(safe, 5);
  std::printf("[ measured ] %d safe steps, %d unsafe only in the second half, %d in both\n", safe,
              unsafe_in_second_half, unsafe_in_both);
}

}  // namespace
}  // namespace fabricdrape
