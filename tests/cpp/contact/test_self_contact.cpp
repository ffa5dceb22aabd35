// Tests of the cloth self-contact barrier: central finite differences of the full energy's
// gradient and Hessian on a randomly crumpled two-layer cloth (with near-parallel edges in the
// mollifier's band), PSD projection, refusal of inadmissible states, pair exclusion and
// broad-phase completeness against brute force, the resting gap of a sheet on a sheet under
// gravity against an independent count of its active pairs, and timings at 50 x 50.
#include "fabricdrape/contact/self_contact.hpp"

#include "fabricdrape/collision/ccd.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>
#include <set>

#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/collision/self_intersection.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/fd_check.hpp"
#include "support/crumpled_sheets.hpp"
#include "support/fresh_barrier.hpp"

using namespace fabricdrape;
using test::Crumpled;
using test::crumpled;
using test::place;
using test::two_sheets;

using test::dense_hessian;  // support/fd_check.hpp
using test::gradient;

namespace {
// A finely meshed (2 mm) randomly crumpled single sheet with a small thickness, so that many
// pairs of its own neighbourhood come within the barrier's support.
struct FineCrumpledSheet {
  ClothMesh mesh;
  Eigen::VectorXd x;
  SelfContactParameters params;
};
FineCrumpledSheet fine_crumpled_sheet() {
  FineCrumpledSheet c{make_rectangle(0.012, 0.012, 7, 7), Eigen::VectorXd(), {}};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  c.x.resize(3 * c.mesh.num_nodes());
  place(c.mesh, 0, 0, 0, 0, c.x);
  for (int i = 0; i < c.mesh.num_nodes(); ++i) c.x[3 * i + 1] += 0.4e-3 * U(rng);
  c.params.thickness_m = 0.2e-3;
  c.params.dhat_m = 1.5e-3;
  return c;
}
}  // namespace

TEST(SelfContact, GradientAndHessianFiniteDifferencesCrumpled) {
  // Two noisy layers 1.5 mm apart (gap 0.5 mm = dhat/2, noise +-0.3 mm) at three rotations:
  // 0.3 rad (generic crossings), 0.02 rad (sin^2 = 4e-4 < 1e-3: parallel families inside the
  // mollifier's band) and 0 (exactly parallel families). Step h = 1e-8 m (gaps >= 2e-4 m),
  // per node relative tolerance 1e-5 against the node's gradient norm and Hessian rows
  // (floored at 1e-4 of the largest, a roundoff floor as in test_contact_barrier.cpp).
  const SelfContactParameters P;
  for (double angle : {0.3, 0.02, 0.0}) {
    const Crumpled c = crumpled(3, angle, P.thickness_m + 0.5e-3, 0.3e-3);
    const SelfContactBarrier B(c.mesh, c.mass);
    ASSERT_TRUE(B.admissible(c.x));
    std::vector<SelfContactPair> pairs;
    B.active_pairs(c.x, pairs);
    int ee = 0, ee_moll = 0, pt = 0;
    for (const auto& p : pairs) {
      (p.edge_edge ? ee : pt)++;
      if (p.edge_edge && p.mollifier < 1.0) ee_moll++;
    }
    ASSERT_GT(pt, 10);
    ASSERT_GT(ee, 10);
    if (angle == 0.02) ASSERT_GT(ee_moll, 0);  // the mollifier's derivatives are exercised
    // fd_errors: the worst node's errors, each node against its own norms (support/fd_check.hpp)
    const test::FdError e = test::fd_errors(B, c.x, 1e-8);
    const double worst_g = e.grad, worst_H = e.hess;
    EXPECT_LE(worst_g, 1e-5) << "angle " << angle;
    EXPECT_LE(worst_H, 1e-5) << "angle " << angle;
    const Eigen::MatrixXd H = dense_hessian(B, c.x, false);
    // Symmetric, and the projected Hessian is PSD (smallest eigenvalue >= -1e-9 of largest).
    EXPECT_LE((H - H.transpose()).norm(), 1e-12 * H.norm());
    const Eigen::MatrixXd Hp = dense_hessian(B, c.x, true);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hp);
    EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9 * es.eigenvalues().maxCoeff());
    std::cout << "[ measured ] angle " << angle << ": " << pt << " PT + " << ee << " EE pairs ("
              << ee_moll << " mollified), max rel. FD error gradient " << worst_g
              << ", Hessian " << worst_H << "\n";
  }
}

