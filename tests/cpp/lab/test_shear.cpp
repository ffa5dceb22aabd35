// Virtual shear test against the fabric's Ds, from energy and from reaction.
#include "fabricdrape/lab/shear.hpp"

#include <gtest/gtest.h>

#include "fabricdrape/common/error.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabShear, RecoversDsFromEnergyAndReaction) {
  for (const Fabric& f : {reciprocal_cotton1(), table1_cotton_rayon()}) {
    const ShearResult r = shear_test(f);
    EXPECT_NEAR(r.Ds_N_per_m / f.moduli().Ds, 1.0, 1e-3);
    EXPECT_NEAR(r.Ds_reaction_N_per_m / f.moduli().Ds, 1.0, 1e-3);
  }
}

TEST(LabShear, RefusesBadOptions) {
  ShearOptions o;
  o.n = 2;
  o.gamma = 0;
  EXPECT_THROW(shear_test(reciprocal_cotton1(), o), InvalidInput);
}
