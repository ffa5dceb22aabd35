// Tests of the kept self-contact blocks: idle blocks come back as explicit zeros, a new
// block grows the set, too many idle blocks reset it, and the matrices add_outside_entries
// makes with the zeros equal those without, on a pattern that holds theirs.
#include "fabricdrape/sim/sticky_blocks.hpp"

#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <set>
#include <utility>

#include "fabricdrape/sim/outside_entries.hpp"

using namespace fabricdrape;

namespace {

// A full 3 x 3 block of value v at nodes (i, j).
void block(Triplets& t, int i, int j, double v) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) t.emplace_back(3 * i + r, 3 * j + c, v + r + 3 * c);
}

// The node blocks (min, max) the triplets touch, and whether each of their values is zero.
std::set<std::pair<int, int>> blocks_of(const Triplets& t, bool zeros_only) {
  std::set<std::pair<int, int>> out;
  for (const auto& e : t) {
    if (zeros_only && e.value() != 0.0) continue;
    const int i = e.row() / 3, j = e.col() / 3;
    out.insert({std::min(i, j), std::max(i, j)});
  }
  return out;
}

}  // namespace

TEST(StickyBlocks, IdleBlocksComeBackAsExplicitZeros) {
  StickyBlocks s;
  Triplets k, c;
  block(k, 0, 5, 1.0);
  block(c, 7, 2, 2.0);  // C's blocks count too, either order of the nodes
  EXPECT_TRUE(s.keep(k, c, 10));  // first blocks: a new set
  EXPECT_EQ(s.kept(), 2u);
  EXPECT_EQ(k.size(), 9u);  // nothing idle yet
  // Next evaluation: only (0, 5) is active; (2, 7) comes back as 9 zeros in K's list.
  Triplets k2, c2;
  block(k2, 5, 0, 3.0);
  EXPECT_FALSE(s.keep(k2, c2, 10));  // the same pattern
  ASSERT_EQ(k2.size(), 18u);
  EXPECT_EQ(blocks_of(k2, true), (std::set<std::pair<int, int>>{{2, 7}}));
  std::set<std::pair<int, int>> entries;
  for (size_t q = 9; q < 18; ++q) entries.insert({k2[q].row(), k2[q].col()});
  EXPECT_EQ(entries.size(), 9u);  // the whole block, each entry once
  EXPECT_EQ(entries.begin()->first, 6);
  EXPECT_EQ(entries.begin()->second, 21);
  // A new block grows the kept set.
  Triplets k3, c3;
  block(k3, 1, 9, 4.0);
  EXPECT_TRUE(s.keep(k3, c3, 10));
  EXPECT_EQ(s.kept(), 3u);
  EXPECT_EQ(blocks_of(k3, true), (std::set<std::pair<int, int>>{{0, 5}, {2, 7}}));
  EXPECT_EQ(s.growths(), 2);
  EXPECT_EQ(s.resets(), 0);
}

TEST(StickyBlocks, TooManyIdleBlocksResetTheSet) {
  StickyBlocks s;
  const int nodes = 1000;
  Triplets k, c;
  const int many = static_cast<int>(kStickyBlockSlack) + 10;
  for (int q = 0; q < many; ++q) block(k, q, q + 500, 1.0);
  s.keep(k, c, nodes);
  EXPECT_EQ(s.kept(), static_cast<size_t>(many));
  // One active block: 73 idle > max(64, 4 x 1): reset to the active block, no zeros.
  Triplets k1, c1;
  block(k1, 3, 503, 1.0);
  EXPECT_TRUE(s.keep(k1, c1, nodes));
  EXPECT_EQ(s.resets(), 1);
  EXPECT_EQ(s.kept(), 1u);
  EXPECT_EQ(k1.size(), 9u);
  // Within the allowance the idle blocks stay: 20 active, 40 idle <= max(64, 80).
  StickyBlocks t;
  Triplets a, none;
  for (int q = 0; q < 60; ++q) block(a, q, q + 500, 1.0);
  t.keep(a, none, nodes);
  Triplets b;
  for (int q = 0; q < 20; ++q) block(b, q, q + 500, 1.0);
  EXPECT_FALSE(t.keep(b, none, nodes));
  EXPECT_EQ(t.kept(), 60u);
  EXPECT_EQ(b.size(), 60u * 9u);
}

TEST(StickyBlocks, TheZerosChangeThePatternNotTheMatrices) {
  // K and C with a 1-ring-like pattern (the diagonal blocks of 6 nodes), then the outside
  // entries with and without the kept zeros.
  const int nodes = 6, n = 3 * nodes;
  Triplets diag;
  for (int i = 0; i < nodes; ++i) block(diag, i, i, 10.0 + i);
  Eigen::SparseMatrix<double> K0(n, n), C0(n, n);
  K0.setFromTriplets(diag.begin(), diag.end());
  C0 = K0;
  StickyBlocks s;
  Triplets k, c;
  block(k, 0, 4, 1.0);
  block(k, 1, 3, 2.0);
  s.keep(k, c, nodes);
  Triplets k_now, c_now;
  block(k_now, 0, 4, 5.0);
  block(c_now, 0, 4, -1.0);
  const Triplets k_plain = k_now;
  s.keep(k_now, c_now, nodes);  // (1, 3) idle: zeros
  Eigen::SparseMatrix<double> K1 = K0, C1 = C0, K2 = K0, C2 = C0;
  add_outside_entries(k_plain, c_now, K1, C1);
  add_outside_entries(k_now, c_now, K2, C2);
  EXPECT_EQ(Eigen::MatrixXd(K1), Eigen::MatrixXd(K2));
  EXPECT_EQ(Eigen::MatrixXd(C1), Eigen::MatrixXd(C2));
  EXPECT_EQ(K2.nonZeros(), K1.nonZeros() + 18);  // the (1, 3) and (3, 1) blocks
  EXPECT_EQ(C2.nonZeros(), K2.nonZeros());       // one pattern for both
}