TEST(SelfContact, InadmissibleStatesAreRefused) {
  const SelfContactParameters P;
  Crumpled c = crumpled(5, 0.3, P.thickness_m + 0.5e-3, 0.0);
  const SelfContactBarrier B(c.mesh, c.mass);
  ASSERT_TRUE(B.admissible(c.x));
  EXPECT_NEAR(B.min_gap_m(c.x), 0.5e-3, 1e-12);  // flat layers: the gap is the separation
  EXPECT_TRUE(std::isfinite(B.value(c.x)));
  // Upper sheet lowered to a separation of 0.9 mm < thickness 1 mm: every pair has gap < 0.
  Eigen::VectorXd y = c.x;
  for (int i = 25; i < c.mesh.num_nodes(); ++i) y[3 * i + 1] = 0.9e-3;
  EXPECT_FALSE(B.admissible(y));
  EXPECT_EQ(B.value(y), std::numeric_limits<double>::infinity());
  EXPECT_NEAR(B.min_gap_m(y), -0.1e-3, 1e-12);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(y.size());
  EXPECT_THROW(B.add_gradient(y, g), SimulationError);
  Triplets t;
  EXPECT_THROW(B.add_hessian(y, t, true), SimulationError);
  // Exactly at the thickness (gap 0) is refused too; NaN and wrong sizes likewise.
  for (int i = 25; i < c.mesh.num_nodes(); ++i) y[3 * i + 1] = P.thickness_m;
  EXPECT_FALSE(B.admissible(y));
  y = c.x;
  y[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(B.admissible(y));
  EXPECT_EQ(B.value(y), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(B.min_gap_m(y)));
  EXPECT_THROW(B.add_gradient(y, g), InvalidInput);
  EXPECT_THROW(B.value(Eigen::VectorXd::Zero(5)), InvalidInput);
  // Bad parameters: all violations in one message.
  SelfContactParameters bad;
  bad.dhat_m = 0;
  bad.thickness_m = -1;
  bad.rest_gap_fraction = 1.5;
  try {
    SelfContactBarrier(c.mesh, c.mass, bad);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 3u);
  }
  EXPECT_THROW(SelfContactBarrier(c.mesh, Eigen::VectorXd::Ones(3)), InvalidInput);
}

TEST(SelfContact, AdjacentPairsExcludedAndBroadPhaseComplete) {
  // A finely meshed (2 mm) randomly crumpled single sheet with a small thickness, so that
  // many pairs of its own neighbourhood come within the support: no active pair may share a
  // node, and the active set must equal the brute-force set of all non-adjacent pairs with
  // 0 < gap < dhat (every pair tested, no broad phase).
  const FineCrumpledSheet c = fine_crumpled_sheet();
  const ClothMesh& m = c.mesh;
  const Eigen::VectorXd& x = c.x;
  const SelfContactParameters& P = c.params;
  const SelfContactBarrier B(m, m.lumped_masses_kg({test::kCrumpledRho}), P);
  ASSERT_TRUE(B.admissible(x));
  std::vector<SelfContactPair> pairs;
  B.active_pairs(x, pairs);
  using Key = std::array<int, 5>;  // (kind, four nodes)
  std::set<Key> got;
  for (const auto& p : pairs) {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) EXPECT_NE(p.nodes[a], p.nodes[b]);
    got.insert({p.edge_edge ? 1 : 0, p.nodes[0], p.nodes[1], p.nodes[2], p.nodes[3]});
  }
  EXPECT_EQ(got.size(), pairs.size());  // no pair reported twice
  std::set<Key> want;
  const auto& F = m.triangles();
  const auto& E = m.edges();
  const auto X = [&](int i) { return Eigen::Vector3d(x.segment<3>(3 * i)); };
  const double lo = P.thickness_m, hi = P.thickness_m + P.dhat_m;
  for (int v = 0; v < m.num_nodes(); ++v)
    for (int f = 0; f < m.num_triangles(); ++f) {
      if (F(f, 0) == v || F(f, 1) == v || F(f, 2) == v) continue;
      const double d = std::sqrt(point_triangle_distance2(X(v), X(F(f, 0)), X(F(f, 1)), X(F(f, 2))));
      if (d > lo && d < hi) want.insert({0, v, F(f, 0), F(f, 1), F(f, 2)});
    }
  for (int a = 0; a < m.num_edges(); ++a)
    for (int b = a + 1; b < m.num_edges(); ++b) {
      if (E(a, 0) == E(b, 0) || E(a, 0) == E(b, 1) || E(a, 1) == E(b, 0) || E(a, 1) == E(b, 1))
        continue;
      const double d = std::sqrt(edge_edge_distance2(X(E(a, 0)), X(E(a, 1)), X(E(b, 0)), X(E(b, 1))));
      if (d > lo && d < hi) want.insert({1, E(a, 0), E(a, 1), E(b, 0), E(b, 1)});
    }
  EXPECT_GT(want.size(), 50u);  // the test means something
  EXPECT_EQ(got, want);
  std::cout << "[ measured ] crumpled 2 mm sheet: " << pairs.size() << " active pairs\n";
}

