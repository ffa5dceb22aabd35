// Tests of the near part of the self-contact Verlet list (near_candidates.hpp): while it
// covers a state, the near pairs give the barrier and the CCD of a fresh broad phase; the
// displacement bound at its edge on two parallel triangles (inside it the left-out pair is
// still beyond reach, just outside it the pair has come within reach); refreshes without
// rebuilds; the same lists with a helper thread; bad input.
#include "fabricdrape/contact/near_candidates.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <random>

#include "fabricdrape/collision/ccd.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/self_contact.hpp"
#include "support/crumpled_sheets.hpp"
#include "support/fresh_barrier.hpp"

using namespace fabricdrape;

TEST(NearCandidates, NearPairsGiveTheFullListsBarrierWhileTheyCover) {
  // Two noisy layers at gap dhat / 2 (active pairs) under random moves of up to
  // 0.2 slack / sqrt 3 per coordinate (so 2 D <= 0.8 slack; plus, every other time, a common
  // translation of 10 slacks, which moves no pair): the near pairs, far fewer than the broad
  // phase's, give the value and gradient of a fresh broad phase, with neither a refresh nor
  // a rebuild. Moves of up to 0.7 slack per coordinate make the near list stale:
  // update_candidates() refreshes it, and it again matches.
  const SelfContactParameters P;
  const test::Crumpled c = test::crumpled(3, 0.3, P.thickness_m + 0.5 * P.dhat_m, 0.3e-3);
  const SelfContactBarrier B(c.mesh, c.mass);
  SelfContactCandidateCache cache;
  cache.margin_m = 20e-3;  // the Verlet list outlives every move below
  cache.near.slack_m = 0.3e-3;
  B.update_candidates(c.x, cache);
  ASSERT_EQ(cache.rebuilds, 1);
  ASSERT_EQ(cache.near.refreshes, 1);
  const size_t all = cache.candidates.point_triangle.size() + cache.candidates.edge_edge.size();
  const size_t near = cache.near.pairs.point_triangle.size() + cache.near.pairs.edge_edge.size();
  EXPECT_GT(near, 20u);
  EXPECT_LT(3 * near, all);  // the near list is much shorter
  const double reach = B.thickness_m() + B.dhat_m();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  const auto matches_fresh = [&](const Eigen::VectorXd& x) {
    const SelfContactCandidates fresh = test::expect_fresh_barrier(B, x, cache.near.pairs);
    std::vector<SelfContactKinematics> k1, k2;  // the same active pairs
    B.kinematics(x, cache.near.pairs, k1);
    B.kinematics(x, fresh, k2);
    EXPECT_EQ(k1.size(), k2.size());
  };
  int compared = 0;
  for (int k = 0; k < 30; ++k) {
    Eigen::VectorXd x = c.x;
    const Eigen::Vector3d shift =
        (k % 2 ? 10.0 * cache.near.slack_m : 0.0) * Eigen::Vector3d(U(rng), U(rng), U(rng));
    for (Eigen::Index i = 0; i < x.size(); ++i)
      x[i] += 0.2 * cache.near.slack_m / std::sqrt(3.0) * U(rng) + shift[i % 3];
    if (!B.admissible(x)) continue;
    ASSERT_TRUE(near_covers(cache.near, reach, x));
    B.update_candidates(x, cache);
    matches_fresh(x);
    ++compared;
  }
  EXPECT_GE(compared, 10);
  EXPECT_EQ(cache.near.refreshes, 1);
  EXPECT_EQ(cache.rebuilds, 1);
  int refreshed = 0;
  for (int k = 0; k < 20 && refreshed < 3; ++k) {
    Eigen::VectorXd x = c.x;
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.7 * cache.near.slack_m * U(rng);
    if (!B.admissible(x)) continue;
    ASSERT_FALSE(near_covers(cache.near, reach, x));
    const long before = cache.near.refreshes;
    B.update_candidates(x, cache);
    EXPECT_EQ(cache.near.refreshes, before + 1);
    EXPECT_TRUE(near_covers(cache.near, reach, x));
    matches_fresh(x);
    B.update_candidates(x, cache);  // the same positions again: nothing to redo
    EXPECT_EQ(cache.near.refreshes, before + 1);
    EXPECT_TRUE(cache.x_last_m == x);
    ++refreshed;
  }
  EXPECT_EQ(refreshed, 3);
  EXPECT_EQ(cache.rebuilds, 1);
}

