// Self-weight cantilever against the inextensible elastica (RK4 shooting, lab_fabrics.hpp).
#include "fabricdrape/lab/cantilever.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fabricdrape/common/error.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabCantilever, ElasticaReferenceIsSane) {
  // Small load: linear beam theory drop / L = w / 8.
  EXPECT_NEAR(elastica_tip(1e-3).first, 1e-3 / 8, 1e-7);
  // ASTM D1388: chord angle 41.5 deg at w = 8 (Peirce's bending length = overhang / 2).
  const auto [d, r] = elastica_tip(8.0);
  EXPECT_NEAR(std::atan2(d, r) / kDeg, 41.5, 0.05);
}

TEST(LabCantilever, TipDropMatchesElasticaFromW0p1To50OnBothMeshes) {
  // The old patch curvature sagged 8x too much on the alternating mesh.
  const Fabric f = reciprocal_cotton1();
  const auto& m = f.moduli();
  for (bool alternating : {true, false})
    for (double w : {0.1, 1.0, 3.0, 8.0, 20.0, 50.0}) {
      const double L = std::cbrt(w * m.H1 / (m.rho * kStandardGravity_m_s2));
      CantileverOptions o;  // 40 x 4 elements
      o.alternating_diagonals = alternating;
      const CantileverResult c = cantilever_test(f, L, 0.0, o);
      const auto [drop, reach] = elastica_tip(w);
      std::printf("cantilever %s w = %4.1f: drop/L %.5f, elastica %.5f, rel err %+.5f\n",
                  alternating ? "alternating" : "same-diag  ", w, c.tip_drop_m / L, drop,
                  c.tip_drop_m / L / drop - 1);
      EXPECT_NEAR(c.tip_drop_m / L / drop, 1.0, 0.03) << "w = " << w;
      EXPECT_NEAR(c.tip_drop_m / L / drop, 1.0, 0.005) << "w = " << w;  // measured < 0.3 %
      EXPECT_NEAR(c.tip_reach_m / L, reach, 0.003) << "w = " << w;
    }
}

TEST(LabCantilever, RefusesBadArguments) {
  CantileverOptions o;
  o.n_length = 2;
  try {
    cantilever_test(reciprocal_cotton1(), -0.1, 0.0, o);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 2u);
  }
}
