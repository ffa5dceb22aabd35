// The IPC barrier of a primitive pair written as a function of its SQUARED distance, the
// quantity primitive_distance.hpp differentiates. Shared by the self-contact barrier and the
// body-vertex contact barrier (moved out of self_contact.cpp, where it was a local lambda).
#pragma once

#include <cmath>

#include "fabricdrape/contact/contact_barrier.hpp"

namespace fabricdrape {

/// B(d2) = b(sqrt(d2) - thickness) and its derivatives with respect to d2, for the IPC log
/// barrier b of contact_barrier.hpp (Li et al. 2020, eq. 6). Chain rule with d = sqrt(d2),
/// g = d - thickness:  B' = b'(g) / (2d),  B'' = b''(g) / (4 d^2) - b'(g) / (4 d^3).
struct Distance2Barrier {
  double value_m2 = 0.0;  ///< B = b(g), m^2
  double d1 = 0.0;        ///< dB/d(d2), dimensionless
  double d2_1_m2 = 0.0;   ///< d^2B/d(d2)^2, 1/m^2
};

/// B(d2) and its derivatives for squared distance `d2_m2` (m^2, > thickness^2 so g > 0),
/// barrier support `dhat_m` and contact offset `thickness_m`. Zero for g >= dhat.
inline Distance2Barrier ipc_barrier_of_distance2(double d2_m2, double thickness_m,
                                                 double dhat_m) {
  const double d = std::sqrt(d2_m2), g = d - thickness_m;
  const double b1 = ipc_barrier_d1(g, dhat_m), b2 = ipc_barrier_d2(g, dhat_m);
  return {ipc_barrier(g, dhat_m), b1 / (2.0 * d), b2 / (4.0 * d2_m2) - b1 / (4.0 * d2_m2 * d)};
}

}  // namespace fabricdrape