TEST(NearCandidates, TheDisplacementBoundHoldsAtItsEdge) {
  // Triangle b over triangle a, parallel, at distance reach + slack + 10 um: no near pair.
  // Both moved towards each other by 0.49 slack (2 D = 0.98 slack < slack): still covered,
  // and their distance, reach + 0.02 slack + 10 um, is still beyond reach. By 0.51 slack
  // each: not covered (2 D = 1.02 slack), and rightly, for the distance is now
  // reach - 10 um; the refresh then lists the pairs that came within reach.
  const ClothMesh mesh = test::two_triangles(0.02);
  const Eigen::VectorXd mass = mesh.lumped_masses_kg({test::kCrumpledRho, test::kCrumpledRho});
  const SelfContactBarrier B(mesh, mass);
  const double reach = B.thickness_m() + B.dhat_m(), slack = 1e-3;
  const double h = reach + slack + 10e-6;
  Eigen::VectorXd x(18);
  x << 0, 0, 0, 0.02, 0, 0, 0, 0, 0.02,  // a, in the plane y = 0
      0.002, h, 0.002, 0.012, h, 0.002, 0.002, h, 0.012;  // b, over a's interior
  SelfContactCandidateCache cache;
  cache.margin_m = 10e-3;
  cache.near.slack_m = slack;
  B.update_candidates(x, cache);
  ASSERT_FALSE(cache.candidates.point_triangle.empty());
  EXPECT_TRUE(cache.near.pairs.point_triangle.empty());
  EXPECT_TRUE(cache.near.pairs.edge_edge.empty());
  const auto closer = [&](double by_m) {
    Eigen::VectorXd y = x;
    for (int i = 0; i < 3; ++i) {
      y[3 * i + 1] += by_m;
      y[3 * (3 + i) + 1] -= by_m;
    }
    return y;
  };
  const Eigen::VectorXd inside = closer(0.49 * slack), outside = closer(0.51 * slack);
  EXPECT_TRUE(near_covers(cache.near, reach, inside));
  EXPECT_GT(B.min_gap_m(inside), B.dhat_m());  // no pair within reach: right to list none
  EXPECT_FALSE(near_covers(cache.near, reach, outside));
  EXPECT_LT(B.min_gap_m(outside), B.dhat_m());  // a pair within reach: the list is stale
  EXPECT_TRUE(near_covers_path(cache.near, reach, x, inside));
  EXPECT_FALSE(near_covers_path(cache.near, reach, x, outside));
  // A slack raised after the refresh changes nothing until the next one: the pairs were
  // chosen with the old slack. A lowered one applies at once.
  cache.near.slack_m = 5.0 * slack;
  EXPECT_FALSE(near_covers(cache.near, reach, outside));
  EXPECT_FALSE(near_covers_path(cache.near, reach, x, outside));
  cache.near.slack_m = 0.5 * slack;
  EXPECT_FALSE(near_covers(cache.near, reach, inside));
  cache.near.slack_m = slack;
  B.update_candidates(outside, cache);
  EXPECT_EQ(cache.near.refreshes, 2);
  EXPECT_FALSE(cache.near.pairs.point_triangle.empty());
  // A pair between reach and reach + slack is listed: 0.3 slack closer on each side (still
  // covered), it is within reach.
  Eigen::VectorXd mid = x;
  for (int i = 3; i < 6; ++i) mid[3 * i + 1] = reach + 0.5 * slack;
  SelfContactCandidateCache at_mid;
  at_mid.margin_m = 10e-3;
  at_mid.near.slack_m = slack;
  B.update_candidates(mid, at_mid);
  EXPECT_EQ(at_mid.near.pairs.point_triangle.size(), 3u);  // b's nodes over a
  Eigen::VectorXd mid_closer = mid;
  for (int i = 0; i < 3; ++i) {
    mid_closer[3 * i + 1] += 0.3 * slack;
    mid_closer[3 * (3 + i) + 1] -= 0.3 * slack;
  }
  EXPECT_TRUE(near_covers(at_mid.near, reach, mid_closer));
  EXPECT_LT(B.min_gap_m(mid_closer), B.dhat_m());
}

