// ASTM D1388 bending length on simulated strips against (H_theta / (rho g))^(1/3).
#include "fabricdrape/lab/bending_length.hpp"

#include <gtest/gtest.h>

#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabBendingLength, MatchesFormulaForTwoFabrics) {
  for (const Fabric& f : {reciprocal_cotton1(), table1_cotton_rayon()}) {
    const BendingLengthResult r = bending_length_test(f, 0.0);
    EXPECT_NEAR(r.bending_length_m / f.bending_length_m(0.0), 1.0, 0.03);
    EXPECT_NEAR(r.chord_angle_rad, kAstmChordAngle_rad, 1e-5);
  }
}
