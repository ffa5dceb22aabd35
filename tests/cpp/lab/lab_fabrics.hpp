// Fabrics of the lab tests: seed Table II "cotton 1" made reciprocal, and Table I.
#pragma once

#include <utility>

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape::labtest {

/// Seed (Wu, Au & Yuen 2003) Table II cotton 1 with nu2 = nu1 D2 / D1 (reciprocal), SI.
inline Fabric reciprocal_cotton1() {
  FabricModuli m;
  m.rho = 0.218;
  m.D1 = 3475, m.D2 = 2865, m.Ds = 191;
  m.nu1 = 0.215, m.nu2 = 0.215 * 2865.0 / 3475.0;
  m.H1 = 87.7e-6, m.H2 = 61.4e-6, m.Hs = 11.42e-6;
  return Fabric(m);
}

/// Seed Table I cotton/rayon as printed (not reciprocal: nu1 D2 = 348, nu2 D1 = 314), SI.
inline Fabric table1_cotton_rayon() {
  FabricModuli m;
  m.rho = 0.125;
  m.D1 = 3657, m.D2 = 3627, m.Ds = 36.8;
  m.nu1 = 0.096, m.nu2 = 0.086;
  m.H1 = 5.07e-6, m.H2 = 4.41e-6, m.Hs = 1.55e-6;
  return Fabric(m);
}

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace fabricdrape::labtest

#include <cmath>

namespace fabricdrape::labtest {

/// Inextensible elastica of a self-weight cantilever, independent reference: with theta(s)
/// the slope below horizontal, the moment of the outboard weight q per length gives
/// H theta'(s) = q int_s^L (x(t) - x(s)) dt, so H theta'' = -q (L - s) cos theta, with
/// theta(0) = 0 (clamp) and theta'(L) = 0 (free end). In sigma = s / L:
/// theta'' = -w (1 - sigma) cos theta, w = q L^3 / H. Shooting on theta'(0) in [0, w/2]
/// (bisection; theta'(1) grows with it), RK4 with `n` steps. Returns {drop/L, reach/L}.
inline std::pair<double, double> elastica_tip(double w, int n = 2000) {
  auto shoot = [&](double p, double* drop, double* reach) {
    double y[4] = {0.0, p, 0.0, 0.0};
    const double h = 1.0 / n;
    auto f = [&](double s, const double* v, double* d) {
      d[0] = v[1];
      d[1] = -w * (1.0 - s) * std::cos(v[0]);
      d[2] = std::sin(v[0]);
      d[3] = std::cos(v[0]);
    };
    for (int k = 0; k < n; ++k) {
      const double s = k * h;
      double k1[4], k2[4], k3[4], k4[4], t[4];
      f(s, y, k1);
      for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k1[i];
      f(s + 0.5 * h, t, k2);
      for (int i = 0; i < 4; ++i) t[i] = y[i] + 0.5 * h * k2[i];
      f(s + 0.5 * h, t, k3);
      for (int i = 0; i < 4; ++i) t[i] = y[i] + h * k3[i];
      f(s + h, t, k4);
      for (int i = 0; i < 4; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    if (drop) *drop = y[2], *reach = y[3];
    return y[1];
  };
  double lo = 0.0, hi = 0.5 * w;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (shoot(mid, nullptr, nullptr) < 0.0 ? lo : hi) = mid;
  }
  double drop, reach;
  shoot(0.5 * (lo + hi), &drop, &reach);
  return {drop, reach};
}

}  // namespace fabricdrape::labtest
