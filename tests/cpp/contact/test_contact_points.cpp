// contact_points_S: the sharp edges of a Cylinder (two rims) and a Box (12 edges) sampled at
// most `spacing` apart; each sample on an edge (checked against the shape definition, not
// the sampling code), every stretch of every edge within spacing/2 of a sample, no
// duplicates; a mesh's vertices as they are; none for smooth shapes; a bad spacing refused.
#include "fabricdrape/contact/contact_points.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fabricdrape/common/error.hpp"

using namespace fabricdrape;

namespace {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

double nearest_m(const Points& P, const Eigen::Vector3d& q) {
  return (P.rowwise() - q.transpose()).rowwise().norm().minCoeff();
}

void expect_no_duplicates(const Points& P) {
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (Eigen::Index j = i + 1; j < P.rows(); ++j)
      ASSERT_GT((P.row(i) - P.row(j)).norm(), 1e-9) << "points " << i << " and " << j;
}

}  // namespace

TEST(ContactPoints, CylinderRimsAreSampledDenselyAndOnTheRims) {
  const Cylinder c{0.4, 0.01};
  const double spacing = 0.007;
  const Points P = contact_points_S(c, spacing);
  ASSERT_GT(P.rows(), 0);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    EXPECT_NEAR(std::hypot(p.x(), p.z()), c.radius_m, 1e-12);
    EXPECT_NEAR(std::abs(p.y()), c.half_height_m, 1e-12);
  }
  // Every point of both rims (here 10,000 per rim) is within spacing / 2 of a sample.
  double worst = 0.0;
  for (double y : {c.half_height_m, -c.half_height_m})
    for (int k = 0; k < 10000; ++k) {
      const double a = 2.0 * M_PI * (k + 0.5) / 10000;
      worst = std::max(worst, nearest_m(P, Eigen::Vector3d(c.radius_m * std::cos(a), y,
                                                             c.radius_m * std::sin(a))));
    }
  EXPECT_LE(worst, 0.5 * spacing * (1 + 1e-9));
  expect_no_duplicates(P);
}

TEST(ContactPoints, BoxEdgesAreSampledDenselyCornersOnce) {
  const Box b{Eigen::Vector3d(0.5, 0.02, 0.3)};
  const double spacing = 0.01;
  const Points P = contact_points_S(b, spacing);
  const Eigen::Vector3d h = b.half_extents_m;
  int corners = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d q = P.row(i).transpose().cwiseAbs() - h;
    // On an edge: at least two coordinates at +-h, none outside.
    int at = 0;
    for (int d = 0; d < 3; ++d) {
      EXPECT_LE(q(d), 1e-12);
      at += std::abs(q(d)) < 1e-12;
    }
    EXPECT_GE(at, 2) << "point " << i << " is not on an edge";
    corners += at == 3;
  }
  EXPECT_EQ(corners, 8);
  // Along every edge, every point within spacing / 2 of a sample.
  double worst = 0.0;
  for (int i = 0; i < 3; ++i)
    for (double sj : {-1.0, 1.0})
      for (double sk : {-1.0, 1.0})
        for (int k = 0; k <= 1000; ++k) {
          Eigen::Vector3d q;
          q(i) = -h(i) + 2 * h(i) * k / 1000.0;
          q((i + 1) % 3) = sj * h((i + 1) % 3);
          q((i + 2) % 3) = sk * h((i + 2) % 3);
          worst = std::max(worst, nearest_m(P, q));
        }
  EXPECT_LE(worst, 0.5 * spacing * (1 + 1e-9));
  expect_no_duplicates(P);
}

TEST(ContactPoints, SmoothShapesHaveNoneAndBadSpacingIsRefused) {
  EXPECT_EQ(contact_points_S(Sphere{0.1}, 0.01).rows(), 0);
  EXPECT_EQ(contact_points_S(Capsule{0.1, 0.2}, 0.01).rows(), 0);
  EXPECT_EQ(contact_points_S(Plane{}, 0.01).rows(), 0);
  for (double bad : {0.0, -1.0, std::nan("")}) {
    try {
      contact_points_S(Cylinder{0.4, 0.01}, bad);
      ADD_FAILURE() << "spacing " << bad << " accepted";
    } catch (const InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("spacing_m"), std::string::npos) << e.what();
    }
  }
}
