#include "fabricdrape/collision/point_triangle.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

using namespace fabricdrape;

// Optimality check independent of the Voronoi-region logic: the returned point is in the
// triangle (barycentrics >= 0, sum 1) and no point of a dense barycentric grid is closer.
TEST(PointTriangle, ClosestPointIsOptimalOnRandomTriangles) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng)),
        c(U(rng), U(rng), U(rng)), p = 2 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const PointTriangleClosest r = closest_point_on_triangle(p, a, b, c);
    EXPECT_GE(r.barycentric.minCoeff(), 0.0);
    EXPECT_NEAR(r.barycentric.sum(), 1.0, 1e-15);
    EXPECT_LE((r.barycentric[0] * a + r.barycentric[1] * b + r.barycentric[2] * c - r.point).norm(),
              1e-14);
    const double d = (p - r.point).norm();
    const int n = 60;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d q = a + (double(i) / n) * (b - a) + (double(j) / n) * (c - a);
        ASSERT_LE(d, (p - q).norm() + 1e-14);
      }
    // Feature and barycentrics agree.
    const int zeros = (r.barycentric.array() == 0.0).count();
    EXPECT_EQ(static_cast<int>(r.feature), zeros);
  }
}

TEST(PointTriangle, DegenerateTrianglesGiveFiniteAnswers) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(2, 0, 0), p(0.5, 1, 0);
  const PointTriangleClosest r = closest_point_on_triangle(p, a, b, c);  // collinear
  EXPECT_TRUE(r.point.allFinite());
  EXPECT_NEAR((p - r.point).norm(), 1.0, 1e-15);
  const PointTriangleClosest s = closest_point_on_triangle(p, a, a, a);  // a point
  EXPECT_LE((s.point - a).norm(), 0.0);
  EXPECT_EQ(s.feature, MeshFeature::kVertex);
}
