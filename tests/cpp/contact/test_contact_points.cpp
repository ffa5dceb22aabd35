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

namespace {

// Checks that `edges` index rows of P, have positive length at most `spacing` (1e-12
// slack) and lie on the shape's edge set as judged by `on_edge` at 11 points each; returns
// their total length, m.
template <class OnEdge>
double check_chords(const Points& P, const Eigen::MatrixX2i& edges, double spacing, OnEdge on_edge) {
  double total = 0.0;
  for (Eigen::Index q = 0; q < edges.rows(); ++q) {
    EXPECT_GE(edges(q, 0), 0);
    EXPECT_LT(edges(q, 1), P.rows());
    const Eigen::Vector3d a = P.row(edges(q, 0)).transpose(), b = P.row(edges(q, 1)).transpose();
    const double L = (b - a).norm();
    EXPECT_GT(L, 0.0) << "edge " << q;
    EXPECT_LE(L, spacing * (1 + 1e-12)) << "edge " << q;
    total += L;
    for (int k = 0; k <= 10; ++k) EXPECT_TRUE(on_edge(a + (b - a) * (k / 10.0))) << "edge " << q;
  }
  return total;
}

}  // namespace

TEST(ContactPoints, CylinderRimChordsCloseEachRim) {
  // Each rim is a closed polygon of its samples: every sample is the end of exactly two
  // chords, every chord lies in a rim plane inside the rim circle (a chord sags inwards by
  // at most r (1 - cos(pi / n))), and the perimeter is that of a regular n-gon.
  const Cylinder c{0.4, 0.01};
  const double spacing = 0.007;
  const ContactFeatures f = contact_features_S(c, spacing);
  ASSERT_EQ(f.points.rows(), contact_points_S(c, spacing).rows());
  ASSERT_EQ(f.edges.rows(), f.points.rows());
  const int n = static_cast<int>(f.points.rows() / 2);
  const double sag = c.radius_m * (1 - std::cos(M_PI / n));
  const double total = check_chords(f.points, f.edges, spacing, [&](const Eigen::Vector3d& p) {
    const double r = std::hypot(p.x(), p.z());
    return std::abs(std::abs(p.y()) - c.half_height_m) < 1e-12 && r <= c.radius_m + 1e-12 &&
           r >= c.radius_m - sag - 1e-12;
  });
  EXPECT_NEAR(total, 2 * 2 * n * c.radius_m * std::sin(M_PI / n), 1e-12);
  std::vector<int> uses(static_cast<size_t>(f.points.rows()), 0);
  for (Eigen::Index q = 0; q < f.edges.rows(); ++q) ++uses[f.edges(q, 0)], ++uses[f.edges(q, 1)];
  for (int u : uses) EXPECT_EQ(u, 2);
}

TEST(ContactPoints, BoxEdgeChainsJoinTheCorners) {
  // The 12 edges are chains of chords from corner to corner: the chords lie on the box's
  // edges, their total length is the sum of the 12 edge lengths, the 8 corners (rows 0-7,
  // signs 4 bx + 2 by + bz) end 3 chords each and every other sample 2.
  const Box b{Eigen::Vector3d(0.5, 0.02, 0.3)};
  const double spacing = 0.01;
  const ContactFeatures f = contact_features_S(b, spacing);
  const Eigen::Vector3d h = b.half_extents_m;
  for (int k = 0; k < 8; ++k)
    EXPECT_EQ(f.points.row(k), Eigen::RowVector3d((k & 4 ? 1 : -1) * h.x(), (k & 2 ? 1 : -1) * h.y(),
                                                  (k & 1 ? 1 : -1) * h.z()));
  const double total = check_chords(f.points, f.edges, spacing, [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.cwiseAbs() - h;
    int at = 0;
    for (int d = 0; d < 3; ++d) at += std::abs(q(d)) < 1e-12;
    return q.maxCoeff() <= 1e-12 && at >= 2;
  });
  EXPECT_NEAR(total, 8 * h.sum(), 1e-12);
  std::vector<int> uses(static_cast<size_t>(f.points.rows()), 0);
  for (Eigen::Index q = 0; q < f.edges.rows(); ++q) ++uses[f.edges(q, 0)], ++uses[f.edges(q, 1)];
  for (size_t k = 0; k < uses.size(); ++k) EXPECT_EQ(uses[k], k < 8 ? 3 : 2) << "point " << k;
}
