// Tests of the keyframed joint motion: interpolation values at the keyframes and between
// them (smoothstep, recomputed here), C1 continuity (finite differences of q against q'
// and of q' against q'', and q' -> 0 on both sides of every keyframe), and validation.
#include "fabricdrape/sim/joint_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace fabricdrape;

namespace {

std::vector<JointKeyframe> table3() {
  return {{0.1, Eigen::Vector3d(0.0, 0.0, 0.0)},
          {0.5, Eigen::Vector3d(0.3, -0.2, 0.9)},
          {1.2, Eigen::Vector3d(0.1, 0.4, 1.2)}};
}

}  // namespace

TEST(JointMotion, KeyframesAreHitAndSmoothstepInBetween) {
  const JointMotionTable m(table3());
  for (const JointKeyframe& k : table3())
    EXPECT_LT((m.angles_rad(k.t_s) - k.angles_rad).norm(), 1e-15) << k.t_s;
  EXPECT_LT((m.angles_rad(-3.0) - table3()[0].angles_rad).norm(), 1e-15);  // held before
  EXPECT_LT((m.angles_rad(9.0) - table3()[2].angles_rad).norm(), 1e-15);   // held after
  // t = 0.2 on [0.1, 0.5]: tau = 0.25, S = 3/16 - 2/64 = 0.15625.
  const Eigen::Vector3d expected = 0.15625 * Eigen::Vector3d(0.3, -0.2, 0.9);
  EXPECT_LT((m.angles_rad(0.2) - expected).norm(), 1e-15);
  EXPECT_TRUE(m.moving());
  EXPECT_FALSE(JointMotionTable({{0.0, Eigen::Vector3d(1, 2, 3)}}).moving());
}

TEST(JointMotion, IsC1RatesMatchFiniteDifferences) {
  const JointMotionTable m(table3());
  const double h = 1e-6;
  double worst_q = 0, worst_qd = 0;
  for (double t = -0.05; t < 1.4; t += 0.0137) {
    const Eigen::Vector3d fd = (m.angles_rad(t + h) - m.angles_rad(t - h)) / (2 * h);
    worst_q = std::max(worst_q, (fd - m.rates_rad_s(t)).cwiseAbs().maxCoeff());
    const Eigen::Vector3d fdd = (m.rates_rad_s(t + h) - m.rates_rad_s(t - h)) / (2 * h);
    bool near_key = false;
    for (const JointKeyframe& k : table3()) near_key |= std::abs(t - k.t_s) < 2 * h;
    if (!near_key) worst_qd = std::max(worst_qd, (fdd - m.accelerations_rad_s2(t)).cwiseAbs().maxCoeff());
  }
  // Rates are up to ~3.4 rad/s, accelerations up to ~34 rad/s^2: absolute errors of 1e-6
  // are relative 1e-7 or better (central differences, O(h^2) truncation + rounding 1e-10).
  EXPECT_LT(worst_q, 1e-6);
  EXPECT_LT(worst_qd, 1e-5);
  // Continuity of q' across each keyframe: both one-sided rates -> 0 (the joint stops).
  for (const JointKeyframe& k : table3()) {
    EXPECT_LT(m.rates_rad_s(k.t_s - 1e-9).norm(), 1e-6) << k.t_s;
    EXPECT_LT(m.rates_rad_s(k.t_s + 1e-9).norm(), 1e-6) << k.t_s;
    EXPECT_EQ(m.rates_rad_s(k.t_s).norm(), 0.0);
  }
}

TEST(JointMotion, BadTablesAreRefusedWithEveryViolation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  try {
    JointMotionTable({{0.0, Eigen::Vector3d::Zero()},
                      {0.5, Eigen::Vector3d(0, nan, 0)},
                      {0.5, Eigen::Vector3d::Zero()},
                      {0.2, Eigen::Vector3d::Zero()}},
                     "joint elbow");
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_EQ(e.violations().size(), 3u) << w;
    EXPECT_NE(w.find("joint elbow"), std::string::npos) << w;
    EXPECT_NE(w.find("keyframes[1].angles_rad[1]"), std::string::npos) << w;
    EXPECT_NE(w.find("keyframes[2].t_s"), std::string::npos) << w;
    EXPECT_NE(w.find("keyframes[3].t_s"), std::string::npos) << w;
    EXPECT_NE(w.find("increase strictly"), std::string::npos) << w;
  }
  EXPECT_THROW(JointMotionTable({}), InvalidInput);
}
