// Tests of the measured-fabric model against the check values of docs/fabric-model.md
// (seed Table I) and against an independent numerical rotation of the full tensor.
#include "fabricdrape/fabric/fabric.hpp"

#include <gtest/gtest.h>

#include "support/seed_fabrics.hpp"

#include <Eigen/Dense>
#include <cmath>

using namespace fabricdrape;

namespace {
constexpr double kPi = 3.14159265358979323846;

FabricModuli table1() { return test::seed_table1(); }

FabricModuli reciprocal() {  // with bending Poisson ratios, reciprocal too
  FabricModuli m = test::seed_cotton1_reciprocal();
  m.mu1 = 0.1;
  m.mu2 = 0.1 * 61.4 / 87.7;
  return m;
}

// Modulus and Poisson ratio of a strip along theta by rotating the full tensor into the
// strip frame, converting back to Voigt and inverting: independent of the closed forms.
void rotated_strip(const Eigen::Matrix3d& C, double theta, double* modulus, double* poisson) {
  // Tensor with tensorial strain components: sigma_ab = T_abcd eps_cd. With engineering
  // shear, sigma_I = C_I2 * gamma12 = C_I2 * (eps12 + eps21), so T_ab12 = T_ab21 = C_I2.
  double T[2][2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        for (int d = 0; d < 2; ++d) T[a][b][c][d] = C(a == b ? a : 2, c == d ? c : 2);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(theta).toRotationMatrix();  // columns: strip axes
  double Tr[2][2][2][2] = {};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int l = 0; l < 2; ++l)
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
              for (int c = 0; c < 2; ++c)
                for (int d = 0; d < 2; ++d)
                  Tr[i][j][k][l] += R(a, i) * R(b, j) * R(c, k) * R(d, l) * T[a][b][c][d];
  Eigen::Matrix3d Cr;
  const int idx[3][2] = {{0, 0}, {1, 1}, {0, 1}};
  for (int I = 0; I < 3; ++I)
    for (int J = 0; J < 3; ++J)
      Cr(I, J) = Tr[idx[I][0]][idx[I][1]][idx[J][0]][idx[J][1]];
  const Eigen::Matrix3d S = Cr.inverse();
  *modulus = 1.0 / S(0, 0);
  *poisson = -S(1, 0) / S(0, 0);
}
}  // namespace

TEST(Fabric, CheckValuesOfTableI) {
  const Fabric f(table1());
  EXPECT_NEAR(f.D45(), 144.6, 0.05);
  EXPECT_NEAR(f.H45() * 1e6, 3.74, 0.005);
  EXPECT_NEAR(f.bending_length_m(0) * 1e3, 16.1, 0.05);
  // Table I is 10 % off reciprocity (docs/fabric-model.md): reported, not fatal.
  EXPECT_NEAR(f.reciprocity_mismatch(), std::fabs(0.096 * 3627 - 0.086 * 3657) / (0.096 * 3627),
              1e-15);
  ASSERT_EQ(f.warnings().size(), 1u);
}

TEST(Fabric, OffAxisFormulasMatchRotatedTensor) {
  const Fabric f(reciprocal());
  for (double deg : {0.0, 10.0, 30.0, 45.0, 60.0, 77.0, 90.0, 135.0}) {
    const double th = deg * kPi / 180;
    double D, nu, H, mu;
    rotated_strip(f.C_membrane(), th, &D, &nu);
    rotated_strip(f.C_bending(), th, &H, &mu);
    EXPECT_NEAR(f.D_theta(th) / D, 1.0, 1e-12) << deg;
    EXPECT_NEAR(f.nu_theta(th), nu, 1e-12) << deg;
    EXPECT_NEAR(f.H_theta(th) / H, 1.0, 1e-12) << deg;
  }
}

TEST(Fabric, TensorsArePositiveDefiniteAndSymmetric) {
  const Fabric f(table1());
  const Eigen::Matrix3d C = f.C_membrane();
  EXPECT_EQ(C, C.transpose());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues().minCoeff(), 0);
  EXPECT_DOUBLE_EQ(C(2, 2), 36.8);
  EXPECT_DOUBLE_EQ(C(0, 1), std::sqrt(0.096 * 0.086 * 3657 * 3627) / (1 - 0.096 * 0.086));
}

