// Tests of the additive CCD along linear steps: two triangles passing through each other in
// one step, a tangential slide at constant distance, random steps of two small sheets checked
// against a dense sampling of the path with brute-force distances, and input refusal.
#include "fabricdrape/collision/ccd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"
#include "support/crumpled_sheets.hpp"

using namespace fabricdrape;
using Eigen::Vector3d;

namespace {

// Brute-force minimum distance over all non-adjacent pairs (no broad phase).
double min_distance(const ClothMesh& m, const Eigen::VectorXd& x) {
  const auto X = [&](int i) { return Vector3d(x.segment<3>(3 * i)); };
  const auto& F = m.triangles();
  const auto& E = m.edges();
  double best = 1e300;
  for (int v = 0; v < m.num_nodes(); ++v)
    for (int f = 0; f < m.num_triangles(); ++f)
      if (F(f, 0) != v && F(f, 1) != v && F(f, 2) != v)
        best = std::min(best, point_triangle_distance2(X(v), X(F(f, 0)), X(F(f, 1)), X(F(f, 2))));
  for (int a = 0; a < m.num_edges(); ++a)
    for (int b = a + 1; b < m.num_edges(); ++b)
      if (E(a, 0) != E(b, 0) && E(a, 0) != E(b, 1) && E(a, 1) != E(b, 0) && E(a, 1) != E(b, 1))
        best = std::min(best, edge_edge_distance2(X(E(a, 0)), X(E(a, 1)), X(E(b, 0)), X(E(b, 1))));
  return std::sqrt(best);
}

// Every (node, triangle) and (edge a, edge b), a < b, pair of m: CCD candidates without a
// broad phase (pairs sharing a node included; the CCD skips them).
void all_pairs(const ClothMesh& m, std::vector<std::array<int, 2>>& pt,
               std::vector<std::array<int, 2>>& ee) {
  for (int v = 0; v < m.num_nodes(); ++v)
    for (int f = 0; f < m.num_triangles(); ++f) pt.push_back({v, f});
  for (int e = 0; e < m.num_edges(); ++e)
    for (int g = e + 1; g < m.num_edges(); ++g) ee.push_back({e, g});
}

// A start of test::two_sheets(a, b): sheet a flat at y = 0 (0.5 mm noise), sheet b parallel
// above it at a random height of 2-6 mm (0.3 mm noise), offset by 5 mm in x and z.
Eigen::VectorXd parallel_sheets_start(const ClothMesh& a, const ClothMesh& b, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1), H(0.002, 0.006);
  Eigen::VectorXd x0(3 * (a.num_nodes() + b.num_nodes()));
  for (int i = 0; i < a.num_nodes(); ++i)
    x0.segment<3>(3 * i) = Vector3d(a.pattern_uv_m()(i, 0), 0.0005 * U(rng), a.pattern_uv_m()(i, 1));
  const double y = H(rng);
  for (int i = 0; i < b.num_nodes(); ++i)
    x0.segment<3>(3 * (a.num_nodes() + i)) =
        Vector3d(0.005 + b.pattern_uv_m()(i, 0), y + 0.0003 * U(rng), 0.005 + b.pattern_uv_m()(i, 1));
  return x0;
}

}  // namespace

