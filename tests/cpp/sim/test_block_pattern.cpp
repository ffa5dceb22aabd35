// BlockPattern: direct assembly into the mesh's 1-ring block pattern equals Eigen's general
// assembly (setFromTriplets), with and without symmetrisation.
#include "fabricdrape/sim/block_pattern.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace fabricdrape;

namespace {

// Random triplets on the mesh's couplings: one 9x9 block per triangle plus node blocks,
// several per entry (sums), non-symmetric values.
Triplets random_triplets(const ClothMesh& mesh, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Triplets t;
  const Eigen::MatrixX3i& F = mesh.triangles();
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) t.emplace_back(3 * F(f, a) + r, 3 * F(f, b) + c, u(rng));
  for (int i = 0; i < mesh.num_nodes(); ++i)
    for (int r = 0; r < 3; ++r) t.emplace_back(3 * i + r, 3 * i + (r + 1) % 3, u(rng));
  std::shuffle(t.begin(), t.end(), rng);
  return t;
}

}  // namespace

TEST(BlockPattern, AssemblyEqualsSetFromTripletsAndSymmetrises) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 6, 4);
  const BlockPattern P(mesh);
  const Triplets t = random_triplets(mesh, 1);
  Eigen::SparseMatrix<double> ref(P.size(), P.size()), A, S;
  ref.setFromTriplets(t.begin(), t.end());
  const Eigen::MatrixXd R(ref);
  ASSERT_TRUE(P.assemble(t, false, A));
  EXPECT_LE((Eigen::MatrixXd(A) - R).norm(), 1e-14 * R.norm());
  ASSERT_TRUE(P.assemble(t, true, S));
  const Eigen::MatrixXd Rs = 0.5 * (R + R.transpose());
  EXPECT_LE((Eigen::MatrixXd(S) - Rs).norm(), 1e-14 * Rs.norm());
  // The pattern is the 1-ring in full 3x3 blocks: 3 x 3 x (#V + 2 #E) entries.
  EXPECT_EQ(A.nonZeros(), 9 * (mesh.num_nodes() + 2 * mesh.num_edges()));
  // A second assembly reuses the pattern and overwrites every value.
  const Triplets t2 = random_triplets(mesh, 2);
  const int* inner_before = A.innerIndexPtr();
  ASSERT_TRUE(P.assemble(t2, false, A));
  EXPECT_EQ(A.innerIndexPtr(), inner_before);
  Eigen::SparseMatrix<double> ref2(P.size(), P.size());
  ref2.setFromTriplets(t2.begin(), t2.end());
  EXPECT_LE((Eigen::MatrixXd(A) - Eigen::MatrixXd(ref2)).norm(), 1e-14 * Eigen::MatrixXd(ref2).norm());
}

TEST(BlockPattern, CachedPositionsGiveTheSameSumsWhenTheListChanges) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 6, 4);
  const BlockPattern P(mesh);
  BlockPattern::Cache cache;
  Eigen::SparseMatrix<double> A;
  for (unsigned seed : {3u, 3u, 4u}) {  // same order twice (cache hits), then another order
    Triplets t = random_triplets(mesh, seed);
    if (seed == 4u) t.resize(t.size() / 2);  // a shorter list, as when contacts end
    ASSERT_TRUE(P.assemble(t, true, A, cache));
    Eigen::SparseMatrix<double> ref(P.size(), P.size());
    ref.setFromTriplets(t.begin(), t.end());
    const Eigen::MatrixXd R(ref), Rs = 0.5 * (R + R.transpose());
    EXPECT_LE((Eigen::MatrixXd(A) - Rs).norm(), 1e-14 * Rs.norm()) << "seed " << seed;
  }
}

TEST(BlockPattern, TripletOutsideThePatternIsReported) {
  const ClothMesh mesh = make_rectangle(0.2, 0.2, 5, 5);
  const BlockPattern P(mesh);
  Eigen::SparseMatrix<double> A;
  Triplets far{{0, 3 * (mesh.num_nodes() - 1), 1.0}};  // opposite corners: not neighbours
  EXPECT_FALSE(P.assemble(far, false, A));
  Triplets outside{{0, static_cast<int>(P.size()), 1.0}};
  EXPECT_FALSE(P.assemble(outside, false, A));
}

TEST(BlockPattern, TripletsOutsideThePatternAreHandedBackWhenAsked) {
  const ClothMesh mesh = make_rectangle(0.2, 0.1, 6, 4);
  const BlockPattern P(mesh);
  Triplets t = random_triplets(mesh, 3);
  const Eigen::Index n = P.size();
  // node 0 and the last node share no triangle
  t.emplace_back(0, static_cast<int>(n) - 1, 2.5);
  t.emplace_back(static_cast<int>(n) - 1, 0, 2.5);
  Eigen::SparseMatrix<double> ref(n, n), A;
  ref.setFromTriplets(t.begin(), t.end());
  BlockPattern::Cache cache;
  EXPECT_FALSE(P.assemble(t, false, A, cache));
  Triplets outside;
  BlockPattern::Cache cache2;
  ASSERT_TRUE(P.assemble(t, false, A, cache2, &outside));
  ASSERT_EQ(outside.size(), 2u);
  Eigen::SparseMatrix<double> S(n, n);
  S.setFromTriplets(outside.begin(), outside.end());
  EXPECT_LE((Eigen::MatrixXd(A) + Eigen::MatrixXd(S) - Eigen::MatrixXd(ref)).norm(), 1e-12);
}