namespace {

// 2D helpers (x, z plane) for the independent count of the resting test.
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
bool segments_cross(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                    const Eigen::Vector2d& q1) {
  const double a = cross2(p1 - p0, q0 - p0), b = cross2(p1 - p0, q1 - p0);
  const double c = cross2(q1 - q0, p0 - q0), d = cross2(q1 - q0, p1 - q0);
  return a * b < 0 && c * d < 0;
}
bool inside_triangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                     const Eigen::Vector2d& c) {
  const double s0 = cross2(b - a, p - a), s1 = cross2(c - b, p - b), s2 = cross2(a - c, p - c);
  return (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
}

struct RestResult {
  double gap_pred, gap_meas, weight_ratio;
};

// An upper sheet (nu x nu nodes, spacing h) resting on a larger lower sheet (nl x nl), offset
// by (0.5 h, 0.2 h) from the lower grid so every node and edge of one sheet is >= 0.2 h from
// the other's lines. Measured: the separation at which the barrier's upward force on the upper
// nodes equals their weight (bisection on a rigid vertical translation). Predicted: from an
// independent 2D count of the active pairs (nodes inside a triangle of the other sheet, edges
// whose projections cross), each at the same distance = separation:
// kappa b'(gap) sum_k w_k = -M g.
RestResult rest_gap(int nl, int nu, double h) {
  const ClothMesh lower = make_rectangle((nl - 1) * h, (nl - 1) * h, nl, nl);
  const ClothMesh upper = make_rectangle((nu - 1) * h, (nu - 1) * h, nu, nu);
  const ClothMesh mesh = two_sheets(lower, upper);
  const Eigen::VectorXd mass = mesh.lumped_masses_kg({test::kCrumpledRho, test::kCrumpledRho});
  const SelfContactBarrier B(mesh, mass);
  const double th = B.thickness_m(), dhat = B.dhat_m(), grav = kStandardGravity_m_s2;
  const int n0 = lower.num_nodes();
  const double ox = ((nl - nu) / 2 + 0.5) * h, oz = ((nl - nu) / 2 + 0.2) * h;
  Eigen::VectorXd x(3 * mesh.num_nodes());
  place(lower, 0, 0, 0, 0, x);
  const auto at = [&](double sep) {
    place(upper, n0, ox, sep, oz, x);
    return x;
  };
  double M = 0;
  for (int i = n0; i < mesh.num_nodes(); ++i) M += mass[i];
  // Independent count.
  at(th + 0.5 * dhat);
  const auto P2 = [&](int i) { return Eigen::Vector2d(x[3 * i], x[3 * i + 2]); };
  const auto& F = mesh.triangles();
  const auto& E = mesh.edges();
  const auto sheet = [&](int i) { return i >= n0 ? 1 : 0; };
  double W = 0;
  for (int v = 0; v < mesh.num_nodes(); ++v)
    for (int f = 0; f < mesh.num_triangles(); ++f)
      if (sheet(F(f, 0)) != sheet(v) && inside_triangle(P2(v), P2(F(f, 0)), P2(F(f, 1)), P2(F(f, 2))))
        W += mass[v];
  for (int a = 0; a < mesh.num_edges(); ++a)
    for (int b = a + 1; b < mesh.num_edges(); ++b)
      if (sheet(E(a, 0)) != sheet(E(b, 0)) &&
          segments_cross(P2(E(a, 0)), P2(E(a, 1)), P2(E(b, 0)), P2(E(b, 1))))
        W += 0.25 * (mass[E(a, 0)] + mass[E(a, 1)] + mass[E(b, 0)] + mass[E(b, 1)]);
  // Predicted gap: bisection on kappa W |b'(g)| = M g (|b'| decreasing in g).
  double lo = 1e-9 * dhat, hi = dhat * (1 - 1e-12);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (-B.kappa_1_s2() * W * ipc_barrier_d1(mid, dhat) > M * grav ? lo : hi) = mid;
  }
  RestResult r;
  r.gap_pred = 0.5 * (lo + hi);
  r.weight_ratio = W / M;
  // Measured: upward barrier force on the upper nodes = -sum dE/dy.
  lo = 1e-6 * dhat;
  hi = dhat * (1 - 1e-9);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const Eigen::VectorXd g = gradient(B, at(th + mid));
    double up = 0;
    for (int i = n0; i < mesh.num_nodes(); ++i) up -= g[3 * i + 1];
    (up > M * grav ? lo : hi) = mid;
  }
  r.gap_meas = 0.5 * (lo + hi);
  return r;
}

}  // namespace

TEST(SelfContact, SheetRestingOnSheetSettlesAtPredictedGap) {
  // 4 x 4-node upper sheet (2 cm spacing) on a 7 x 7 lower sheet: measured vs predicted rest
  // gap within 1 % (only the vertical balance: every active pair's normal is vertical).
  const RestResult small = rest_gap(7, 4, 0.02);
  EXPECT_NEAR(small.gap_meas, small.gap_pred, 0.01 * small.gap_pred);
  // A larger upper sheet (12 x 12 nodes on 15 x 15): closer to the infinite-sheet value of the
  // header's derivation, weight ratio R -> 9, gap -> s* dhat = 0.5 mm. Boundary nodes carry
  // less mass and fewer crossings, so a 10 % band on the gap (R within 25 %).
  const RestResult big = rest_gap(15, 12, 0.02);
  EXPECT_NEAR(big.gap_meas, big.gap_pred, 0.01 * big.gap_pred);
  EXPECT_NEAR(big.weight_ratio, kSelfContactReferencePairWeight, 0.25 * 9);
  EXPECT_NEAR(big.gap_meas, 0.5e-3, 0.05e-3);
  std::cout << "[ measured ] rest gap 4x4 on 7x7: measured " << small.gap_meas * 1e3
            << " mm, predicted " << small.gap_pred * 1e3 << " mm (R = " << small.weight_ratio
            << "); 12x12 on 15x15: measured " << big.gap_meas * 1e3 << " mm, predicted "
            << big.gap_pred * 1e3 << " mm (R = " << big.weight_ratio << ")\n";
}