TEST(Ccd, TrianglesPassingThroughEachOther) {
  // Triangle B (node 3-5) drops from 5 mm above triangle A to 5 mm below it in one step
  // (with a small tilt and lateral shift). xi = 1 mm. Exact first contact at distance xi is
  // at t = 0.4 for the flat part; additive CCD stops when the gap is 10 % of the initial
  // one: t in [0.3, 0.4], and the state at t is separated by > xi (brute force).
  const ClothMesh m = test::two_triangles(0.02);
  Eigen::VectorXd x0(18), x1(18);
  x0 << 0, 0, 0, 0.02, 0, 0, 0, 0, 0.02,            // A in y = 0
      0.004, 0.005, 0.003, 0.014, 0.005, 0.004, 0.005, 0.005, 0.013;  // B 5 mm above
  x1 = x0;
  for (int i = 3; i < 6; ++i) {
    x1[3 * i + 1] -= 0.010;
    x1[3 * i] += 0.001;
  }
  const double xi = 1e-3;
  const double t = max_safe_fraction(m, x0, x1, xi);
  EXPECT_LT(t, 1.0);
  EXPECT_GE(t, 0.3);
  EXPECT_LE(t, 0.4);
  const Eigen::VectorXd xt = x0 + t * (x1 - x0);
  EXPECT_GT(min_distance(m, xt), xi);
  std::cout << "[ measured ] pass-through: t = " << t << ", distance at t "
            << min_distance(m, xt) * 1e3 << " mm\n";
  // Eta 0.5 is more cautious (stops at 50 % of the initial gap, exact time 0.2 there).
  CcdOptions o;
  o.conservative_rescaling = 0.5;
  const double t5 = max_safe_fraction(m, x0, x1, xi, o);
  EXPECT_LE(t5, 0.21);
  EXPECT_GT(min_distance(m, x0 + t5 * (x1 - x0)), xi);
}

TEST(Ccd, TangentialSlideAtConstantDistance) {
  // A small sheet sliding 3 cm sideways 3 mm above a larger one (xi = 1 mm): fraction 1.
  const ClothMesh a = make_rectangle(0.1, 0.1, 6, 6), b = make_rectangle(0.03, 0.03, 4, 4);
  const ClothMesh m = test::two_sheets(a, b);
  Eigen::VectorXd x0(3 * m.num_nodes());
  for (int i = 0; i < a.num_nodes(); ++i)
    x0.segment<3>(3 * i) = Vector3d(a.pattern_uv_m()(i, 0), 0, a.pattern_uv_m()(i, 1));
  for (int i = 0; i < b.num_nodes(); ++i)
    x0.segment<3>(3 * (a.num_nodes() + i)) =
        Vector3d(0.021 + b.pattern_uv_m()(i, 0), 0.003, 0.033 + b.pattern_uv_m()(i, 1));
  Eigen::VectorXd x1 = x0;
  for (int i = a.num_nodes(); i < m.num_nodes(); ++i) {
    x1[3 * i] += 0.03;
    x1[3 * i + 2] += 0.01;
  }
  EXPECT_EQ(max_safe_fraction(m, x0, x1, 1e-3), 1.0);
  // No motion at all: fraction 1.
  EXPECT_EQ(max_safe_fraction(m, x0, x0, 1e-3), 1.0);
}

TEST(Ccd, RandomStepsAgainstDenseSampling) {
  // 40 random steps of a 3 x 3-node sheet (2 cm) over a 4 x 4-node sheet (3 cm): start
  // separated (random heights 2-6 mm, tilts), random displacements up to 1.5 cm per node.
  // Sampling [0, t] at 2000 points finds no pair closer than xi = 1 mm (brute force), and t
  // is never later than the first sampled violation on [0, 1].
  const ClothMesh a = make_rectangle(0.03, 0.03, 4, 4), b = make_rectangle(0.02, 0.02, 3, 3);
  const ClothMesh m = test::two_sheets(a, b);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> U(-1, 1), H(0.002, 0.006);
  const double xi = 1e-3;
  int cut = 0;
  double worst_ratio = 1.0;
  for (int trial = 0; trial < 40; ++trial) {
    Eigen::VectorXd x0(3 * m.num_nodes()), x1;
    for (int i = 0; i < a.num_nodes(); ++i)
      x0.segment<3>(3 * i) =
          Vector3d(a.pattern_uv_m()(i, 0), 0.0005 * U(rng), a.pattern_uv_m()(i, 1));
    const double y = H(rng), sx = 0.003 * U(rng), sz = 0.003 * U(rng);
    for (int i = 0; i < b.num_nodes(); ++i)
      x0.segment<3>(3 * (a.num_nodes() + i)) = Vector3d(
          0.005 + b.pattern_uv_m()(i, 0), y + sx * b.pattern_uv_m()(i, 0) / 0.02 + 0.0003 * U(rng),
          0.005 + b.pattern_uv_m()(i, 1) + sz);
    if (!(min_distance(m, x0) > xi)) continue;
    x1 = x0;
    for (int i = 0; i < m.num_nodes(); ++i)
      x1.segment<3>(3 * i) += 0.015 * Vector3d(U(rng), U(rng), U(rng));
    const double t = max_safe_fraction(m, x0, x1, xi);
    ASSERT_GT(t, 0.0);
    ASSERT_LE(t, 1.0);
    const int n = 2000;
    double first_violation = 2.0;
    for (int k = 0; k <= n; ++k) {
      const double s = double(k) / n;
      if (min_distance(m, x0 + s * (x1 - x0)) <= xi) {
        first_violation = s;
        break;
      }
    }
    EXPECT_LE(t, first_violation) << trial;
    for (int k = 0; k <= 200; ++k) {  // the path up to t itself, densely
      const double s = t * k / 200;
      EXPECT_GT(min_distance(m, x0 + s * (x1 - x0)), xi) << trial << " s " << s;
    }
    if (first_violation <= 1.0) {
      ++cut;
      worst_ratio = std::min(worst_ratio, t / first_violation);
    }
  }
  EXPECT_GT(cut, 5);  // enough steps actually collide for the test to mean something
  std::cout << "[ measured ] random CCD: " << cut << " colliding steps, smallest t / first "
            << "sampled violation = " << worst_ratio << "\n";
}

