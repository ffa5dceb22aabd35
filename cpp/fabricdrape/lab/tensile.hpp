// The virtual strip tensile test: D_theta and nu_theta of a strip cut at an angle to the
// warp, measured on the engine's membrane energy (seed paper, Wu, Au & Yuen 2003, eqs. 9-15
// give the closed form these results are checked against in the tests, not used here).
#pragma once

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Options of the tensile test.
struct TensileOptions {
  double length_m = 0.1;   ///< strip length (pull direction), m
  double width_m = 0.02;   ///< strip width, m
  int nx = 21;             ///< nodes along the length (>= 3)
  int ny = 5;              ///< nodes across (>= 3)
  double strain = 1e-4;    ///< engineering strain amplitude of the pull (0 < strain <= 0.05)
};

/// Result of the tensile test.
struct TensileResult {
  /// Small-strain tensile modulus of the strip, N/m: (N(+e) - N(-e)) / (2 e) with N the
  /// reaction force per rest width at the pulled end and e = dL/L the engineering strain.
  double D_N_per_m = 0;
  /// Poisson ratio -e_lat / e, e_lat the engineering width strain at mid-length, same
  /// central difference.
  double nu = 0;
  /// In-plane shear of the strip's axis per unit strain (the off-axis shear coupling), from
  /// the lateral slide of the pulled end relative to the held end, dimensionless.
  double shear_coupling = 0;
  int newton_iterations = 0;  ///< summed over both solves
  double residual = 0;        ///< largest relative residual of the two solves
};

/// Strip along the pull direction, warp at `grain_angle_rad` from it, flat in Y = 0.
/// Boundary conditions: every node's out-of-plane Y fixed at 0; the end rows prescribed in
/// the axial (X) component only, X = 0 and X = L (1 +- e); the lateral (Z) component of the
/// held end's middle node pinned (the last rigid mode). Lateral contraction and shear are
/// free, so the homogeneous uniaxial-stress state satisfies every condition: the measured
/// D is the strip (uniaxial) modulus. The central difference over +-e cancels the O(e)
/// stiffening of the Green-strain (St. Venant-Kirchhoff) law, leaving O(e^2).
/// Throws InvalidInput naming each bad option.
TensileResult tensile_test(const Fabric& fabric, double grain_angle_rad,
                           const TensileOptions& options = {});

}  // namespace fabricdrape
