// Tests of the air drag: the flat-plate law on a falling sheet (its terminal speed against
// the closed form), no force for motion in the plane, finite differences of dF/dv and dF/dx
// (generic, near-zero normal speed, zero velocity, a sliver of tiny area), dissipation and
// the sign and symmetry of dF/dv, the rank-one element form, refused inputs.
#include "fabricdrape/energy/air_drag.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/force_fd.hpp"

using namespace fabricdrape;

namespace {

// A 4 x 3 node sheet, 0.1 x 0.08 m, lying flat at y = 0.3 (normal +Y).
struct Sheet {
  ClothMesh mesh = make_rectangle(0.1, 0.08, 4, 3);
  Eigen::VectorXd x;
  Sheet() {
    const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), 0.3);
    x.resize(3 * X.rows());
    for (Eigen::Index i = 0; i < X.rows(); ++i) x.segment<3>(3 * i) = X.row(i).transpose();
  }
};

Eigen::VectorXd uniform(Eigen::Index nodes, const Eigen::Vector3d& u) {
  Eigen::VectorXd v(3 * nodes);
  for (Eigen::Index i = 0; i < nodes; ++i) v.segment<3>(3 * i) = u;
  return v;
}

Eigen::VectorXd random_vector(Eigen::Index n, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd r(n);
  for (Eigen::Index i = 0; i < n; ++i) r(i) = scale * u(rng);
  return r;
}

}  // namespace

// A flat sheet falling at speed u feels rho C_d A u^2 / 2 upwards (Hoerner's flat-plate law);
// at the terminal speed sqrt(2 rho_A g / (rho C_d)) that balances its weight.
TEST(AirDrag, FallingSheetMeetsTheFlatPlateLawAndItsTerminalSpeed) {
  Sheet s;
  const AirDrag D(s.mesh);
  const double area = 0.1 * 0.08, rho = kAirDensity_kg_m3, cd = kFlatPlateDragCoefficient;
  const double u = 1.3;
  const Eigen::VectorXd f = D.force_N(s.x, uniform(s.mesh.num_nodes(), {0.0, -u, 0.0}));
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int i = 0; i < s.mesh.num_nodes(); ++i) total += f.segment<3>(3 * i);
  EXPECT_NEAR(total.y(), 0.5 * rho * cd * area * u * u, 1e-12);
  EXPECT_NEAR(total.x(), 0.0, 1e-15);
  EXPECT_NEAR(total.z(), 0.0, 1e-15);
  // Terminal speed of a 0.125 kg/m^2 fabric (the seed's cotton-rayon): drag = weight.
  const double rho_A = 0.125, g = 9.80665;
  const double ut = std::sqrt(2.0 * rho_A * g / (rho * cd));
  const Eigen::VectorXd ft = D.force_N(s.x, uniform(s.mesh.num_nodes(), {0.0, -ut, 0.0}));
  double up = 0.0;
  for (int i = 0; i < s.mesh.num_nodes(); ++i) up += ft(3 * i + 1);
  EXPECT_NEAR(up / (rho_A * area * g), 1.0, 1e-12);
  EXPECT_NEAR(ut, 1.319, 1e-3);  // m/s (the header comment says ~1.3)
  // Motion in the sheet's plane meets no pressure drag.
  const Eigen::VectorXd fs = D.force_N(s.x, uniform(s.mesh.num_nodes(), {0.7, 0.0, -0.4}));
  EXPECT_EQ(fs.norm(), 0.0);
}

TEST(AirDrag, JacobiansMatchFiniteDifferences) {
  Sheet s;
  const AirDrag D(s.mesh);
  const Eigen::VectorXd x = s.x + random_vector(s.x.size(), 0.01, 3);  // crumpled
  // Generic: every triangle moving with some normal speed.
  const Eigen::VectorXd v = random_vector(s.x.size(), 2.0, 4);
  test::ForceFdErrors e = test::force_fd_errors(D, x, v, 1e-7, 1e-6, 1e-12);
  EXPECT_LT(e.jx, 1e-6);
  EXPECT_LT(e.jv, 1e-6);
  // Zero velocity: force and both Jacobians vanish.
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(x.size());
  EXPECT_EQ(D.force_N(x, v0).norm(), 0.0);
  e = test::force_fd_errors(D, x, v0, 1e-7, 1e-6, 1.0);
  EXPECT_LT(e.jx, 1e-12);
  EXPECT_LT(e.jv, 1e-5);  // the FD of |s| s at s = 0 is O(h)
  // Motion almost in the plane of the flat sheet (|v_n| ~ 1e-3 |v|): the slope of |s| s
  // is continuous through s = 0.
  Eigen::VectorXd vt = uniform(s.mesh.num_nodes(), {0.8, 1e-3, -0.5});
  e = test::force_fd_errors(D, s.x, vt, 1e-7, 1e-8, 1e-12);
  EXPECT_LT(e.jx, 1e-5);
  EXPECT_LT(e.jv, 1e-5);
}