TEST(Ccd, BadInputsAreRefused) {
  const ClothMesh m = test::two_triangles(0.02);
  Eigen::VectorXd x0(18), x1(18);
  x0 << 0, 0, 0, 0.02, 0, 0, 0, 0, 0.02, 0.004, 0.0005, 0.003, 0.014, 0.0005, 0.004, 0.005,
      0.0005, 0.013;
  x1 = x0;
  EXPECT_THROW(max_safe_fraction(m, x0, x1, 1e-3), SimulationError);  // starts at 0.5 mm
  EXPECT_THROW(max_safe_fraction(m, x0, Eigen::VectorXd::Zero(3), -1.0), InvalidInput);
  x1[0] = std::nan("");
  try {
    CcdOptions o;
    o.conservative_rescaling = 1.0;
    max_safe_fraction(m, x0, x1, -1.0, o);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.violations().size(), 3u);
  }
}

TEST(Ccd, HelperThreadGivesTheSameFractionAndLimitingPair) {
  // The random steps above, with and without a helper thread for the edge-edge half, and
  // with and without a broad phase: the same t and the same limiting pair, bit for bit,
  // with both kinds of pair limiting in some steps.
  const ClothMesh a = make_rectangle(0.03, 0.03, 4, 4), b = make_rectangle(0.02, 0.02, 3, 3);
  const ClothMesh m = test::two_sheets(a, b);
  TaskPair lanes(2);
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> U(-1, 1);
  const double xi = 1e-3;
  int limited_by[2] = {0, 0};
  std::vector<std::array<int, 2>> all_pt, all_ee;  // every pair: candidates without a broad phase
  all_pairs(m, all_pt, all_ee);
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::VectorXd x0 = parallel_sheets_start(a, b, rng);
    if (!(min_distance(m, x0) > xi)) continue;
    Eigen::VectorXd x1 = x0;
    for (int i = 0; i < m.num_nodes(); ++i) x1.segment<3>(3 * i) += 0.015 * Vector3d(U(rng), U(rng), U(rng));
    CcdPair p1, p2, p3, p4;
    const double t1 = max_safe_fraction(m, x0, x1, xi, {}, &p1);
    const double t2 = max_safe_fraction(m, x0, x1, xi, {}, &p2, &lanes);
    const double t3 = max_safe_fraction(m, x0, x1, xi, all_pt, all_ee, {}, &p3);
    const double t4 = max_safe_fraction(m, x0, x1, xi, all_pt, all_ee, {}, &p4, &lanes);
    EXPECT_EQ(t1, t2) << trial;
    EXPECT_EQ(t3, t4) << trial;
    EXPECT_EQ(p1.edge_edge, p2.edge_edge) << trial;
    EXPECT_EQ(p1.nodes, p2.nodes) << trial;
    EXPECT_EQ(p3.edge_edge, p4.edge_edge) << trial;
    EXPECT_EQ(p3.nodes, p4.nodes) << trial;
    if (t1 < 1.0) ++limited_by[p1.edge_edge ? 1 : 0];
  }
  EXPECT_GT(limited_by[0], 2);  // point-triangle pairs limit some steps
  EXPECT_GT(limited_by[1], 2);  // and edge-edge pairs others
}

