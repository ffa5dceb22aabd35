// The virtual twisting test: Hs from a square patch in pure twist under corner forces,
// measured on the engine's bending energy (compared with the fabric's Hs only in tests).
#pragma once

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Options of the twisting test.
struct TwistingOptions {
  double size_m = 0.05;  ///< side of the square patch, m
  int n = 21;            ///< nodes per side (odd, >= 5)
  /// Twist aimed at, rad: the corner force is 4 C_B(0,0) * twist / size^2 * size (a load
  /// scale only); small, so the test stays linear (0 < twist <= 0.1).
  double twist = 1e-3;
};

/// Result of the twisting test.
struct TwistingResult {
  double Hs_Nm = 0;        ///< P / (4 k), N*m
  double corner_force_N = 0;  ///< P, N
  double twist_1_m = 0;    ///< k = d2w/dx dy in the interior (fit), 1/m
  int newton_iterations = 0;
  double residual = 0;
};

/// Square patch, warp along x, free edges, loaded by vertical corner forces P (up at two
/// opposite corners, down at the other two). Kirchhoff plate theory (e.g. Timoshenko &
/// Woinowsky-Krieger, "Theory of plates and shells", sec. 11): the exact solution is pure
/// twist w = k x y with M_xx = M_yy = 0 and uniform M_xy = Hs * 2k, balanced by corner
/// forces P = 2 M_xy, so Hs = P / (4 k) (with the seed's M12 = Hs * 2 kappa12, and as
/// Clapeyron's theorem: (1/2) 4 P (k a^2 / 4) = 2 Hs k^2 a^2). k is read from a quadratic fit
/// of the node heights inside the central half of the patch. Rigid modes: the centre node
/// (X, Y, Z), the middle of the +x edge (Y, Z) and of the +y edge (Y): all lie on w = 0 of the
/// twist, so they carry no load. Throws InvalidInput naming each bad option.
TwistingResult twisting_test(const Fabric& fabric, const TwistingOptions& options = {});

}  // namespace fabricdrape
