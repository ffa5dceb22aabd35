// Prescribed motion of an obstacle at constant velocity: a Simbody Motion::Custom for a
// Translation mobilizer with q(t) = q0 + v t (position level, so the pose follows time
// exactly however the State is driven; System::prescribe() sets it).
#pragma once

#include <Simbody.h>

#include <Eigen/Core>

namespace fabricdrape {

class LinearMotion : public SimTK::Motion::Custom::Implementation {
 public:
  /// `q0_m`: translation at t = 0 (m); `velocity_m_s`: constant velocity (m/s).
  LinearMotion(const Eigen::Vector3d& q0_m, const Eigen::Vector3d& velocity_m_s);
  Implementation* clone() const override { return new LinearMotion(*this); }
  SimTK::Motion::Level getLevel(const SimTK::State&) const override {
    return SimTK::Motion::Position;
  }
  void calcPrescribedPosition(const SimTK::State& s, int nq, SimTK::Real* q) const override;
  void calcPrescribedPositionDot(const SimTK::State& s, int nq, SimTK::Real* qdot) const override;
  void calcPrescribedPositionDotDot(const SimTK::State& s, int nq,
                                    SimTK::Real* qdotdot) const override;

 private:
  Eigen::Vector3d q0_, v_;
};

}  // namespace fabricdrape