TEST(Ccd, SheetFractionIsTheMinimumOfThePairFractions) {
  // The sheet-level CCD over given pairs clears far pairs by their boxes and bounding
  // spheres without an exact distance, and traces the others with the running minimum as
  // its horizon. Neither may change the result: over random steps of the two sheets above,
  // with small and large motions (so that both far and near pairs occur), the CCD over all
  // pairs (no broad phase) equals bit for bit the minimum of every non-adjacent pair's own
  // fraction (point_triangle_safe_fraction and edge_edge_safe_fraction, which trace each
  // pair over the whole step). (The overload with a broad phase may give more: it skips
  // pairs whose swept boxes stay apart, which cannot come within xi but may still close to
  // a tenth of their gap.)
  const ClothMesh a = make_rectangle(0.03, 0.03, 4, 4), b = make_rectangle(0.02, 0.02, 3, 3);
  const ClothMesh m = test::two_sheets(a, b);
  const auto& F = m.triangles();
  const auto& E = m.edges();
  std::vector<std::array<int, 2>> all_pt, all_ee;
  all_pairs(m, all_pt, all_ee);
  std::mt19937 rng(5150);
  std::uniform_real_distribution<double> U(-1, 1);
  const double xi = 1e-3;
  int compared = 0, cut = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::VectorXd x0 = parallel_sheets_start(a, b, rng);
    if (!(min_distance(m, x0) > xi)) continue;
    const double reach = trial % 2 ? 0.015 : 0.002;  // large and small steps
    Eigen::VectorXd x1 = x0;
    for (int i = 0; i < m.num_nodes(); ++i) x1.segment<3>(3 * i) += reach * Vector3d(U(rng), U(rng), U(rng));
    double t_pairs = 1.0;
    const auto pair_fraction = [&](const int (&n)[4], bool ee) {
      Eigen::Matrix<double, 12, 1> p0, dp;
      for (int k = 0; k < 4; ++k) {
        p0.segment<3>(3 * k) = x0.segment<3>(3 * n[k]);
        dp.segment<3>(3 * k) = x1.segment<3>(3 * n[k]) - x0.segment<3>(3 * n[k]);
      }
      t_pairs = std::min(t_pairs, ee ? edge_edge_safe_fraction(p0, dp, xi)
                                     : point_triangle_safe_fraction(p0, dp, xi));
    };
    for (int v = 0; v < m.num_nodes(); ++v)
      for (int f = 0; f < m.num_triangles(); ++f)
        if (F(f, 0) != v && F(f, 1) != v && F(f, 2) != v) pair_fraction({v, F(f, 0), F(f, 1), F(f, 2)}, false);
    for (int e = 0; e < m.num_edges(); ++e)
      for (int g = e + 1; g < m.num_edges(); ++g)
        if (E(e, 0) != E(g, 0) && E(e, 0) != E(g, 1) && E(e, 1) != E(g, 0) && E(e, 1) != E(g, 1))
          pair_fraction({E(e, 0), E(e, 1), E(g, 0), E(g, 1)}, true);
    EXPECT_EQ(max_safe_fraction(m, x0, x1, xi, all_pt, all_ee), t_pairs) << trial;
    ++compared;
    if (t_pairs < 1.0) ++cut;
  }
  EXPECT_GE(compared, 30);
  EXPECT_GE(cut, 5);   // steps the CCD shortens
  EXPECT_LT(cut, compared);  // and steps it does not
}
