// Virtual tensile test against the seed's off-axis formulas (Wu, Au & Yuen 2003, eqs. 9-15,
// Fabric::D_theta / nu_theta), on reciprocal data; inputs refused.
#include "fabricdrape/lab/tensile.hpp"

#include <gtest/gtest.h>

#include "fabricdrape/common/error.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabTensile, MatchesOffAxisFormulasAt0_45_90Degrees) {
  const Fabric f = reciprocal_cotton1();
  for (double deg : {0.0, 30.0, 45.0, 90.0}) {
    const TensileResult r = tensile_test(f, deg * kDeg);
    const double D = f.D_theta(deg * kDeg), nu = f.nu_theta(deg * kDeg);
    EXPECT_NEAR(r.D_N_per_m / D, 1.0, 1e-4) << deg << " deg: " << r.D_N_per_m << " vs " << D;
    EXPECT_NEAR(r.nu / nu, 1.0, 1e-4) << deg << " deg: " << r.nu << " vs " << nu;
    EXPECT_LE(r.residual, 1e-7);  // 1e-10 asked; the rounding floor can stop it earlier
  }
}

TEST(LabTensile, NonReciprocalFabricGivesTheSymmetrisedTensor) {
  // Table I is 10 % non-reciprocal; the engine uses C12 = sqrt(nu1 nu2 D1 D2)/(1 - nu1 nu2),
  // so the warp strip's Poisson ratio is C12 / C22 = sqrt(nu1 nu2 D1 / D2), not nu1 (docs/fabric-model.md).
  const Fabric f = table1_cotton_rayon();
  const auto& m = f.moduli();
  const TensileResult r = tensile_test(f, 0.0);
  const double nu_sym = std::sqrt(m.nu1 * m.nu2 * m.D1 / m.D2);
  EXPECT_NEAR(r.nu, nu_sym, 1e-4 * nu_sym);
  EXPECT_GT(std::abs(r.nu / m.nu1 - 1.0), 0.03);  // and so differs from the printed nu1
  // The strip modulus C11 - C12^2 / C22 = (D1 - nu1 nu2 D1) / (1 - nu1 nu2) = D1 exactly.
  EXPECT_NEAR(r.D_N_per_m / m.D1, 1.0, 1e-4);
}

TEST(LabTensile, RefusesBadOptionsNamingEach) {
  TensileOptions o;
  o.nx = 2;
  o.strain = 0.5;
  o.width_m = -1;
  try {
    tensile_test(reciprocal_cotton1(), std::nan(""), o);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 4u) << e.what();
  }
}
