// ASTM D1388 bending length by search on simulated cantilevers (see bending_length.hpp).
#include "fabricdrape/lab/bending_length.hpp"

#include <cmath>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

BendingLengthResult bending_length_test(const Fabric& fabric, double grain_angle_rad,
                                        const CantileverOptions& options,
                                        double angle_tol_rad) {
  ViolationList v("bending length test");
  v.require_finite("angle", grain_angle_rad, "rad");
  if (!(angle_tol_rad > 0.0 && angle_tol_rad < 0.1))
    v.add("angle_tol_rad", format_number(angle_tol_rad), "must be in (0, 0.1) rad");
  v.throw_if_any();

  BendingLengthResult res;
  // f(log L) = chord angle - 41.5 deg; it increases with the overhang (w ~ L^3).
  auto f = [&](double logL) {
    ++res.cantilever_solves;
    return cantilever_test(fabric, std::exp(logL), grain_angle_rad, options).chord_angle_rad -
           kAstmChordAngle_rad;
  };
  double a = std::log(0.02), fa = f(a);
  double b = a, fb = fa;
  const double step = std::log(1.5);
  if (fa < 0.0) {
    while (fb < 0.0) {
      a = b, fa = fb;
      b += step;
      if (b > std::log(10.0))
        throw SimulationError("bending length test: chord angle stays below 41.5 deg up to a "
                              "10 m overhang");
      fb = f(b);
    }
  } else {
    while (fa > 0.0) {
      b = a, fb = fa;
      a -= step;
      if (a < std::log(1e-3))
        throw SimulationError("bending length test: chord angle exceeds 41.5 deg already at "
                              "a 1 mm overhang");
      fa = f(a);
    }
  }
  // Illinois regula falsi: fa < 0 <= fb.
  int side = 0;
  for (int it = 0; it < 60; ++it) {
    const double c = (a * fb - b * fa) / (fb - fa);
    const double fc = f(c);
    if (std::abs(fc) <= angle_tol_rad) {
      res.overhang_m = std::exp(c);
      res.bending_length_m = 0.5 * res.overhang_m;
      res.chord_angle_rad = fc + kAstmChordAngle_rad;
      return res;
    }
    if (fc < 0.0) {
      a = c, fa = fc;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = c, fb = fc;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
  }
  throw SimulationError("bending length test: the overhang search did not converge in 60 "
                        "cantilever solves");
}

}  // namespace fabricdrape
