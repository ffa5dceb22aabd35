#include "fabricdrape/diagnostics/simbody_check.hpp"

#include <Simbody.h>

#include <cmath>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

PendulumCheck check_simbody_pendulum(double length_m, double angle_rad, double mass_kg) {
  ViolationList v("Simbody pendulum check");
  v.require_positive("length_m", length_m, "m");
  v.require_positive("mass_kg", mass_kg, "kg");
  v.require_finite("angle_rad", angle_rad, "rad");
  v.throw_if_any();

  constexpr double g = 9.80665;
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  SimTK::GeneralForceSubsystem forces(system);
  SimTK::Force::Gravity gravity(forces, matter, SimTK::Vec3(0, -g, 0));
  const SimTK::Vec3 com(0, -length_m, 0);
  SimTK::Body::Rigid body(SimTK::MassProperties(mass_kg, com,
                                                SimTK::Inertia::pointMassAt(com, mass_kg)));
  SimTK::MobilizedBody::Pin pendulum(matter.Ground(), SimTK::Transform(), body,
                                     SimTK::Transform());
  SimTK::State state = system.realizeTopology();
  pendulum.setOneQ(state, 0, angle_rad);
  system.realize(state, SimTK::Stage::Acceleration);
  PendulumCheck out;
  out.angular_acceleration_rad_s2 = pendulum.getOneUDot(state, 0);
  out.expected_rad_s2 = -g / length_m * std::sin(angle_rad);
  int major = 0, minor = 0, build = 0;
  SimTK_version_simbody(&major, &minor, &build);
  out.simbody_version = std::to_string(major) + "." + std::to_string(minor);
  return out;
}

}  // namespace fabricdrape
