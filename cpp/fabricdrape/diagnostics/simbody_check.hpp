// A self-check of the Simbody installation: a point-mass pendulum realized to
// Stage::Acceleration, whose angular acceleration has the closed form -g/L sin(theta).
// Used by `fabricdrape doctor` and the dependency smoke test; it exercises the same
// Simbody build (compiled with NDEBUG undefined, docs/stack.md) as the cloth subsystem.
#pragma once

#include <string>

namespace fabricdrape {

struct PendulumCheck {
  double angular_acceleration_rad_s2;  ///< from Simbody, rad/s^2
  double expected_rad_s2;              ///< -g/L sin(theta), rad/s^2
  std::string simbody_version;         ///< e.g. "3.7"
};

/// Builds a MultibodySystem with one pin-jointed point mass of `mass_kg` at `length_m`
/// below the pin, sets the angle to `angle_rad`, realizes to Acceleration and reports.
PendulumCheck check_simbody_pendulum(double length_m, double angle_rad, double mass_kg = 1.0);

}  // namespace fabricdrape
