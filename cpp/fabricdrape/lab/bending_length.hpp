// The virtual cantilever bending-length test (ASTM D1388, option A; Peirce 1930): the strip
// is slid out over the edge until the line from the clamp edge to its tip makes 41.5 degrees
// with the horizontal; the bending length is then half the overhang.
#pragma once

#include "fabricdrape/fabric/fabric.hpp"
#include "fabricdrape/lab/cantilever.hpp"

namespace fabricdrape {

/// The ASTM D1388 chord angle, rad (41.5 degrees).
inline constexpr double kAstmChordAngle_rad = 41.5 * 3.14159265358979323846 / 180.0;

/// Result of the bending-length test.
struct BendingLengthResult {
  double bending_length_m = 0;  ///< overhang / 2, m
  double overhang_m = 0;        ///< overhang at which the chord angle is 41.5 degrees, m
  double chord_angle_rad = 0;   ///< chord angle reached at that overhang, rad
  int cantilever_solves = 0;    ///< simulated strips used by the search
};

/// Finds the overhang by bracketing (overhang x 1.5 from 2 cm) and then the Illinois
/// variant of regula falsi on log(overhang) until the chord angle is within `angle_tol_rad`
/// of 41.5 degrees. Each trial is a cantilever_test with `options` (resolution relative to
/// the overhang, so every trial has the same mesh in units of its length).
/// Throws InvalidInput naming each bad argument; SimulationError if no bracket is found
/// between 1 mm and 10 m or the search does not converge in 60 solves.
BendingLengthResult bending_length_test(const Fabric& fabric, double grain_angle_rad,
                                        const CantileverOptions& options = {},
                                        double angle_tol_rad = 1e-5);

}  // namespace fabricdrape
