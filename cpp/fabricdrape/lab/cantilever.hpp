// The virtual self-weight cantilever: a strip clamped horizontally at its root and left to
// sag under its own weight, solved to rest on the engine's energies (membrane, bending,
// gravity). The reference it is tested against is the inextensible elastica.
#pragma once

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Options of the cantilever.
struct CantileverOptions {
  /// Strip width, m; 0 means overhang / 5.
  double width_m = 0.0;
  int n_length = 40;  ///< elements along the overhang (>= 4)
  int n_width = 4;    ///< elements across (>= 2)
  /// Load (gravity) increments; 0 means automatic: ceil(w / 4) clamped to [1, 40] with
  /// w = rho g L^3 / min(C_B11, C_B22), doubled (up to 3 times) if a step fails.
  int load_steps = 0;
  double g_m_s2 = kStandardGravity_m_s2;  ///< gravity, m/s^2 (> 0), acting along world -Y
  /// make_rectangle's alternating-diagonal mesh (true) or every quad split along the same
  /// diagonal (false).
  bool alternating_diagonals = true;
};

/// Result of the cantilever.
struct CantileverResult {
  double tip_drop_m = 0;   ///< fall of the free edge below the clamp plane (mean of its nodes), m
  double tip_reach_m = 0;  ///< horizontal distance of the free edge from the clamp edge, m
  /// Angle below horizontal of the line from the clamp edge to the tip, rad (ASTM D1388).
  double chord_angle_rad = 0;
  int newton_iterations = 0;
  int load_steps = 0;
  double residual = 0;
};

/// A strip `overhang_m` long beyond the clamp, warp at `grain_angle_rad` from its length,
/// clamped flat and horizontal at the root by fixing all three coordinates of three node
/// rows (the clamp edge and two rows behind it, one element apart), loaded by its own
/// weight with load stepping. Throws InvalidInput naming each bad argument,
/// SimulationError if the equilibrium is not found.
CantileverResult cantilever_test(const Fabric& fabric, double overhang_m,
                                 double grain_angle_rad, const CantileverOptions& options = {});

}  // namespace fabricdrape
