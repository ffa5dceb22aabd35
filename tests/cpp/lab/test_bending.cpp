// Virtual pure-bending test against the seed's H_theta (eqs. 10, 16) on both diagonal layouts,
// and the regression test of the former checkerboard-twist defect of the bending energy on
// make_rectangle's alternating-diagonal mesh.
#include "fabricdrape/lab/bending.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/lab/specimen.hpp"
#include "fabricdrape/sim/static_solver.hpp"
#include "lab/lab_fabrics.hpp"

using namespace fabricdrape;
using namespace fabricdrape::labtest;

TEST(LabBending, MatchesHThetaAt0_45_90DegreesOnBothMeshes) {
  // Energy minimisation of a free strip (static solver), not a prescribed shape: on
  // make_rectangle's alternating diagonals (the default mesh of every drape) and on the
  // same-diagonal split. The old patch curvature gave H_0 66 % low on the alternating mesh.
  for (bool alternating : {true, false})
    for (const Fabric& f : {reciprocal_cotton1(), table1_cotton_rayon()}) {
      for (double deg : {0.0, 30.0, 45.0, 90.0}) {
        BendingTestOptions o;
        o.alternating_diagonals = alternating;
        const BendingTestResult r = bending_test(f, deg * kDeg, o);
        const double H = f.H_theta(deg * kDeg);
        std::printf("bending %s, H1 %.3g, %2.0f deg: H = %.5e N*m, formula %.5e, rel err %+.5f\n",
                    alternating ? "alternating" : "same-diag  ", f.moduli().H1, deg, r.H_Nm, H,
                    r.H_Nm / H - 1);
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

TEST(LabBending, AlternatingDiagonalStripHasNoCheckerboardTwist) {
  // The defect this replaces: on the alternating mesh the triangles of a free strip under
  // pure end moments picked up an alternating-sign twist (+-0.038 1/m against k11 = 0.01 1/m)
  // and the strip bent 2.7x too much. Now: the middle third's element curvatures are the
  // uniform k11 = M / H1 with no twist, and the bending energy equals the same-diagonal
  // mesh's (both meshes are exact for this state).
  const Fabric f = reciprocal_cotton1();
  double energy[2];
  for (bool alternating : {true, false}) {
    const Specimen sp(f, 0.1, 0.02, 21, 5, 0.0, alternating);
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
    for (int k = 0; k < 6; ++k)
      p.prescribed_values_m(k) = sp.rest_positions_m()(p.prescribed_dofs[k]);
    const StaticResult r = solve_static(p, sp.rest_positions_m());
    const Eigen::MatrixX3d kap = sp.bending().curvatures(r.x);
    const double k = M / f.moduli().H1;  // 0.01 1/m
    double max_k11_err = 0, max_twist = 0;
    for (int t = 0; t < sp.mesh().num_triangles(); ++t) {
      double cx = 0;
      for (int q = 0; q < 3; ++q) cx += sp.mesh().pattern_uv_m()(sp.mesh().triangles()(t, q), 0) / 3;
      if (cx < 0.1 / 3 || cx > 0.2 / 3) continue;
      // Rest normal of the specimen is +Y and the couples lift the ends: |k11| = k.
      max_k11_err = std::max(max_k11_err, std::abs(std::abs(kap(t, 0)) - k));
      max_twist = std::max(max_twist, std::abs(kap(t, 2)));
    }
    std::printf("strip %s: max |k11| error %.3e 1/m, max |2 k12| %.3e 1/m (k = %.3e 1/m)\n",
                alternating ? "alternating" : "same-diag", max_k11_err, max_twist, k);
    EXPECT_LT(max_k11_err, 0.01 * k);
    EXPECT_LT(max_twist, 0.01 * k);
    energy[alternating ? 0 : 1] = sp.bending().value(r.x);
  }
  EXPECT_NEAR(energy[0], energy[1], 0.01 * energy[1]);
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
