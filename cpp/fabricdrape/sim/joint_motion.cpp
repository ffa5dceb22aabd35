#include "fabricdrape/sim/joint_motion.hpp"

#include <cmath>

namespace fabricdrape {

std::vector<Violation> check_keyframes(const std::vector<JointKeyframe>& keys,
                                       const std::string& prefix) {
  ViolationList vl(prefix);
  if (keys.empty()) vl.add(prefix, "0 keyframes", "must have at least one keyframe (t_s, angles_rad)");
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string f = prefix + "[" + std::to_string(k) + "]";
    vl.require_finite(f + ".t_s", keys[k].t_s, "s");
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(keys[k].angles_rad(i)))
        vl.add(f + ".angles_rad[" + std::to_string(i) + "]", format_number(keys[k].angles_rad(i)) + " rad",
               "must be a finite number");
    if (k > 0 && std::isfinite(keys[k].t_s) && std::isfinite(keys[k - 1].t_s) &&
        !(keys[k].t_s > keys[k - 1].t_s))
      vl.add(f + ".t_s", format_number(keys[k].t_s) + " s",
             "times must increase strictly (previous keyframe at " + format_number(keys[k - 1].t_s) + " s)");
  }
  return vl.violations();
}

JointMotionTable::JointMotionTable(std::vector<JointKeyframe> keys, const std::string& context)
    : keys_(std::move(keys)) {
  const std::vector<Violation> v = check_keyframes(keys_, "keyframes");
  if (!v.empty()) throw InvalidInput(context, v);
}

int JointMotionTable::locate(double t, double& tau) const {
  const int n = static_cast<int>(keys_.size());
  tau = 0.0;
  if (t < keys_.front().t_s) return -1;
  if (t >= keys_.back().t_s) return n - 1;
  int lo = 0, hi = n - 1;  // keys_[lo].t <= t < keys_[hi].t
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (keys_[mid].t_s <= t ? lo : hi) = mid;
  }
  tau = (t - keys_[lo].t_s) / (keys_[lo + 1].t_s - keys_[lo].t_s);
  return lo;
}

Eigen::Vector3d JointMotionTable::angles_rad(double t) const {
  double tau;
  const int k = locate(t, tau);
  if (k < 0) return keys_.front().angles_rad;
  if (k == static_cast<int>(keys_.size()) - 1) return keys_.back().angles_rad;
  const double S = tau * tau * (3.0 - 2.0 * tau);
  return keys_[k].angles_rad + (keys_[k + 1].angles_rad - keys_[k].angles_rad) * S;
}

Eigen::Vector3d JointMotionTable::rates_rad_s(double t) const {
  double tau;
  const int k = locate(t, tau);
  if (k < 0 || k == static_cast<int>(keys_.size()) - 1) return Eigen::Vector3d::Zero();
  const double h = keys_[k + 1].t_s - keys_[k].t_s;
  return (keys_[k + 1].angles_rad - keys_[k].angles_rad) * (6.0 * tau * (1.0 - tau) / h);
}

Eigen::Vector3d JointMotionTable::accelerations_rad_s2(double t) const {
  double tau;
  const int k = locate(t, tau);
  if (k < 0 || k == static_cast<int>(keys_.size()) - 1) return Eigen::Vector3d::Zero();
  const double h = keys_[k + 1].t_s - keys_[k].t_s;
  return (keys_[k + 1].angles_rad - keys_[k].angles_rad) * ((6.0 - 12.0 * tau) / (h * h));
}

bool JointMotionTable::moving() const {
  for (const JointKeyframe& k : keys_)
    if (k.angles_rad != keys_.front().angles_rad) return true;
  return false;
}

void KeyframedJointMotion::calcPrescribedPosition(const SimTK::State& s, int nq,
                                                  SimTK::Real* q) const {
  const Eigen::Vector3d a = table_.angles_rad(s.getTime());
  for (int i = 0; i < nq && i < 3; ++i) q[i] = a(i);
}

void KeyframedJointMotion::calcPrescribedPositionDot(const SimTK::State& s, int nq,
                                                     SimTK::Real* qdot) const {
  const Eigen::Vector3d a = table_.rates_rad_s(s.getTime());
  for (int i = 0; i < nq && i < 3; ++i) qdot[i] = a(i);
}

void KeyframedJointMotion::calcPrescribedPositionDotDot(const SimTK::State& s, int nq,
                                                        SimTK::Real* qdotdot) const {
  const Eigen::Vector3d a = table_.accelerations_rad_s2(s.getTime());
  for (int i = 0; i < nq && i < 3; ++i) qdotdot[i] = a(i);
}

}  // namespace fabricdrape