namespace {

// A 50 x 50 cloth of 1 cm spacing folded over itself: the lower half flat, a half-loop of
// radius 1.6 cm, and the upper half descending smoothly from the loop to a separation of
// thickness + dhat/2 over the lower half (nodes exactly above nodes).
Eigen::VectorXd folded_50(const ClothMesh& m, double sep) {
  const double uc = 0.22, a = 0.05, R = a / M_PI;
  Eigen::VectorXd x(3 * m.num_nodes());
  for (int i = 0; i < m.num_nodes(); ++i) {
    const double u = m.pattern_uv_m()(i, 0), v = m.pattern_uv_m()(i, 1);
    Eigen::Vector3d p;
    if (u <= uc) {
      p = {u, 0, v};
    } else if (u <= uc + a) {
      const double t = M_PI * (u - uc) / a;
      p = {uc + R * std::sin(t), R - R * std::cos(t), v};
    } else {
      const double s = u - uc - a, t = s / 0.05;
      p = {uc - s, sep + (2 * R - sep) * std::exp(-t * t), v};
    }
    x.segment<3>(3 * i) = p;
  }
  return x;
}

}  // namespace

TEST(SelfContact, TimingsFiftyByFifty) {
  // Timings (Release, one core) of candidates, value + gradient and Hessian (PSD-projected)
  // for a flat 50 x 50 sheet and the same sheet folded onto itself. Checks only that the
  // folded state is admissible and has contacts; the numbers are printed for the record.
  const ClothMesh m = make_rectangle(0.49, 0.49, 50, 50);
  ASSERT_EQ(m.num_triangles(), 4802);
  const SelfContactBarrier B(m, m.lumped_masses_kg({test::kCrumpledRho}));
  Eigen::VectorXd flat(3 * m.num_nodes());
  place(m, 0, 0, 0, 0, flat);
  const Eigen::VectorXd folded = folded_50(m, B.thickness_m() + 0.5 * B.dhat_m());
  for (const auto& [label, x] : {std::make_pair("flat", flat), std::make_pair("folded", folded)}) {
    ASSERT_TRUE(B.admissible(x)) << label;
    using clock = std::chrono::steady_clock;
    const int reps = 5;
    SelfContactCandidates c;
    auto t0 = clock::now();
    for (int r = 0; r < reps; ++r) B.candidates(x, c);
    auto t1 = clock::now();
    Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
    double E = 0;
    for (int r = 0; r < reps; ++r) {
      E = B.value(x, c);
      B.add_gradient(x, c, g);
    }
    auto t2 = clock::now();
    Triplets t;
    for (int r = 0; r < reps; ++r) {
      t.clear();
      B.add_hessian(x, c, t, true);
    }
    auto t3 = clock::now();
    std::vector<SelfContactPair> pairs;
    B.active_pairs(x, pairs);
    const auto ms = [&](auto a, auto b) {
      return std::chrono::duration<double, std::milli>(b - a).count() / reps;
    };
    std::cout << "[ measured ] 50x50 " << label << ": " << c.point_triangle.size() << " PT + "
              << c.edge_edge.size() << " EE candidates, " << pairs.size()
              << " active; candidates " << ms(t0, t1) << " ms, value+gradient " << ms(t1, t2)
              << " ms, Hessian " << ms(t2, t3) << " ms; E = " << E << " J\n";
    if (std::string(label) == "folded") {
      EXPECT_GT(pairs.size(), 1000u);
      EXPECT_EQ(count_self_intersections(m, x), 0);  // admissible here is also intersection-free
    }
    if (std::string(label) == "flat") EXPECT_EQ(pairs.size(), 0u);
  }
}

namespace {
// x with node 0 moved along x to half the reach short of the nearest node that the cache's
// order criterion holds apart from it (x_ref farther than reach + margin ahead along x): a
// move that closes an unlisted pair's gap, so covers() must be false.
Eigen::VectorXd closing_move(const SelfContactCandidateCache& cache, Eigen::VectorXd x) {
  const double T = cache.reach_m + cache.margin_m;
  int ahead = -1;
  for (int j = 1; 3 * j < x.size(); ++j) {
    const double du = cache.x_ref_m[3 * j] - cache.x_ref_m[0];
    if (du >= T && (ahead < 0 || du < cache.x_ref_m[3 * ahead] - cache.x_ref_m[0])) ahead = j;
  }
  EXPECT_GE(ahead, 0);
  x[0] = x[3 * ahead] - 0.5 * cache.reach_m;
  return x;
}
}  // namespace

