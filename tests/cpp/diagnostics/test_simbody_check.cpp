#include "fabricdrape/diagnostics/simbody_check.hpp"

#include <gtest/gtest.h>

#include "fabricdrape/common/error.hpp"

TEST(SimbodyCheck, PendulumMatchesClosedForm) {
  for (double a : {0.0, 0.3, 1.2, -2.5}) {
    const auto r = fabricdrape::check_simbody_pendulum(0.7, a, 2.0);
    EXPECT_NEAR(r.angular_acceleration_rad_s2, r.expected_rad_s2, 1e-12) << a;
  }
  EXPECT_THROW(fabricdrape::check_simbody_pendulum(-1.0, 0.1), fabricdrape::InvalidInput);
}
