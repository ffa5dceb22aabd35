// hinge_angles4 (four hinges in AVX2 + FMA) against an independent reference: the dihedral
// angle from std::atan2 on the normals' cross and dot products, and its gradient by central
// finite differences of that reference. Nearly flat hinges, sharp folds near +-pi, random
// shapes and scales; a degenerate or non-finite hinge among the four is refused. Skipped
// on a CPU without AVX2 + FMA (BendingEnergy then takes its scalar path, which the energy's
// own finite-difference tests cover).
#include "fabricdrape/energy/hinge_batch.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using fabricdrape::detail::hinge_angles4;
using fabricdrape::detail::hinge_batch_available;
using Eigen::Vector3d;

namespace {

// The hinge (a, b; c, d) with wing points c, d: theta = atan2((n1 x n2) . e / |e|, n1 . n2).
double reference_angle(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                       const Vector3d& d) {
  const Vector3d n1 = (b - a).cross(c - a), n2 = (a - b).cross(d - b), e = a - b;
  return std::atan2(n1.cross(n2).dot(e.normalized()), n1.dot(n2));
}

// A hinge along the x axis of length L with wings at fold angle `fold` (0 = flat), then
// rotated and shifted at random.
std::vector<Vector3d> make_hinge(double L, double fold, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vector3d a(0, 0, 0), b(L, 0, 0);
  const Vector3d c(L * (0.5 + 0.3 * u(rng)), L * (0.8 + 0.2 * u(rng)), 0);
  const double r = L * (0.8 + 0.2 * u(rng));
  const Vector3d d(L * (0.5 + 0.3 * u(rng)), -r * std::cos(fold), r * std::sin(fold));
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  const Vector3d t(u(rng), u(rng), u(rng));
  return {R * a + t, R * b + t, R * c + t, R * d + t};
}

}  // namespace

TEST(HingeBatch, AnglesAndGradientsMatchTheReferenceAndFiniteDifferences) {
  if (!hinge_batch_available()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<double> folds = {0.0, 1e-9, -1e-6, 0.3, -1.2, 2.9, -3.1, 3.14159, -3.14159};
  double worst_theta = 0.0, worst_grad = 0.0;
  for (int rep = 0; rep < 200; ++rep) {
    // Four hinges on 16 nodes of one position array.
    std::vector<double> x(48);
    std::vector<int> nodes(16);
    std::vector<std::vector<Vector3d>> hs;
    for (int h = 0; h < 4; ++h) {
      const double L = std::pow(10.0, -3.0 + 2.0 * std::abs(u(rng)));  // 1 mm - 10 cm
      const double fold = rep < 20 ? folds[(rep + h) % folds.size()] : 3.1 * u(rng);
      hs.push_back(make_hinge(L, fold, rng));
      for (int k = 0; k < 4; ++k) {
        nodes[4 * h + k] = 4 * h + (k + h) % 4;  // nodes not in hinge order in x
        for (int i = 0; i < 3; ++i) x[3 * nodes[4 * h + k] + i] = hs[h][k][i];
      }
    }
    double theta[4], grad[48];
    double* const dest[4] = {grad, grad + 12, grad + 24, grad + 36};
    ASSERT_TRUE(hinge_angles4(x.data(), nodes.data(), theta, dest));
    double theta_only[4];
    ASSERT_TRUE(hinge_angles4(x.data(), nodes.data(), theta_only, nullptr));
    for (int h = 0; h < 4; ++h) {
      EXPECT_EQ(theta[h], theta_only[h]);
      const std::vector<Vector3d>& p = hs[h];
      const double ref = reference_angle(p[0], p[1], p[2], p[3]);
      double diff = std::abs(theta[h] - ref);
      diff = std::min(diff, 2 * M_PI - diff);  // +-pi are the same fold
      worst_theta = std::max(worst_theta, diff);
      if (std::abs(ref) > 3.1) continue;  // finite differences across the cut at pi
      const double L = (p[0] - p[1]).norm(), step = 1e-6 * L;
      double gmax = 0.0, err = 0.0;
      for (int k = 0; k < 4; ++k)
        for (int i = 0; i < 3; ++i) {
          std::vector<Vector3d> pp = p, pm = p;
          pp[k][i] += step;
          pm[k][i] -= step;
          const double fd = (reference_angle(pp[0], pp[1], pp[2], pp[3]) -
                             reference_angle(pm[0], pm[1], pm[2], pm[3])) / (2 * step);
          gmax = std::max(gmax, std::abs(fd));
          err = std::max(err, std::abs(grad[12 * h + 3 * k + i] - fd));
        }
      worst_grad = std::max(worst_grad, err / gmax);
    }
  }
  EXPECT_LT(worst_theta, 1e-12);  // rad
  EXPECT_LT(worst_grad, 1e-6);    // relative to the largest gradient entry
}

TEST(HingeBatch, ADegenerateOrNonFiniteHingeAmongTheFourIsRefused) {
  if (!hinge_batch_available()) GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  std::mt19937 rng(5);
  std::vector<double> x(48);
  std::vector<int> nodes(16);
  for (int h = 0; h < 4; ++h) {
    const std::vector<Vector3d> p = make_hinge(0.01, 0.2 * h, rng);
    for (int k = 0; k < 4; ++k) {
      nodes[4 * h + k] = 4 * h + k;
      for (int i = 0; i < 3; ++i) x[3 * (4 * h + k) + i] = p[k][i];
    }
  }
  double theta[4], grad[48];
  double* const dest[4] = {grad, grad + 12, grad + 24, grad + 36};
  ASSERT_TRUE(hinge_angles4(x.data(), nodes.data(), theta, dest));
  for (int bad = 0; bad < 4; ++bad) {
    std::vector<double> y = x;  // wing c of hinge `bad` onto a: a zero-area triangle
    for (int i = 0; i < 3; ++i) y[3 * (4 * bad + 2) + i] = y[3 * (4 * bad) + i];
    EXPECT_FALSE(hinge_angles4(y.data(), nodes.data(), theta, dest)) << "hinge " << bad;
    y = x;  // a zero-length edge
    for (int i = 0; i < 3; ++i) y[3 * (4 * bad + 1) + i] = y[3 * (4 * bad) + i];
    EXPECT_FALSE(hinge_angles4(y.data(), nodes.data(), theta, nullptr)) << "hinge " << bad;
    y = x;
    y[3 * (4 * bad + 3) + 1] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(hinge_angles4(y.data(), nodes.data(), theta, dest)) << "hinge " << bad;
    y = x;
    y[3 * (4 * bad) + 2] = std::numeric_limits<double>::infinity();
    EXPECT_FALSE(hinge_angles4(y.data(), nodes.data(), theta, dest)) << "hinge " << bad;
  }
}
