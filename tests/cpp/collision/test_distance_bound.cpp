// The cheap distance bounds never exceed the exact distance (primitive_distance.hpp), are
// useful for pairs far apart, stop at the first bound above `enough`, and give -infinity
// for non-finite input.
#include "fabricdrape/collision/distance_bound.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "fabricdrape/collision/primitive_distance.hpp"

using namespace fabricdrape;
using Eigen::Vector3d;

TEST(DistanceBound, NeverAboveTheExactDistanceAndTightForFarPairs) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> U(-1, 1);
  const double inf = std::numeric_limits<double>::infinity();
  int far_found = 0;
  for (int k = 0; k < 4000; ++k) {
    const double spread = k % 2 ? 0.02 : 0.002;  // primitive size, m
    const Vector3d off = 0.03 * Vector3d(U(rng), U(rng), U(rng));
    Vector3d v[4];
    for (int i = 0; i < 4; ++i) v[i] = (i == 0 ? off : Vector3d::Zero()) + spread * Vector3d(U(rng), U(rng), U(rng));
    const double d_pt = std::sqrt(point_triangle_distance2(v[0], v[1], v[2], v[3]));
    const double b_pt = point_triangle_distance_bound(v[0], v[1], v[2], v[3], inf);
    EXPECT_LE(b_pt, d_pt * (1 + 1e-12) + 1e-15) << k;
    const Vector3d e[4] = {v[0], v[0] + spread * Vector3d(U(rng), U(rng), U(rng)), v[2], v[3]};
    const double d_ee = std::sqrt(edge_edge_distance2(e[0], e[1], e[2], e[3]));
    const double b_ee = edge_edge_distance_bound(e[0], e[1], e[2], e[3], inf);
    EXPECT_LE(b_ee, d_ee * (1 + 1e-12) + 1e-15) << k;
    if (d_pt > 4 * spread) {  // far apart: the bound is within the primitives' size
      EXPECT_GT(b_pt, d_pt - 2 * std::sqrt(3.0) * spread) << k;
      ++far_found;
    }
    // With a threshold below the full bound the first test above it is returned.
    const double half = 0.5 * b_pt;
    if (half > 0) EXPECT_GT(point_triangle_distance_bound(v[0], v[1], v[2], v[3], half), half);
  }
  EXPECT_GT(far_found, 500);
}

TEST(DistanceBound, PlaneBoundsAPointOverATriangleAndDegenerateInputIsSafe) {
  // A point 3 mm above the middle of a 2 cm triangle: the boxes overlap in x and z and the
  // spheres overlap, so only the plane gives the 3 mm.
  const Vector3d a(0, 0, 0), b(0.02, 0, 0), c(0, 0, 0.02), p(0.005, 0.003, 0.005);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NEAR(point_triangle_distance_bound(p, a, b, c, inf), 0.003, 1e-15);
  // A degenerate triangle (collinear corners) has no plane bound; the result stays a bound.
  const Vector3d c2(0.01, 0, 0);
  EXPECT_LE(point_triangle_distance_bound(p, a, b, c2, inf),
            std::sqrt(point_triangle_distance2(p, a, b, c2)));
  const Vector3d nan(std::nan(""), 0, 0), big(inf, 0, 0);
  EXPECT_EQ(point_triangle_distance_bound(nan, a, b, c, 0.0), -inf);
  EXPECT_EQ(point_triangle_distance_bound(big, a, b, c, 0.0), -inf);
  EXPECT_EQ(edge_edge_distance_bound(a, big, b, c, 0.0), -inf);
}