// A sliver: one node moved almost onto its opposite edge, so one triangle's area is 1e-6 of
// its rest value. Its force tends to 0 with the area; nothing blows up.
TEST(AirDrag, ASliverTriangleStaysFiniteAndDifferentiable) {
  const ClothMesh mesh = make_rectangle(0.1, 0.1, 2, 2);  // 4 nodes, 2 triangles
  const Eigen::MatrixX3d X = horizontal_sheet(mesh.pattern_uv_m(), 0.0);
  Eigen::VectorXd x(12);
  for (int i = 0; i < 4; ++i) x.segment<3>(3 * i) = X.row(i).transpose();
  const Eigen::Vector3i t = mesh.triangles().row(0).transpose();
  // Move corner t[0] to within 1e-6 of the midpoint of edge (t[1], t[2]), slightly lifted.
  const Eigen::Vector3d mid = 0.5 * (x.segment<3>(3 * t[1]) + x.segment<3>(3 * t[2]));
  x.segment<3>(3 * t[0]) += 0.999999 * (mid - x.segment<3>(3 * t[0])) + Eigen::Vector3d(0, 1e-9, 0);
  const AirDrag D(mesh);
  const Eigen::VectorXd v = random_vector(12, 1.5, 9);
  const Eigen::VectorXd f = D.force_N(x, v);
  EXPECT_TRUE(f.allFinite());
  const test::ForceFdErrors e = test::force_fd_errors(D, x, v, 1e-10, 1e-7, 1e-12);
  EXPECT_LT(e.jx, 1e-4);
  EXPECT_LT(e.jv, 1e-6);
  // Exactly collinear: zero area, no force, no Jacobian entries, no NaN.
  Eigen::VectorXd xc = x;
  xc.segment<3>(3 * t[0]) = mid;
  Triplets tv, tx;
  D.add_jacobian_v(xc, v, tv);
  D.add_jacobian_x(xc, v, tx);
  Eigen::VectorXd fc = D.force_N(xc, v);
  EXPECT_TRUE(fc.allFinite());
  EXPECT_TRUE(test::dense_matrix(tv, 12).allFinite());
  EXPECT_TRUE(test::dense_matrix(tx, 12).allFinite());
}

TEST(AirDrag, DissipatesAndItsVelocityJacobianIsSymmetricNegativeSemiDefinite) {
  Sheet s;
  const AirDrag D(s.mesh);
  for (unsigned seed = 10; seed < 20; ++seed) {
    const Eigen::VectorXd x = s.x + random_vector(s.x.size(), 0.02, seed);
    const Eigen::VectorXd v = random_vector(s.x.size(), 3.0, seed + 100);
    EXPECT_LE(D.power_W(x, v), 0.0);
    Triplets tv;
    D.add_jacobian_v(x, v, tv);
    const Eigen::MatrixXd Jv = test::dense_matrix(tv, x.size());
    EXPECT_LT((Jv - Jv.transpose()).norm(), 1e-14 * Jv.norm());
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Jv).eigenvalues();
    EXPECT_LE(ev.maxCoeff(), 1e-14 * Jv.norm());
    // The rank-one element form adds up to the same matrix.
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(x.size(), x.size());
    for (int f = 0; f < D.num_triangles(); ++f) {
      Eigen::Vector3d a;
      const double c = D.element_velocity_jacobian(x.data(), v.data(), f, a);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          R.block<3, 3>(3 * s.mesh.triangles()(f, i), 3 * s.mesh.triangles()(f, j)) +=
              c * a * a.transpose();
    }
    EXPECT_LT((R - Jv).norm(), 1e-13 * Jv.norm());
  }
}

TEST(AirDrag, OffWithZeroDensityOrCoefficient) {
  Sheet s;
  const Eigen::VectorXd v = random_vector(s.x.size(), 2.0, 5);
  for (const AirDragParameters p : {AirDragParameters{0.0, 1.17}, AirDragParameters{1.2, 0.0}}) {
    const AirDrag D(s.mesh, p);
    EXPECT_FALSE(D.active());
    EXPECT_EQ(D.force_N(s.x, v).norm(), 0.0);
    Triplets t;
    D.add_jacobian_v(s.x, v, t);
    D.add_jacobian_x(s.x, v, t);
    EXPECT_TRUE(t.empty());
  }
}

TEST(AirDrag, RefusesBadParametersAndSizesNamingThem) {
  Sheet s;
  try {
    AirDrag(s.mesh, AirDragParameters{-1.0, std::nan("")});
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("air_density_kg_m3"), std::string::npos) << m;
    EXPECT_NE(m.find("drag_coefficient"), std::string::npos) << m;
  }
  const AirDrag D(s.mesh);
  try {
    D.force_N(s.x, Eigen::VectorXd::Zero(5));
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("v"), std::string::npos);
  }
}
