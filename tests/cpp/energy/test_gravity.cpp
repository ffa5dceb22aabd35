// Tests of the gravity term: exact value and force against a hand sum, total force M g,
// finite differences of the (linear) energy, empty Hessian, refused inputs.
#include "fabricdrape/energy/gravity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/common/error.hpp"

using namespace fabricdrape;

namespace {
Eigen::VectorXd random_vector(int n, double lo, double hi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}
}  // namespace

TEST(GravityEnergy, ValueAndGradientMatchHandComputation) {
  const int n = 7;
  const Eigen::VectorXd m = random_vector(n, 0.001, 0.01, 1);
  const Eigen::VectorXd x = random_vector(3 * n, -2.0, 2.0, 2);
  const GravityEnergy G(m);  // default g = (0, -9.80665, 0): E = sum m_i * 9.80665 * y_i
  double expected = 0.0;
  for (int i = 0; i < n; ++i) expected += m(i) * 9.80665 * x(3 * i + 1);
  EXPECT_NEAR(G.value(x), expected, 1e-15 * std::abs(expected) + 1e-18);
  Eigen::VectorXd g = Eigen::VectorXd::Constant(3 * n, 1.0);  // add_gradient adds
  G.add_gradient(x, g);
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(g(3 * i), 1.0);
    EXPECT_NEAR(g(3 * i + 1), 1.0 + m(i) * 9.80665, 1e-15);
    EXPECT_EQ(g(3 * i + 2), 1.0);
  }
  // An arbitrary field direction.
  const Eigen::Vector3d gv(1.0, -2.0, 3.0);
  const GravityEnergy Gt(m, gv);
  double e2 = 0.0;
  for (int i = 0; i < n; ++i) e2 -= m(i) * gv.dot(x.segment<3>(3 * i));
  EXPECT_NEAR(Gt.value(x), e2, 1e-14 * std::abs(e2));
  // Raising the whole cloth by 1 m costs M g 1 m.
  Eigen::VectorXd up = x;
  for (int i = 0; i < n; ++i) up(3 * i + 1) += 1.0;
  EXPECT_NEAR(G.value(up) - G.value(x), m.sum() * 9.80665, 1e-14);
}

TEST(GravityEnergy, TotalForceIsMassTimesG) {
  const ClothMesh mesh = make_rectangle(0.6, 0.6, 13, 11, 0.4);
  const double rho = 0.218;  // kg/m^2, seed Table II cotton 1
  const GravityEnergy G(mesh.lumped_masses_kg({rho}));
  const Eigen::VectorXd x = random_vector(3 * mesh.num_nodes(), -1.0, 1.0, 3);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(x.size());
  G.add_gradient(x, grad);
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // force = -dE/dx
  for (int i = 0; i < mesh.num_nodes(); ++i) force -= grad.segment<3>(3 * i);
  const double M = rho * 0.36;
  EXPECT_NEAR(G.total_mass_kg(), M, 1e-14);
  EXPECT_NEAR(force(0), 0.0, 1e-15);
  EXPECT_NEAR(force(1), -M * 9.80665, 1e-13);
  EXPECT_NEAR(force(2), 0.0, 1e-15);
}

TEST(GravityEnergy, FiniteDifferencesAndEmptyHessian) {
  const int n = 5;
  const GravityEnergy G(random_vector(n, 0.001, 0.01, 4), Eigen::Vector3d(0.3, -9.8, 0.1));
  const Eigen::VectorXd x = random_vector(3 * n, -1.0, 1.0, 5);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * n);
  G.add_gradient(x, g);
  const double h = 1e-6;  // the energy is linear: central differences are exact to round-off
  for (int i = 0; i < 3 * n; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    const double fd = (G.value(xp) - G.value(xm)) / ((xp(i) - x(i)) + (x(i) - xm(i)));
    EXPECT_NEAR(fd, g(i), 1e-6 * g.cwiseAbs().maxCoeff()) << "dof " << i;
    Eigen::VectorXd gp = Eigen::VectorXd::Zero(3 * n), gm = gp;
    G.add_gradient(xp, gp);
    G.add_gradient(xm, gm);
    EXPECT_EQ((gp - gm).cwiseAbs().maxCoeff(), 0.0);  // zero Hessian
  }
  Triplets T;
  G.add_hessian(x, T, true);
  EXPECT_TRUE(T.empty());
}

TEST(GravityEnergy, RefusesBadInput) {
  Eigen::VectorXd m(3);
  m << 0.1, -0.2, std::nan("");
  try {
    GravityEnergy bad(m, Eigen::Vector3d(0, std::nan(""), 0));
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("masses_kg[1]"), std::string::npos) << w;
    EXPECT_NE(w.find("masses_kg[2]"), std::string::npos) << w;
    EXPECT_NE(w.find("g_m_s2[1]"), std::string::npos) << w;
  }
  EXPECT_THROW(GravityEnergy(Eigen::VectorXd()), InvalidInput);
  const GravityEnergy G(Eigen::VectorXd::Constant(2, 0.1));
  EXPECT_THROW(G.value(Eigen::VectorXd::Zero(5)), InvalidInput);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  x(4) = INFINITY;
  EXPECT_THROW(G.value(x), InvalidInput);
  Triplets T;
  EXPECT_THROW(G.add_hessian(x, T, false), InvalidInput);
}
