// PointGrid and SegmentGrid: every query box against a brute-force scan of the features
// (random points and segments of very different lengths, random boxes, a flat point set,
// zero-length segments, empty grids).
#include "fabricdrape/contact/feature_grid.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

using namespace fabricdrape;

namespace {

bool boxes_meet(const Eigen::Vector3d& alo, const Eigen::Vector3d& ahi, const Eigen::Vector3d& blo,
                const Eigen::Vector3d& bhi) {
  return (alo.array() <= bhi.array()).all() && (blo.array() <= ahi.array()).all();
}

}  // namespace

TEST(FeatureGrid, QueriesMatchBruteForce) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1), U01(0, 1);
  for (double flat : {1.0, 0.0}) {  // a 3D cloud, then all points in the plane z = 0
    PointGrid::Points P(3000, 3);
    for (int i = 0; i < P.rows(); ++i) P.row(i) << 0.5 * U(rng), 0.3 * U(rng), flat * 0.2 * U(rng);
    Eigen::MatrixX2i E(2000, 2);
    for (int q = 0; q < E.rows(); ++q) {
      E(q, 0) = static_cast<int>(U01(rng) * (P.rows() - 1));
      // mostly short segments (neighbouring rows are random: long ones too), some of zero length
      E(q, 1) = q % 97 == 0 ? E(q, 0) : static_cast<int>(U01(rng) * (P.rows() - 1));
    }
    const PointGrid pg(P, 0.01);
    const SegmentGrid sg(P, E, 0.0);
    std::vector<int> seen(static_cast<size_t>(E.rows()), -1);
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d c(0.6 * U(rng), 0.4 * U(rng), 0.3 * U(rng));
      const Eigen::Vector3d r = 0.1 * Eigen::Vector3d(U01(rng), U01(rng), U01(rng));
      const Eigen::Vector3d lo = c - r, hi = c + r;
      std::set<int> got, want;
      pg.for_each_in_box(lo, hi, [&](int i) { EXPECT_TRUE(got.insert(i).second) << "twice: " << i; });
      for (int i = 0; i < P.rows(); ++i)
        if (boxes_meet(P.row(i).transpose(), P.row(i).transpose(), lo, hi)) want.insert(i);
      EXPECT_EQ(got, want);
      got.clear();
      want.clear();
      sg.for_each_in_box(lo, hi, seen, k, [&](int q) { EXPECT_TRUE(got.insert(q).second) << "twice: " << q; });
      for (int q = 0; q < E.rows(); ++q) {
        const Eigen::Vector3d a = P.row(E(q, 0)).transpose(), b = P.row(E(q, 1)).transpose();
        if (a != b && boxes_meet(a.cwiseMin(b), a.cwiseMax(b), lo, hi)) want.insert(q);
      }
      EXPECT_EQ(got, want);
    }
  }
  std::vector<int> seen;
  int calls = 0;
  PointGrid().for_each_in_box(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1), [&](int) { ++calls; });
  SegmentGrid().for_each_in_box(Eigen::Vector3d::Constant(-1), Eigen::Vector3d::Constant(1), seen, 0,
                                [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}
