// The virtual in-plane shear test: Ds from the membrane energy of a square patch under
// simple shear (checked against the fabric's Ds in the tests, not computed from it here).
#pragma once

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Options of the shear test.
struct ShearOptions {
  double size_m = 0.05;  ///< side of the square patch, m
  int n = 11;            ///< nodes per side (>= 3)
  double gamma = 1e-4;   ///< shear angle amplitude, rad (0 < gamma <= 0.05)
};

/// Result of the shear test.
struct ShearResult {
  /// Shear modulus, N/m: (E(+g) + E(-g)) / (A g^2), E the equilibrium energy, A the area.
  double Ds_N_per_m = 0;
  /// The same from the reaction: tangential grip force on the top edge per unit length over
  /// gamma (central difference), N/m.
  double Ds_reaction_N_per_m = 0;
  int newton_iterations = 0;
  double residual = 0;
};

/// Square patch, warp along pattern x (the shear modulus is the one of the warp/weft axes),
/// flat in Y = 0 with Y locked. Every boundary node is moved by the simple shear
/// u_x = gamma * py (pattern y = -world Z), the interior is free. The homogeneous shear is
/// then the exact equilibrium, so E = A Ds gamma^2 / 2 up to O(gamma^4) terms that the
/// +-gamma average removes at leading order. Throws InvalidInput naming each bad option.
ShearResult shear_test(const Fabric& fabric, const ShearOptions& options = {});

}  // namespace fabricdrape
