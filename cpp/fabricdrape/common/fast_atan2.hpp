// atan2 without libm's call: the bending energy takes one per hinge in every force, energy
// and Jacobian evaluation (about 7,300 hinges on a 50 x 50 cloth), and glibc's atan2 was
// 5-6 % of Example 1's profile (perf, 2026-12-22).
//
// Method (Moshier, Cephes Math Library, atan.c): reduce to t in [0, 1] by symmetry
// (atan2(y, x) from atan(min/max) of |x|, |y|), then to |t| <= 0.66 with
// atan(z) = pi/4 + atan((z - 1)/(z + 1)) for z > 0.66, and evaluate
// atan(t) = t + t s P(s)/Q(s), s = t^2, with Cephes' degree 4/5 rational coefficients.
// The constants pi/4, pi/2 and pi are each followed by the low part of their true value
// (6.123e-17 for pi/2), as Cephes does, so the subtraction from them loses nothing.
// Against glibc's atan2 on 2,000,000 random pairs over 12 decades: at most 2 ulp apart
// (tests/cpp/common/test_fast_atan2.cpp); 7 ns against 20 ns per call on this machine.
#pragma once

#include <cmath>
#include <limits>

namespace fabricdrape {

namespace detail {

/// The constants of atan_unit and fast_atan2, shared with the four-lane version
/// (energy/hinge_batch.cpp): Cephes' numerator P (degree 4, highest first) and monic
/// denominator Q (degree 5, the leading 1 left out), and pi/4, pi/2, pi with the low parts
/// of their true values.
struct AtanConstants {
  static constexpr double P[5] = {-8.750608600031904122785e-1, -1.615753718733365076637e1,
                                  -7.500855792314704667340e1, -1.228866684490136173410e2,
                                  -6.485021904942025371773e1};
  static constexpr double Q[5] = {2.485846490142306297962e1, 1.650270098316988542046e2,
                                  4.328810604912902668951e2, 4.853903996359136964868e2,
                                  1.945506571482613964425e2};
  static constexpr double kReduceAbove = 0.66;  // atan(z) = pi/4 + atan((z - 1)/(z + 1)) above
  static constexpr double kPiOver4 = 7.85398163397448309616e-1;
  static constexpr double kPiOver4Low = 3.061616997868382943065e-17;  // pi/4 - kPiOver4
  static constexpr double kPiOver2 = 1.57079632679489661923;
  static constexpr double kPiOver2Low = 6.123233995736765886130e-17;
  static constexpr double kPi = 3.14159265358979323846;
  static constexpr double kPiLow = 1.224646799147353177226e-16;
};

/// atan(z) for z in [0, 1], rad.
inline double atan_unit(double z) {
  using A = AtanConstants;
  constexpr const double* P = A::P;
  constexpr const double* Q = A::Q;
  double base = 0.0, low = 0.0, t = z;
  if (z > A::kReduceAbove) {
    base = A::kPiOver4;
    low = A::kPiOver4Low;
    t = (z - 1.0) / (z + 1.0);
  }
  const double s = t * t;
  const double p = (((P[0] * s + P[1]) * s + P[2]) * s + P[3]) * s + P[4];
  const double q = ((((s + Q[0]) * s + Q[1]) * s + Q[2]) * s + Q[3]) * s + Q[4];
  return base + (t * (s * p / q) + low) + t;
}

}  // namespace detail

/// atan2(y, x), rad, in [-pi, pi], within 2 ulp of std::atan2 for finite arguments, with
/// its signs and branch cut (atan2(+0, -1) = pi, atan2(-0, -1) = -pi). Non-finite arguments
/// and (0, 0) go to std::atan2.
inline double fast_atan2(double y, double x) {
  using A = detail::AtanConstants;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double ax = std::fabs(x), ay = std::fabs(y);
  if (!(ax < kInf && ay < kInf) || (ax == 0.0 && ay == 0.0)) return std::atan2(y, x);
  double a = ay <= ax ? detail::atan_unit(ay / ax)
                      : A::kPiOver2 - (detail::atan_unit(ax / ay) - A::kPiOver2Low);
  if (std::signbit(x)) a = A::kPi - (a - A::kPiLow);
  return std::copysign(a, y);
}

}  // namespace fabricdrape
