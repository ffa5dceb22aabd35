// The virtual pure-bending test: H_theta of a strip cut at an angle to the warp, measured on
// the engine's bending energy (the closed form, seed paper Wu, Au & Yuen 2003, eqs. 10/16,
// is what the tests compare with; it is not used here).
#pragma once

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Options of the bending test.
struct BendingTestOptions {
  double length_m = 0.1;  ///< strip length, m
  double width_m = 0.02;  ///< strip width, m
  int nx = 41;            ///< nodes along the length (>= 7)
  int ny = 9;             ///< nodes across (>= 3)
  /// End rotation aimed at, rad: the applied moment is C_B(0,0) * rotation / length (a
  /// load scale only). Small, so that the test stays linear (0 < rotation <= 0.1).
  double rotation = 1e-3;
  /// make_rectangle's alternating-diagonal mesh (true) or every quad split along the same
  /// diagonal (false).
  bool alternating_diagonals = true;
};

/// Result of the bending test.
struct BendingTestResult {
  double H_Nm = 0;               ///< moment per width / axial curvature in the middle, N*m
  double moment_N = 0;           ///< applied end moment per unit width, N*m/m = N
  double curvature_1_m = 0;      ///< d2w/dx2 in the middle third (x along the strip), 1/m
  double lateral_curvature_1_m = 0;  ///< d2w/dy2 there (anticlastic), 1/m
  double twist_1_m = 0;          ///< d2w/dxdy there (bending-twisting coupling), 1/m
  int newton_iterations = 0;
  double residual = 0;
};

/// Pure bending by end moments: at each end, the two outer node rows carry opposite
/// vertical forces (a couple, spread over the width by the trapezoidal rule) of moment M per
/// unit width. No end is clamped, so anticlastic curvature and the bending-twisting coupling
/// of an off-axis strip are free everywhere: the middle is in the uniaxial-moment state
/// (M_x = M, M_y = M_xy = 0), whose stiffness M / kappa_x is the strip value H_theta. The six
/// rigid modes are removed by a statically determinate support (mid node: X, Y, Z; a node
/// further along the centre line: Y, Z; the mid node of one edge: Y), which carries no load
/// under the self-equilibrated couples. Curvatures come from a quadratic least-squares fit
/// of the node heights in the middle third, independent of the bending term's operator.
/// Throws InvalidInput naming each bad option.
BendingTestResult bending_test(const Fabric& fabric, double grain_angle_rad,
                               const BendingTestOptions& options = {});

}  // namespace fabricdrape
