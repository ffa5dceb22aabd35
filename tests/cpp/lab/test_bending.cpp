// Virtual pure-bending test against the seed's H_theta (eqs. 10, 16), and the known defect of
// the bending energy on make_rectangle's alternating-diagonal mesh.
#include "fabricdrape/lab/bending.hpp"

#include <gtest/gtest.h>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabBending, MatchesHThetaAt0_45_90Degrees) {
  for (const Fabric& f : {reciprocal_cotton1(), table1_cotton_rayon()}) {
    for (double deg : {0.0, 30.0, 45.0, 90.0}) {
      const BendingTestResult r = bending_test(f, deg * kDeg);
      const double H = f.H_theta(deg * kDeg);
      EXPECT_NEAR(r.H_Nm / H, 1.0, 0.02) << deg << " deg: " << r.H_Nm << " vs " << H;
      if (deg == 0.0 || deg == 90.0) {  // principal axes: no anticlastic, no twist (mu = 0)
        EXPECT_LT(std::abs(r.lateral_curvature_1_m / r.curvature_1_m), 1e-4);
        EXPECT_LT(std::abs(r.twist_1_m / r.curvature_1_m), 1e-4);
      } else {  // off axis the coupling is free, as in the uniaxial-moment state
        EXPECT_GT(std::abs(r.twist_1_m / r.curvature_1_m), 1e-3);
      }
    }
  }
}

TEST(LabBending, AlternatingDiagonalMeshIsTooSoftKnownDefect) {
  // Documents a defect found by this test, not a property to keep: on make_rectangle's
  // alternating-diagonal mesh the bending energy admits a checkerboard-twist mode, and a
  // free strip in pure bending comes out about 2.7x too soft (same-diagonal mesh: exact).
  // When BendingEnergy is fixed this test fails, and the lab can go back to make_rectangle.
  const Fabric f = reciprocal_cotton1();
  const Specimen sp(f, 0.1, 0.02, 21, 5, 0.0, /*alternating_diagonals=*/true);
  StaticProblem p;
  p.internal = {&sp.membrane(), &sp.bending()};
  p.external_force_N = Eigen::VectorXd::Zero(3 * sp.mesh().num_nodes());
  const double M = 8.77e-7, h = sp.dx_m();
  for (int j = 0; j < 5; ++j) {
    const double fo = M * sp.width_weight_m(j) / h;
    p.external_force_N(3 * sp.node(0, j) + 1) += fo;
    p.external_force_N(3 * sp.node(1, j) + 1) -= fo;
    p.external_force_N(3 * sp.node(20, j) + 1) += fo;
    p.external_force_N(3 * sp.node(19, j) + 1) -= fo;
  }
  const int a = sp.node(10, 2), b = sp.node(15, 2), c = sp.node(10, 0);
  p.prescribed_dofs = {3 * a, 3 * a + 1, 3 * a + 2, 3 * b + 1, 3 * b + 2, 3 * c + 1};
  p.prescribed_values_m.resize(6);
  for (int k = 0; k < 6; ++k) p.prescribed_values_m(k) = sp.rest_positions_m()(p.prescribed_dofs[k]);
  const StaticResult r = solve_static(p, sp.rest_positions_m());
  // Clapeyron: bending energy = half the work of the couples; exact value 1/2 H1 k^2 A.
  const double k = M / f.moduli().H1;
  const double exact = 0.5 * f.moduli().H1 * k * k * 0.1 * 0.02;
  EXPECT_GT(sp.bending().value(r.x) / exact, 2.0);
}

TEST(LabBending, RefusesBadOptions) {
  BendingTestOptions o;
  o.nx = 3;
  o.rotation = 1.0;
  try {
    bending_test(reciprocal_cotton1(), 0.0, o);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 2u);
  }
}
