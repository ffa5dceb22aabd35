// Tests of outside_entries.hpp: the union merge against dense sums, and the pairs' entries
// added to K and C as their symmetric parts on one common pattern.
#include "fabricdrape/sim/outside_entries.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

using namespace fabricdrape;

namespace {

Eigen::SparseMatrix<double> random_sparse(int n, double fill, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1), P(0, 1);
  Triplets t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i == j || P(rng) < fill) t.emplace_back(i, j, U(rng));
  Eigen::SparseMatrix<double> S(n, n);
  S.setFromTriplets(t.begin(), t.end());
  S.makeCompressed();
  return S;
}

bool same_pattern(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  return a.nonZeros() == b.nonZeros() &&
         std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1,
                    b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
}

}  // namespace

TEST(OutsideEntries, UnionMergeEqualsTheDenseSumAndKeepsEveryEntry) {
  for (unsigned seed : {1u, 2u, 3u}) {
    Eigen::SparseMatrix<double> M = random_sparse(30, 0.1, seed), P = random_sparse(30, 0.05, seed + 10);
    const Eigen::MatrixXd dense = Eigen::MatrixXd(M) + Eigen::MatrixXd(P);
    Eigen::SparseMatrix<double> expected = M + P;  // Eigen's union, explicit zeros kept
    add_on_union(P, M);
    EXPECT_TRUE(M.isCompressed());
    EXPECT_TRUE(same_pattern(M, expected)) << "seed " << seed;
    EXPECT_EQ((Eigen::MatrixXd(M) - dense).cwiseAbs().maxCoeff(), 0.0) << "seed " << seed;
  }
}

TEST(OutsideEntries, PairsEntriesAddTheirSymmetricPartsOnOnePatternForKAndC) {
  const int n = 24;
  // K and C with one pattern (a band), the pairs' entries outside it, some repeated (summed),
  // C's at other places than K's, and one list empty.
  Eigen::SparseMatrix<double> band = random_sparse(n, 0.0, 4);
  {
    Triplets t;
    for (int i = 0; i < n; ++i)
      for (int j = std::max(0, i - 2); j <= std::min(n - 1, i + 2); ++j) t.emplace_back(i, j, 1.0 + i - 0.5 * j);
    band.setFromTriplets(t.begin(), t.end());
    band.makeCompressed();
  }
  const Triplets k_out = {{0, 20, 2.0}, {20, 0, 1.0}, {0, 20, 0.5}, {5, 17, -3.0}};
  const Triplets c_out = {{3, 11, 4.0}, {11, 3, 4.0}};
  for (const bool c_empty : {false, true}) {
    Eigen::SparseMatrix<double> K = band, C = 2.0 * band;
    C.makeCompressed();
    const Triplets& c_list = c_empty ? Triplets() : c_out;
    Eigen::MatrixXd SK = Eigen::MatrixXd::Zero(n, n), SC = SK;
    for (const auto& e : k_out) SK(e.row(), e.col()) += e.value();
    for (const auto& e : c_list) SC(e.row(), e.col()) += e.value();
    const Eigen::MatrixXd K_ref = Eigen::MatrixXd(K) + 0.5 * (SK + SK.transpose());
    const Eigen::MatrixXd C_ref = Eigen::MatrixXd(C) + 0.5 * (SC + SC.transpose());
    add_outside_entries(k_out, c_list, K, C);
    EXPECT_LE((Eigen::MatrixXd(K) - K_ref).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LE((Eigen::MatrixXd(C) - C_ref).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_TRUE(same_pattern(K, C)) << "one pattern for K and C";
    // The band plus (0, 20), (20, 0), (5, 17), (17, 5) and, with C's list, (3, 11), (11, 3).
    EXPECT_EQ(K.nonZeros(), band.nonZeros() + (c_empty ? 4 : 6));
  }
}