TEST(SelfContact, CachedCandidatesGiveTheSameBarrierUntilRebuilt) {
  // The Verlet list: after random moves of up to margin/2 (or a tenth of it) per coordinate plus a common
  // translation of up to 10 margins (which moves no pair), and then after stretching the
  // sheet by 20 % along x on top of them (every x gap grows: the displacements span 20
  // margins, far beyond the older span test, yet no pair closes), the cached candidates
  // give the same value and gradient as a fresh broad phase (to round-off) with no rebuild;
  // moving one node along x to within reach of a node more than reach + margin ahead of it
  // triggers exactly one.
  Crumpled c = crumpled(3, 0.3, 1.5e-3, 3e-4);
  const SelfContactBarrier B(c.mesh, c.mass);
  SelfContactCandidateCache cache;
  cache.margin_m = 2e-3;
  B.update_candidates(c.x, cache);
  EXPECT_EQ(cache.rebuilds, 1);
  EXPECT_DOUBLE_EQ(cache.reach_m, B.thickness_m() + B.dhat_m());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  const double x_mid = 0.5 * (c.x(Eigen::seq(0, Eigen::last, 3)).maxCoeff() +
                              c.x(Eigen::seq(0, Eigen::last, 3)).minCoeff());
  int compared = 0, stretched = 0;
  for (int k = 0; k < 40; ++k) {
    Eigen::VectorXd x = c.x;
    const Eigen::Vector3d shift = (k % 2 ? 10.0 * cache.margin_m : 0.0) *
                                  Eigen::Vector3d(U(rng), U(rng), U(rng));
    const double noise = k % 4 < 2 ? 0.99 : 0.1;  // large noise makes most states inadmissible
    for (Eigen::Index i = 0; i < x.size(); ++i)
      x[i] += noise * 0.5 * cache.margin_m * U(rng) + shift[i % 3];
    const bool stretch = k >= 20;
    if (stretch)
      for (Eigen::Index i = 0; i < x.size(); i += 3) x[i] = x_mid + 1.2 * (x[i] - x_mid);
    if (!B.admissible(x)) continue;
    ASSERT_TRUE(covers(cache, x));
    B.update_candidates(x, cache);
    SelfContactCandidates fresh;
    B.candidates(x, fresh);
    Eigen::VectorXd g1 = Eigen::VectorXd::Zero(x.size()), g2 = g1;
    B.add_gradient(x, cache.candidates, g1);
    B.add_gradient(x, fresh, g2);
    EXPECT_GT(B.value(x, fresh), 0.0);  // pairs are active: the comparison is not empty
    EXPECT_NEAR(B.value(x, cache.candidates), B.value(x, fresh), 1e-12 * std::abs(B.value(x, fresh)));
    EXPECT_LE((g1 - g2).norm(), 1e-12 * g2.norm() + 1e-300);
    ++compared;
    if (stretch) ++stretched;
  }
  EXPECT_GE(stretched, 5);
  EXPECT_GE(compared, 10);
  EXPECT_EQ(cache.rebuilds, 1);
  const Eigen::VectorXd far = closing_move(cache, c.x);
  EXPECT_FALSE(covers(cache, far));
  B.update_candidates(far, cache);
  EXPECT_EQ(cache.rebuilds, 2);
  // A cache filled by hand (no sorted orders) falls back to the span test.
  SelfContactCandidateCache by_hand;
  by_hand.margin_m = 2e-3;
  by_hand.x_ref_m = c.x;
  Eigen::VectorXd moved = c.x;
  moved[0] += 0.99 * by_hand.margin_m;
  EXPECT_TRUE(covers(by_hand, moved));
  moved[0] += 0.02 * by_hand.margin_m;
  EXPECT_FALSE(covers(by_hand, moved));
  cache.margin_m = -1;
  EXPECT_THROW(B.update_candidates(far, cache), InvalidInput);
}

