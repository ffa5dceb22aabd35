// Seed-paper fabrics shared by the C++ tests (Wu, Au & Yuen 2003, Tables I and II; bending
// moduli read as uN*m, docs/fabric-model.md).
#pragma once

#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape::test {

/// Table I cotton/rayon as printed (not reciprocal: 9.7 % off).
inline FabricModuli seed_table1() {
  FabricModuli m;
  m.rho = 0.125;
  m.D1 = 3657;
  m.D2 = 3627;
  m.Ds = 36.8;
  m.nu1 = 0.096;
  m.nu2 = 0.086;
  m.H1 = 5.07e-6;
  m.H2 = 4.41e-6;
  m.Hs = 1.55e-6;
  return m;
}

/// Table II "cotton 1" with nu2 made exactly reciprocal (nu2 = nu1 D2 / D1), so the
/// symmetric tensor is exact and the seed's off-axis formulas apply unchanged.
inline FabricModuli seed_cotton1_reciprocal() {
  FabricModuli m;
  m.rho = 0.218;
  m.D1 = 3475;
  m.D2 = 2865;
  m.Ds = 191;
  m.nu1 = 0.215;
  m.nu2 = 0.215 * 2865.0 / 3475.0;
  m.H1 = 87.7e-6;
  m.H2 = 61.4e-6;
  m.Hs = 11.42e-6;
  return m;
}

}  // namespace fabricdrape::test
