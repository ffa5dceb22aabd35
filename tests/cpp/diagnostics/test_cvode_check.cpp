#include "fabricdrape/diagnostics/cvode_check.hpp"

#include <gtest/gtest.h>

#include <cmath>

TEST(CvodeCheck, OscillatorMatchesClosedForm) {
  const auto r = fabricdrape::check_cvode_oscillator(3.0, 4.0, 1e-9);
  EXPECT_LT(r.max_abs_error_m, 1e-6);  // tolerance-controlled; rtol 1e-9 over ~2 periods
  EXPECT_NEAR(r.x_m, std::cos(12.0), 1e-6);
  EXPECT_GT(r.stats.steps, 10);
  EXPECT_GT(r.stats.factorizations, 0);
}
