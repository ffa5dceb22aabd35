#include "fabricdrape/common/fast_atan2.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using fabricdrape::fast_atan2;

namespace {

// Distance of a from the reference r in units of r's last place.
double ulps(double a, double r) {
  if (a == r) return 0.0;
  const double r_abs = std::fabs(r);
  const double ulp = std::nextafter(r_abs, std::numeric_limits<double>::infinity()) - r_abs;
  return std::fabs(a - r) / ulp;
}

}  // namespace

TEST(FastAtan2, WithinTwoUlpOfLibmOverTwelveDecadesAndEveryQuadrant) {
  std::mt19937_64 gen(20261222);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 2000000; ++i) {
    const double y = u(gen) * std::pow(10.0, 6.0 * u(gen));
    const double x = u(gen) * std::pow(10.0, 6.0 * u(gen));
    worst = std::max(worst, ulps(fast_atan2(y, x), std::atan2(y, x)));
  }
  EXPECT_LE(worst, 2.0);
}

TEST(FastAtan2, SmallHingeAnglesAndTheReductionBoundaries) {
  // Hinges are nearly flat (|y| << x > 0) and the branches meet at z = 0.66 and z = 1.
  double worst = 0.0;
  for (double z : {0.0, 1e-300, 1e-12, 1e-6, 0.1, 0.4142135623730951, 0.66, 0.6600000000000001,
                   0.9999999999999999, 1.0, 1.0000000000000002, 1.5, 1e6})
    for (double sx : {1.0, -1.0})
      for (double sy : {1.0, -1.0})
        for (double scale : {1e-9, 1.0, 1e9}) {
          const double x = sx * scale, y = sy * z * scale;
          worst = std::max(worst, ulps(fast_atan2(y, x), std::atan2(y, x)));
          worst = std::max(worst, ulps(fast_atan2(x, y), std::atan2(x, y)));
        }
  EXPECT_LE(worst, 2.0);
}

TEST(FastAtan2, SignsBranchCutAndNonFiniteArgumentsAsLibm) {
  EXPECT_EQ(fast_atan2(0.0, 1.0), 0.0);
  EXPECT_TRUE(std::signbit(fast_atan2(-0.0, 1.0)));
  EXPECT_NEAR(fast_atan2(0.0, -1.0), M_PI, 1e-15);
  EXPECT_NEAR(fast_atan2(-0.0, -1.0), -M_PI, 1e-15);
  EXPECT_NEAR(fast_atan2(1.0, 0.0), M_PI / 2, 1e-15);
  EXPECT_NEAR(fast_atan2(-1.0, -0.0), -M_PI / 2, 1e-15);
  EXPECT_NEAR(fast_atan2(1.0, -1.0), 3 * M_PI / 4, 1e-15);
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fast_atan2(0.0, 0.0), std::atan2(0.0, 0.0));
  EXPECT_EQ(fast_atan2(-0.0, -0.0), std::atan2(-0.0, -0.0));
  EXPECT_EQ(fast_atan2(inf, inf), std::atan2(inf, inf));
  EXPECT_EQ(fast_atan2(1.0, -inf), std::atan2(1.0, -inf));
  EXPECT_TRUE(std::isnan(fast_atan2(nan, 1.0)));
  EXPECT_TRUE(std::isnan(fast_atan2(1.0, nan)));
}