TEST(SelfContact, CcdOverCachedCandidatesEqualsTheBroadPhaseCcd) {
  // For steps whose both ends the cache covers, tracing only the Verlet candidates gives
  // exactly the broad-phase CCD's safe fraction (the candidates hold every pair within
  // thickness + dhat anywhere on the segment). Random steps of a crumpled sheet, some of
  // which close pairs (t < 1), none leaving the region; covers() is false beyond it.
  Crumpled c = crumpled(3, 0.3, 1.5e-3, 3e-4);
  const SelfContactBarrier B(c.mesh, c.mass);
  SelfContactCandidateCache cache;
  cache.margin_m = 3e-3;
  B.update_candidates(c.x, cache);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  int limited = 0, compared = 0;
  for (int k = 0; k < 30; ++k) {
    Eigen::VectorXd x0 = c.x, x1 = c.x;
    for (Eigen::Index i = 0; i < x0.size(); ++i) {
      if (k % 2) x0[i] += 0.02 * 0.5 * cache.margin_m * U(rng);
      x1[i] += 0.99 * 0.5 * cache.margin_m * U(rng);
    }
    if (!B.admissible(x0)) continue;
    ASSERT_TRUE(covers(cache, x0) && covers(cache, x1));
    const double t_full = max_safe_fraction(c.mesh, x0, x1, B.thickness_m());
    const double t_cand = max_safe_fraction(c.mesh, x0, x1, B.thickness_m(),
                                            cache.candidates.point_triangle,
                                            cache.candidates.edge_edge);
    EXPECT_EQ(t_cand, t_full);
    ++compared;
    if (t_full < 1.0) ++limited;
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(limited, 3);  // the comparison covers steps the CCD does shorten
  EXPECT_FALSE(covers(cache, closing_move(cache, c.x)));
  EXPECT_THROW(max_safe_fraction(c.mesh, c.x, c.x, B.thickness_m(), {{c.mesh.num_nodes(), 0}}, {}),
               InvalidInput);
}

namespace {
// Three flat 5 x 5 cm sheets (1 cm grid): A at y = 0, B resting on A (at `sep` above it,
// shifted by 3 mm and turned by 0.3 rad, so that their pairs are within reach) and C,
// 30 cm away along x, 10 cm above them. Nodes: A 0-35, B 36-71, C 72-107.
struct ThreeSheets {
  ClothMesh mesh;
  Eigen::VectorXd x, mass;
  int c0 = 72;  // C's first node
};
ThreeSheets three_sheets(double sep) {
  const ClothMesh s = make_rectangle(0.05, 0.05, 6, 6);
  ThreeSheets t{two_sheets(two_sheets(s, s), s), {}, {}};
  t.x.resize(3 * t.mesh.num_nodes());
  place(s, 0, 0, 0, 0, t.x);
  const double ca = std::cos(0.3), sa = std::sin(0.3);
  for (int i = 0; i < s.num_nodes(); ++i) {
    const double u = s.pattern_uv_m()(i, 0) - 0.025, v = s.pattern_uv_m()(i, 1) - 0.025;
    t.x.segment<3>(3 * (36 + i)) = Eigen::Vector3d(0.028 + ca * u - sa * v, sep, 0.028 + sa * u + ca * v);
  }
  place(s, 72, 0.3, 0.1, 0, t.x);
  t.mass = t.mesh.lumped_masses_kg({test::kCrumpledRho, test::kCrumpledRho});
  return t;
}
// C's nodes moved by d.
Eigen::VectorXd move_c(const ThreeSheets& t, Eigen::VectorXd x, const Eigen::Vector3d& d) {
  for (int i = t.c0; 3 * i < x.size(); ++i) x.segment<3>(3 * i) += d;
  return x;
}
// The scene with its barrier and a Verlet list built at its start (margin 2 mm).
struct ThreeSheetsList {
  SelfContactParameters P;
  ThreeSheets t = three_sheets(P.thickness_m + 0.5 * P.dhat_m);
  SelfContactBarrier B{t.mesh, t.mass};
  SelfContactCandidateCache cache;
  ThreeSheetsList() {
    cache.margin_m = 2e-3;
    B.update_candidates(t.x, cache);
  }
  // C laid on B, within reach of it: the list, made with C 10 cm away, has no pair of C's.
  Eigen::VectorXd c_on_b() const {
    return move_c(t, t.x, Eigen::Vector3d(-0.3 + 0.003, 2.0 * (P.thickness_m + 0.5 * P.dhat_m) - 0.1, 0.002));
  }
};
}  // namespace

TEST(SelfContact, FarApartNodesMayPassEachOtherWithoutARebuild) {
  // The "apart" refinement (self_contact.hpp). C drops from 10 cm above the resting pair A-B
  // to 10 cm below it while 25 cm away along x: every C node passes every A and B node in
  // height, which the plain order criterion forbids (a cache without its edges), but the
  // refinement allows, and the cached candidates give the fresh broad phase's barrier and
  // gradient (to round-off) at every such state, with random node noise of up to 0.1 margin
  // on top, while A and B are in contact. C moved over A instead (10 mm above it, within
  // reach of nothing but near in x and z) is refused by both.
  ThreeSheetsList s;
  const ThreeSheets& t = s.t;
  const SelfContactBarrier& B = s.B;
  SelfContactCandidateCache& cache = s.cache;
  ASSERT_EQ(cache.rebuilds, 1);
  SelfContactCandidateCache plain = cache;  // the same list without the refinement
  plain.edges.resize(0, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  int compared = 0;
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd x = move_c(t, t.x, Eigen::Vector3d(0.0, -0.1 - 0.01 * k, 0.0));
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += (k % 2 ? 0.1 : 0.0) * cache.margin_m * U(rng);
    if (!B.admissible(x)) continue;
    ASSERT_FALSE(covers(plain, x)) << k;
    ASSERT_TRUE(covers(cache, x)) << k;
    B.update_candidates(x, cache);
    test::expect_fresh_barrier(B, x, cache.near.pairs);  // A and B in contact: not empty
    ++compared;
  }
  EXPECT_GE(compared, 15);
  EXPECT_EQ(cache.rebuilds, 1);
  const Eigen::VectorXd over = move_c(t, t.x, Eigen::Vector3d(-0.3, -0.09, 0.0));
  EXPECT_FALSE(covers(cache, over));
  EXPECT_FALSE(covers(plain, over));
  // C laid on B: a cache that called this covered would miss C's pairs.
  const Eigen::VectorXd on_b = s.c_on_b();
  ASSERT_TRUE(B.admissible(on_b));
  SelfContactCandidates fresh;
  B.candidates(on_b, fresh);
  bool c_pair = false;
  for (const auto& pt : fresh.point_triangle) c_pair |= pt[0] >= t.c0 && t.mesh.triangles()(pt[1], 0) < t.c0;
  EXPECT_TRUE(c_pair);
  EXPECT_FALSE(covers(cache, on_b));
  B.update_candidates(on_b, cache);
  EXPECT_EQ(cache.rebuilds, 2);
}

TEST(SelfContact, TheListBeforeTheLastRebuildIsSwappedBackWhereItCovers) {
  // C laid on B forces a rebuild; C back 30 cm away, which the new list does not cover but
  // the one before does, gets the old list swapped back in instead of a rebuild, and C on B
  // again the new one. C on B shifted by 1 cm, which neither list covers, is rebuilt. At
  // each state the near pairs give the fresh broad phase's barrier and gradient (to
  // round-off; A and B are in contact throughout, C and B wherever C lies on B).
  ThreeSheetsList s;
  const SelfContactBarrier& B = s.B;
  SelfContactCandidateCache& cache = s.cache;
  ASSERT_TRUE(cache.previous.empty());
  const Eigen::VectorXd on_b = s.c_on_b();
  B.update_candidates(on_b, cache);
  ASSERT_EQ(cache.rebuilds, 2);
  ASSERT_EQ(cache.previous.size(), 1u);
  // C back 30 cm to the side, level with A: apart along x, which the new list does not
  // allow (C passes A and B along x within reach of them along z), but the first one does.
  const Eigen::VectorXd back = move_c(s.t, s.t.x, Eigen::Vector3d(0.0, -0.1, 0.0));
  ASSERT_FALSE(covers(cache, back));
  ASSERT_TRUE(covers(cache.previous.front(), back));
  B.update_candidates(back, cache);
  EXPECT_EQ(cache.rebuilds, 2);
  EXPECT_EQ(cache.swaps, 1);
  EXPECT_EQ(cache.x_ref_m, s.t.x);  // the first list's
  test::expect_fresh_barrier(B, back, cache.near.pairs);
  B.update_candidates(on_b, cache);
  EXPECT_EQ(cache.rebuilds, 2);
  EXPECT_EQ(cache.swaps, 2);
  EXPECT_EQ(cache.x_ref_m, on_b);
  test::expect_fresh_barrier(B, on_b, cache.near.pairs);
  const Eigen::VectorXd shifted = move_c(s.t, on_b, Eigen::Vector3d(0.01, 0.0, 0.01));
  ASSERT_TRUE(B.admissible(shifted));
  ASSERT_FALSE(covers(cache, shifted));
  ASSERT_FALSE(covers(cache.previous.front(), shifted));
  B.update_candidates(shifted, cache);
  EXPECT_EQ(cache.rebuilds, 3);
  EXPECT_EQ(cache.swaps, 2);
  EXPECT_EQ(cache.previous.front().x_ref_m, on_b);
  test::expect_fresh_barrier(B, shifted, cache.near.pairs);
}

TEST(SelfContact, CoversPathTracesTheSweptIntervals) {
  // Each end of a step may be covered through the refinement while the step between them is
  // not: C passing from below-right of the pair A-B to above-left of it crosses it on the
  // way (the broad-phase CCD stops it) although at both ends it is 25 cm from A and B along
  // one axis. covers_path() is then false; for C dropping straight down far to the side it
  // is true, and the cached CCD equals the broad phase's.
  const ThreeSheetsList s;
  const ThreeSheets& t = s.t;
  const SelfContactCandidateCache& cache = s.cache;
  const double th = s.B.thickness_m();
  const Eigen::VectorXd below = move_c(t, t.x, Eigen::Vector3d(0.0, -0.2, 0.0));
  const Eigen::VectorXd above_left = move_c(t, t.x, Eigen::Vector3d(-0.6, 0.0, 0.0));
  ASSERT_TRUE(covers(cache, below));
  ASSERT_TRUE(covers(cache, above_left));
  EXPECT_FALSE(covers_path(cache, below, above_left));
  EXPECT_LT(max_safe_fraction(t.mesh, below, above_left, th), 1.0);
  EXPECT_EQ(max_safe_fraction(t.mesh, below, above_left, th, cache.candidates.point_triangle,
                              cache.candidates.edge_edge),
            1.0);  // what tracing the list alone would have allowed
  EXPECT_TRUE(covers_path(cache, t.x, below));
  EXPECT_EQ(max_safe_fraction(t.mesh, t.x, below, th, cache.candidates.point_triangle,
                              cache.candidates.edge_edge),
            max_safe_fraction(t.mesh, t.x, below, th));
  EXPECT_TRUE(covers_path(cache, below, below) == covers(cache, below));
  // A step ending with C on B, within reach of pairs the list does not hold: refused
  // whichever end breaks the order.
  const Eigen::VectorXd on_b = s.c_on_b();
  EXPECT_FALSE(covers_path(cache, t.x, on_b));
  EXPECT_FALSE(covers_path(cache, on_b, t.x));
  // The same from 12.6 cm to its right and 3 mm higher, a start whose own coordinates keep
  // every order the swept cells ask for (C more than reach above B, more than T to its
  // right): only the step's end breaks the order.
  const Eigen::VectorXd beside = move_c(t, on_b, Eigen::Vector3d(0.126, 0.003, 0.0));
  ASSERT_TRUE(covers(cache, beside));
  EXPECT_FALSE(covers_path(cache, beside, on_b));
  EXPECT_FALSE(covers_path(cache, on_b, beside));
}

TEST(SelfContact, BroadPhaseWithAHelperThreadGivesTheSameCandidates) {
  // The crumpled sheet above: candidates() and update_candidates() with the edge-edge broad
  // phase on a helper thread give the same lists, in the same order.
  const FineCrumpledSheet c = fine_crumpled_sheet();
  const Eigen::VectorXd& x = c.x;
  const SelfContactBarrier B(c.mesh, c.mesh.lumped_masses_kg({test::kCrumpledRho}), c.params);
  TaskPair lanes(2);
  SelfContactCandidates serial, parallel;
  B.candidates(x, serial, 1e-3);
  B.candidates(x, parallel, 1e-3, &lanes);
  EXPECT_GT(serial.point_triangle.size(), 50u);
  EXPECT_GT(serial.edge_edge.size(), 50u);
  EXPECT_EQ(serial.point_triangle, parallel.point_triangle);
  EXPECT_EQ(serial.edge_edge, parallel.edge_edge);
  SelfContactCandidateCache c1, c2;
  B.update_candidates(x, c1);
  B.update_candidates(x, c2, &lanes);
  EXPECT_EQ(c1.candidates.point_triangle, c2.candidates.point_triangle);
  EXPECT_EQ(c1.candidates.edge_edge, c2.candidates.edge_edge);
  EXPECT_EQ(c2.rebuilds, 1);
}

TEST(SelfContact, KinematicsFromTheGradientAndHessianPassesEqualKinematics) {
  // The force and Jacobian evaluations take the pairs' kinematics from the gradient's and
  // the Hessian's pass over the candidates: the same pairs, in the same order, with the same
  // values as kinematics(), and the same gradient and Hessian as without.
  const FineCrumpledSheet c = fine_crumpled_sheet();
  const SelfContactBarrier B(c.mesh, c.mesh.lumped_masses_kg({test::kCrumpledRho}), c.params);
  SelfContactCandidates cand;
  B.candidates(c.x, cand);
  std::vector<SelfContactKinematics> ref, from_grad, from_hess;
  B.kinematics(c.x, cand, ref);
  ASSERT_GT(ref.size(), 20u);
  Eigen::VectorXd g1 = Eigen::VectorXd::Zero(c.x.size()), g2 = g1;
  B.add_gradient(c.x, cand, g1);
  B.add_gradient(c.x, cand, g2, &from_grad);
  EXPECT_EQ(g1, g2);
  Triplets h1, h2;
  B.add_hessian(c.x, cand, h1, true);
  B.add_hessian(c.x, cand, h2, true, &from_hess);
  ASSERT_EQ(h1.size(), h2.size());
  for (size_t i = 0; i < h1.size(); ++i) EXPECT_EQ(h1[i].value(), h2[i].value());
  for (const auto* got : {&from_grad, &from_hess}) {
    ASSERT_EQ(got->size(), ref.size());
    for (size_t i = 0; i < ref.size(); ++i) {
      EXPECT_EQ((*got)[i].nodes, ref[i].nodes);
      EXPECT_EQ((*got)[i].alpha, ref[i].alpha);
      EXPECT_EQ((*got)[i].normal, ref[i].normal);
      EXPECT_EQ((*got)[i].gap_m, ref[i].gap_m);
      EXPECT_EQ((*got)[i].weight_kg, ref[i].weight_kg);
      EXPECT_EQ((*got)[i].normal_force_N, ref[i].normal_force_N);
    }
  }
}
