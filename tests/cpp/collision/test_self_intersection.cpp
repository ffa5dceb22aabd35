// Tests of the exact self-intersection count: a flat sheet (0), two crossing triangles (1),
// triangles sharing one node (through: 1, touching only at the node: 0), triangles sharing an
// edge (excluded), a strip looped so that one quad pierces another (3 pairs, derived in the test).
#include "fabricdrape/collision/self_intersection.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fabricdrape/common/error.hpp"

using namespace fabricdrape;

TEST(SelfIntersection, FlatSheetHasNone) {
  const ClothMesh m = make_rectangle(0.49, 0.49, 50, 50);
  Eigen::VectorXd x(3 * m.num_nodes());
  for (int i = 0; i < m.num_nodes(); ++i)
    x.segment<3>(3 * i) = Eigen::Vector3d(m.pattern_uv_m()(i, 0), 0.3, m.pattern_uv_m()(i, 1));
  EXPECT_EQ(count_self_intersections(m, x), 0);
  // Gently waved (no fold): still none.
  for (int i = 0; i < m.num_nodes(); ++i) x[3 * i + 1] = 0.02 * std::sin(20 * x[3 * i]);
  EXPECT_EQ(count_self_intersections(m, x), 0);
}

TEST(SelfIntersection, TwoCrossingTrianglesAndSharedNode) {
  Eigen::MatrixX3d V(6, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0,  // in z = 0
      0.2, 0.2, -0.5, 0.3, 0.2, 0.5, 0.25, 0.6, 0.4;  // through it
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 3, 4, 5;
  EXPECT_EQ(count_self_intersections(V, F), 1);
  V.row(3) << 0.2, 0.2, 0.1;  // lifted off: all of triangle 2 above z = 0
  EXPECT_EQ(count_self_intersections(V, F), 0);
  // Sharing node 0: the second triangle (0, 4, 5) dips through the first one -> 1.
  Eigen::MatrixX3d W(5, 3);
  W << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.6, 0.2, -0.3, 0.2, 0.6, 0.3;
  Eigen::MatrixX3i G(2, 3);
  G << 0, 1, 2, 0, 3, 4;
  EXPECT_EQ(count_self_intersections(W, G), 1);
  // Sharing node 0 but entirely above z = 0 apart from it (a fold at a node) -> 0.
  W.row(3) << 0.6, 0.2, 0.3;
  EXPECT_EQ(count_self_intersections(W, G), 0);
  // Sharing an edge: excluded even when folded flat onto each other.
  Eigen::MatrixX3d U(4, 3);
  U << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.2, 0;
  Eigen::MatrixX3i H(2, 3);
  H << 0, 1, 2, 0, 1, 3;
  EXPECT_EQ(count_self_intersections(U, H), 0);
  // Bad index refused.
  H(1, 2) = 7;
  EXPECT_THROW(count_self_intersections(U, H), InvalidInput);
}

TEST(SelfIntersection, LoopedStripPiercesItself) {
  // A strip of 6 quads (7 x 2 nodes, 1 cm, alternating diagonals). In the (x, y) plane the
  // node columns i = 0..6 sit at x = 0, 1, 2, 3 (y = 0, flat), (4, 1), (3, 2), (1.2, -1) cm:
  // the last quad (columns 5-6) comes down through the flat quad of columns 1-2, crossing
  // y = 0 along x = 1.8 cm (2/3 of the way from column 5), z in [0, 1] cm. Flat quad 1 (odd:
  // diagonal from (x 2, z 0) to (x 1, z 1)) splits that line at z = 0.2: triangle (a b c) holds
  // z in [0, 0.2], (b d c) [0.2, 1]. The piercing quad 5 (odd: diagonal from column 6, z 0 to
  // column 5, z 1) splits it at z = 1/3: (a b c) [0, 1/3], (b d c) [1/3, 1]. Overlapping
  // pieces: [0, 0.2] x [0, 1/3], [0.2, 1] x [0, 1/3], [0.2, 1] x [1/3, 1]: 3 pairs.
  const ClothMesh m = make_rectangle(0.06, 0.01, 7, 2);
  const double cx[7] = {0, 1, 2, 3, 4, 3, 1.2}, cy[7] = {0, 0, 0, 0, 1, 2, -1};
  Eigen::VectorXd x(3 * m.num_nodes());
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 7; ++i)
      x.segment<3>(3 * (j * 7 + i)) = 0.01 * Eigen::Vector3d(cx[i], cy[i], j);
  const auto pairs = [&] {
    Eigen::MatrixX3d V(m.num_nodes(), 3);
    for (int i = 0; i < m.num_nodes(); ++i) V.row(i) = x.segment<3>(3 * i).transpose();
    return self_intersecting_triangle_pairs(V, m.triangles());
  }();
  EXPECT_EQ(pairs.size(), 3u);
  for (const auto& [f, g] : pairs) {  // flat quad 1 = triangles 2, 3; quad 5 = triangles 10, 11
    EXPECT_TRUE(f == 2 || f == 3) << f;
    EXPECT_TRUE(g == 10 || g == 11) << g;
  }
  EXPECT_EQ(count_self_intersections(m, x), 3);
  // Column 6 moved above the flat part (y = +0.5 cm): the loop no longer pierces -> 0.
  for (int j = 0; j < 2; ++j) x[3 * (j * 7 + 6) + 1] = 0.005;
  EXPECT_EQ(count_self_intersections(m, x), 0);
}