TEST(Fabric, BiasRoundTripRecoversPoissonAndTwist) {
  const Fabric f(reciprocal());
  BiasMeasurements b;
  const FabricModuli& m = f.moduli();
  b.rho = m.rho;
  b.D1 = m.D1;
  b.D2 = m.D2;
  b.Ds = m.Ds;
  b.H1 = m.H1;
  b.H2 = m.H2;
  b.mu1 = m.mu1;
  b.mu2 = m.mu2;
  b.D45 = f.D45();
  b.H45 = f.H45();
  const Fabric g = Fabric::from_bias(b);
  EXPECT_NEAR(g.moduli().nu1 / m.nu1, 1.0, 1e-12);
  EXPECT_NEAR(g.moduli().nu2 / m.nu2, 1.0, 1e-12);
  EXPECT_NEAR(g.moduli().Hs / m.Hs, 1.0, 1e-12);
}

TEST(Fabric, KesConversionFactors) {
  EXPECT_NEAR(kes::kB_to_Nm, 9.80665e-5, 1e-18);
  EXPECT_NEAR(kes::kHB_to_Nm_per_m, 9.80665e-3, 1e-16);
  EXPECT_NEAR(kes::kG_to_N_per_m_rad, 56.188, 5e-4);
  EXPECT_NEAR(kes::kForcePerWidth_to_N_per_m, 0.980665, 1e-15);
  EXPECT_NEAR(kes::kWT_to_N_per_m, 0.980665, 1e-15);
  EXPECT_NEAR(kes::kW_to_kg_per_m2, 0.01, 1e-17);
  // Table I cotton: H1 = 5.07 uN*m is KES B = 0.0517 gf*cm^2/cm (docs/fabric-model.md)
  EXPECT_NEAR(5.07e-6 / kes::kB_to_Nm, 0.0517, 1e-4);
}

TEST(Fabric, FromKesSecantAndEnergyModuli) {
  KesMeasurements k;
  k.W_mg_per_cm2 = 20.8;
  k.B1_gf_cm2_per_cm = 0.1;
  k.B2_gf_cm2_per_cm = 0.08;
  k.G_gf_per_cm_deg = 0.8;
  k.EMT1_percent = 5.0;
  k.EMT2_percent = 8.0;
  k.LT2 = 0.6;
  k.nu1 = 0.2;
  k.Hs_Nm = 2e-6;
  k.T_mm = 0.5;
  const Fabric f = Fabric::from_kes(k);
  const FabricModuli& m = f.moduli();
  EXPECT_NEAR(m.rho, 0.208, 1e-15);
  EXPECT_NEAR(m.D1, 500 * 0.980665 / 0.05, 1e-9);
  EXPECT_NEAR(m.D2, 0.6 * 500 * 0.980665 / 0.08, 1e-9);
  EXPECT_NEAR(m.Ds, 0.8 * 0.980665 * 180 / kPi, 1e-12);
  EXPECT_NEAR(m.H1, 0.1 * 9.80665e-5, 1e-18);
  EXPECT_NEAR(m.nu2, 0.2 * m.D2 / m.D1, 1e-15);  // reciprocal default
  EXPECT_NEAR(*m.thickness_m, 5e-4, 1e-18);
  EXPECT_EQ(f.reciprocity_mismatch() < 1e-15, true);
}

TEST(Fabric, InvalidInputNamesEveryField) {
  FabricModuli m = table1();
  m.D1 = -5;
  m.Hs = std::nan("");
  m.nu1 = 2.0;
  m.nu2 = 0.9;
  try {
    Fabric f(m);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("D1 = -5 N/m"), std::string::npos) << w;
    EXPECT_NE(w.find("Hs = nan"), std::string::npos) << w;
    EXPECT_NE(w.find("nu1*nu2 = 1.8"), std::string::npos) << w;
    EXPECT_EQ(e.violations().size(), 3u);
  }
  FabricModuli unset;  // every modulus NaN: nothing silently defaults to 0
  try {
    Fabric f(unset);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 9u) << e.what();
  }
}

TEST(Fabric, BiasDataWithoutPositiveTwistIsRefused) {
  BiasMeasurements b;
  b.rho = 0.1;
  b.D1 = b.D2 = 1000;
  b.Ds = 50;
  b.D45 = 150;
  b.H1 = b.H2 = 1e-5;
  b.H45 = 2.5e-5;  // 4/H45 = 1.6e5 < 1/H1 + 1/H2 = 2e5
  try {
    Fabric::from_bias(b);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("no positive Hs"), std::string::npos) << e.what();
  }
  b.H45 = 1e-5;
  b.D45 = 1e4;  // nu1 = 0.5*1000*(2e-3 + 0.02 - 4e-4) = 10.8: nu1*nu2 >= 1
  try {
    Fabric::from_bias(b);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("nu1*nu2"), std::string::npos) << e.what();
  }
}
