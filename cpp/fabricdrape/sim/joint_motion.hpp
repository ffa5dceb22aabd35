// Prescribed motion of a 3-angle joint: a keyframe table of angles over time, blended with a
// smoothstep between keyframes, and the Simbody Motion::Custom that imposes it on a Gimbal
// mobilizer at position level (like LinearMotion: the pose follows time exactly however the
// State is driven; System::prescribe() sets q, and u = qdot for a Gimbal).
//
// Interpolation. Keyframes (t_k, q_k), t_0 < t_1 < ... (s, angles in rad). On [t_k, t_k+1],
// with h = t_k+1 - t_k and tau = (t - t_k)/h:
//   q(t)   = q_k + (q_k+1 - q_k) S(tau),        S(tau)   = 3 tau^2 - 2 tau^3,
//   q'(t)  = (q_k+1 - q_k) S'(tau) / h,        S'(tau)  = 6 tau (1 - tau),
//   q''(t) = (q_k+1 - q_k) S''(tau) / h^2,     S''(tau) = 6 - 12 tau,
// (the cubic Hermite "smoothstep": Hermite basis h01 with zero end tangents; e.g. Foley, van
// Dam et al., "Computer Graphics: Principles and Practice", 2nd ed., sec. 11.2.1).
// Before t_0 the angles are q_0, after the last keyframe the last q: constant. So q is C1
// everywhere (q' = 0 at every keyframe, the joint stops there: a keyframe is a held pose),
// and q'' is piecewise linear with jumps at the keyframes. C1 matters for CVODE: a jump in
// the obstacle's velocity is a jump in the cloth's contact forces (friction, damping) that
// the error test would resolve with tiny steps; a jump in acceleration is mild.
// One keyframe = a constant pose.
#pragma once

#include <Simbody.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

/// One keyframe of a joint: the three Gimbal angles (rad) reached at time t_s (s).
struct JointKeyframe {
  double t_s = 0.0;                                         ///< s, finite
  Eigen::Vector3d angles_rad = Eigen::Vector3d::Zero();     ///< rad, finite
};

/// Checks a keyframe table: non-empty, times finite and strictly increasing, angles finite.
/// Fields are named `prefix` + "[k].t_s" / "[k].angles_rad". Empty when valid.
std::vector<Violation> check_keyframes(const std::vector<JointKeyframe>& keys,
                                       const std::string& prefix = "motion");

/// A validated keyframe table with smoothstep blending (see the file comment). Immutable.
class JointMotionTable {
 public:
  /// Throws InvalidInput (all violations at once) for an empty table, non-finite or
  /// non-increasing times, non-finite angles. `context` names the joint in messages.
  explicit JointMotionTable(std::vector<JointKeyframe> keys, const std::string& context = "motion");
  /// q(t), rad (3).
  Eigen::Vector3d angles_rad(double t_s) const;
  /// q'(t), rad/s (3).
  Eigen::Vector3d rates_rad_s(double t_s) const;
  /// q''(t), rad/s^2 (3); at a keyframe the value of the segment that starts there.
  Eigen::Vector3d accelerations_rad_s2(double t_s) const;
  const std::vector<JointKeyframe>& keyframes() const { return keys_; }
  /// True if the angles change at all (some keyframe differs from the first).
  bool moving() const;

 private:
  // Segment k with t in [t_k, t_k+1) and tau in [0, 1); k = -1 before, k = n-1 after.
  int locate(double t_s, double& tau) const;
  std::vector<JointKeyframe> keys_;
};

/// Motion::Custom implementation imposing a JointMotionTable on a Gimbal mobilizer
/// (nq = nu = 3, u = qdot), position level.
class KeyframedJointMotion : public SimTK::Motion::Custom::Implementation {
 public:
  explicit KeyframedJointMotion(JointMotionTable table) : table_(std::move(table)) {}
  Implementation* clone() const override { return new KeyframedJointMotion(*this); }
  SimTK::Motion::Level getLevel(const SimTK::State&) const override {
    return SimTK::Motion::Position;
  }
  void calcPrescribedPosition(const SimTK::State& s, int nq, SimTK::Real* q) const override;
  void calcPrescribedPositionDot(const SimTK::State& s, int nq, SimTK::Real* qdot) const override;
  void calcPrescribedPositionDotDot(const SimTK::State& s, int nq,
                                    SimTK::Real* qdotdot) const override;
  const JointMotionTable& table() const { return table_; }

 private:
  JointMotionTable table_;
};

}  // namespace fabricdrape
