// Virtual twisting test against the fabric's Hs (corner-force pure twist).
#include "fabricdrape/lab/twisting.hpp"

#include <gtest/gtest.h>

#include "fabricdrape/common/error.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabTwisting, RecoversHs) {
  for (const Fabric& f : {reciprocal_cotton1(), table1_cotton_rayon()}) {
    const TwistingResult r = twisting_test(f);
    EXPECT_NEAR(r.Hs_Nm / f.moduli().Hs, 1.0, 0.02) << r.Hs_Nm;
  }
}

TEST(LabTwisting, RefusesEvenNodeCount) {
  TwistingOptions o;
  o.n = 10;
  EXPECT_THROW(twisting_test(reciprocal_cotton1(), o), InvalidInput);
}
