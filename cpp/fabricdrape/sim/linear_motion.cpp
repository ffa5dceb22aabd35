#include "fabricdrape/sim/linear_motion.hpp"

namespace fabricdrape {

LinearMotion::LinearMotion(const Eigen::Vector3d& q0, const Eigen::Vector3d& v) : q0_(q0), v_(v) {}

void LinearMotion::calcPrescribedPosition(const SimTK::State& s, int nq, SimTK::Real* q) const {
  for (int i = 0; i < nq && i < 3; ++i) q[i] = q0_(i) + v_(i) * s.getTime();
}

void LinearMotion::calcPrescribedPositionDot(const SimTK::State&, int nq, SimTK::Real* qdot) const {
  for (int i = 0; i < nq && i < 3; ++i) qdot[i] = v_(i);
}

void LinearMotion::calcPrescribedPositionDotDot(const SimTK::State&, int nq,
                                                SimTK::Real* qdotdot) const {
  for (int i = 0; i < nq && i < 3; ++i) qdotdot[i] = 0.0;
}

}  // namespace fabricdrape