TEST(NearCandidates, CcdOverNearPairsEqualsTheBroadPhaseCcd) {
  // Random steps of the crumpled layers, both ends within the near list's slack for one
  // centre (every coordinate within 0.2 slack / sqrt 3 of its place: 2 D <= 0.8 slack): the
  // CCD over the near pairs gives the broad-phase CCD's safe fraction exactly, including
  // steps it shortens.
  const SelfContactParameters P;
  const test::Crumpled c = test::crumpled(11, 0.3, P.thickness_m + 0.5 * P.dhat_m, 0.3e-3);
  const SelfContactBarrier B(c.mesh, c.mass);
  SelfContactCandidateCache cache;
  cache.margin_m = 20e-3;
  cache.near.slack_m = 2e-3;
  B.update_candidates(c.x, cache);
  const double reach = B.thickness_m() + B.dhat_m();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> U(-1, 1);
  int compared = 0, limited = 0;
  for (int k = 0; k < 40; ++k) {
    Eigen::VectorXd x0 = c.x, x1 = c.x;
    for (Eigen::Index i = 0; i < x0.size(); ++i) {
      if (k % 2) x0[i] += 0.02 * cache.near.slack_m / std::sqrt(3.0) * U(rng);
      x1[i] += 0.2 * cache.near.slack_m / std::sqrt(3.0) * U(rng);
    }
    if (!B.admissible(x0)) continue;
    ASSERT_TRUE(near_covers_path(cache.near, reach, x0, x1));
    const double t_full = max_safe_fraction(c.mesh, x0, x1, B.thickness_m());
    const double t_near = max_safe_fraction(c.mesh, x0, x1, B.thickness_m(),
                                            cache.near.pairs.point_triangle,
                                            cache.near.pairs.edge_edge);
    EXPECT_EQ(t_near, t_full);
    ++compared;
    if (t_full < 1.0) ++limited;
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(limited, 3);
}

TEST(NearCandidates, AHelperThreadGivesTheSameListsAndBadInputIsNamed) {
  const SelfContactParameters P;
  const test::Crumpled c = test::crumpled(5, 0.3, P.thickness_m + 0.5 * P.dhat_m, 0.3e-3);
  const SelfContactBarrier B(c.mesh, c.mass);
  SelfContactCandidates all;
  B.candidates(c.x, all, 5e-3);
  const double reach = B.thickness_m() + B.dhat_m();
  NearCandidates serial, parallel;
  TaskPair lanes(2);
  refresh_near(serial, all, B.triangles(), B.edges(), c.x, reach);
  refresh_near(parallel, all, B.triangles(), B.edges(), c.x, reach, &lanes);
  EXPECT_GT(serial.pairs.point_triangle.size(), 10u);
  EXPECT_GT(serial.pairs.edge_edge.size(), 10u);
  EXPECT_EQ(serial.pairs.point_triangle, parallel.pairs.point_triangle);
  EXPECT_EQ(serial.pairs.edge_edge, parallel.pairs.edge_edge);
  // Not covered: another reach, a non-finite or wrongly sized state, a list never refreshed.
  EXPECT_TRUE(near_covers(serial, reach, c.x));
  EXPECT_FALSE(near_covers(serial, 2 * reach, c.x));
  Eigen::VectorXd bad = c.x;
  bad[4] = std::nan("");
  EXPECT_FALSE(near_covers(serial, reach, bad));
  EXPECT_FALSE(near_covers_path(serial, reach, c.x, bad));
  EXPECT_FALSE(near_covers(serial, reach, c.x.head(c.x.size() - 3)));
  EXPECT_FALSE(near_covers(NearCandidates{}, reach, c.x));
  NearCandidates zero;
  zero.slack_m = 0.0;
  try {
    refresh_near(zero, all, B.triangles(), B.edges(), c.x, reach);
    FAIL() << "slack 0 accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("slack_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(refresh_near(serial, all, B.triangles(), B.edges(), c.x, -1.0), InvalidInput);
}

TEST(NearCandidates, TheNearListsOrderDoesNotDependOnTheBroadPhases) {
  // The near pairs come out sorted whatever the order of the broad-phase list they are taken
  // from (here reversed and shuffled), so that a Verlet list rebuilt at another time or with
  // another margin gives the same pairs in the same order, and the barrier's sums (hence
  // the trajectory) the same bits. The gradient from the reordered list is equal bit for bit.
  const SelfContactParameters P;
  const test::Crumpled c = test::crumpled(5, 0.3, P.thickness_m + 0.5 * P.dhat_m, 0.3e-3);
  const SelfContactBarrier B(c.mesh, c.mass);
  const double reach = B.thickness_m() + B.dhat_m();
  SelfContactCandidates all;
  B.candidates(c.x, all, 4e-3);
  NearCandidates a, b;
  refresh_near(a, all, c.mesh.triangles(), c.mesh.edges(), c.x, reach);
  SelfContactCandidates shuffled = all;
  std::reverse(shuffled.point_triangle.begin(), shuffled.point_triangle.end());
  std::mt19937 rng(2);
  std::shuffle(shuffled.edge_edge.begin(), shuffled.edge_edge.end(), rng);
  ASSERT_NE(shuffled.point_triangle, all.point_triangle);
  refresh_near(b, shuffled, c.mesh.triangles(), c.mesh.edges(), c.x, reach);
  EXPECT_GT(a.pairs.point_triangle.size() + a.pairs.edge_edge.size(), 20u);
  EXPECT_EQ(a.pairs.point_triangle, b.pairs.point_triangle);
  EXPECT_EQ(a.pairs.edge_edge, b.pairs.edge_edge);
  EXPECT_TRUE(std::is_sorted(a.pairs.point_triangle.begin(), a.pairs.point_triangle.end()));
  EXPECT_TRUE(std::is_sorted(a.pairs.edge_edge.begin(), a.pairs.edge_edge.end()));
  Eigen::VectorXd g1 = Eigen::VectorXd::Zero(c.x.size()), g2 = g1;
  B.add_gradient(c.x, a.pairs, g1);
  B.add_gradient(c.x, b.pairs, g2);
  EXPECT_GT(g1.norm(), 0.0);
  EXPECT_TRUE(g1 == g2);
}
