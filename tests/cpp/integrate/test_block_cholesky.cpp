// BlockCholesky (3x3 node-block sparse L L^T) against Eigen's SimplicialLLT (AMD ordering) as
// the independent reference: on random SPD block matrices with a 2D-grid node pattern, on the
// Newton matrix M - g C - g^2 K of a small cloth, with explicit zero and partial blocks, one
// node, indefinite and non-finite matrices, and refactorisation on the same pattern.
// Every solve is checked by its relative residual ||A x - b|| / ||b|| < 1e-10 and by its
// agreement with Eigen's solution, ||x - x_eigen|| / ||x_eigen|| < 1e-10 (the matrices here
// have condition numbers below ~1e5, so both backward-stable solvers agree far below that).
#include "fabricdrape/integrate/block_cholesky.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cmath>
#include <limits>
#include <array>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/sim/cloth_model.hpp"
#include "support/seed_fabrics.hpp"

using namespace fabricdrape;
using detail::BlockCholesky;
using detail::avx2_fma_block_kernels;
using detail::portable_block_kernels;
using SpMat = Eigen::SparseMatrix<double>;

namespace {

constexpr double kTol = 1e-10;

// A = sum over the edges (i, j) of a grid of nx x ny nodes (4-neighbours plus one diagonal,
// as in a triangulated sheet) of G_e^T G_e with G_e = [P Q] random 3x6, plus shift * I:
// symmetric positive definite, every coupling a full 3x3 block. Full symmetric storage.
SpMat grid_block_matrix(int nx, int ny, unsigned seed, double shift = 0.1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int nn = nx * ny;
  std::vector<Eigen::Triplet<double>> t;
  auto add_block = [&](int i, int j, const Eigen::Matrix3d& B) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) t.emplace_back(3 * i + r, 3 * j + c, B(r, c));
  };
  auto edge = [&](int i, int j) {
    Eigen::Matrix3d P, Q;
    for (int k = 0; k < 9; ++k) {
      P(k) = u(rng);
      Q(k) = u(rng);
    }
    add_block(i, i, P.transpose() * P);
    add_block(j, j, Q.transpose() * Q);
    add_block(i, j, P.transpose() * Q);
    add_block(j, i, Q.transpose() * P);
  };
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int i = y * nx + x;
      if (x + 1 < nx) edge(i, i + 1);
      if (y + 1 < ny) edge(i, i + nx);
      if (x + 1 < nx && y + 1 < ny) edge(i, i + nx + 1);
    }
  for (int i = 0; i < nn; ++i) add_block(i, i, shift * Eigen::Matrix3d::Identity());
  SpMat A(3 * nn, 3 * nn);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

Eigen::VectorXd rhs(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) b[i] = u(rng);
  return b;
}

// Factorises and solves A x = b with both solvers; checks residual and agreement.
void expect_matches_eigen(BlockCholesky& bc, const SpMat& A, unsigned seed) {
  ASSERT_TRUE(bc.factorize(A));
  ASSERT_TRUE(bc.factorized());
  Eigen::SimplicialLLT<SpMat, Eigen::Lower> llt(A);
  ASSERT_EQ(llt.info(), Eigen::Success);
  const Eigen::VectorXd b = rhs(A.rows(), seed);
  const Eigen::VectorXd x = bc.solve(b);
  const Eigen::VectorXd xe = llt.solve(b);
  EXPECT_LT((A * x - b).norm() / b.norm(), kTol);
  EXPECT_LT((x - xe).norm() / xe.norm(), kTol);
  // The allocation-free entry point gives the same, also in place.
  Eigen::VectorXd y = b;
  bc.solve_into(y, y);
  EXPECT_LT((y - x).norm() / x.norm(), 1e-14);
}

}  // namespace

TEST(BlockCholesky, RandomGridBlockMatrixMatchesSimplicialLLT) {
  const SpMat A = grid_block_matrix(9, 7, 1);
  BlockCholesky bc;
  bc.analyze_pattern(A);
  EXPECT_EQ(bc.rows(), A.rows());
  expect_matches_eigen(bc, A, 11);
  // The node-level AMD ordering must be about as good as Eigen's scalar one (a wrong
  // permutation convention or an ordering that degenerates to the identity gave 3.6x).
  Eigen::SimplicialLLT<SpMat, Eigen::Lower> llt(A);
  const double eigen_nnz = static_cast<double>(SpMat(llt.matrixL()).nonZeros());
  EXPECT_LE(static_cast<double>(bc.scalar_nonzeros()), 1.2 * eigen_nnz);
}

TEST(BlockCholesky, EveryBlockKernelMatchesSimplicialLLT) {
  // The portable loops are what a CPU without AVX2 runs: the same checks with each, and
  // the two factors' solutions agree to rounding.
  const SpMat A = grid_block_matrix(12, 9, 21);
  BlockCholesky portable(portable_block_kernels()), fast(avx2_fma_block_kernels());
  portable.analyze_pattern(A);
  fast.analyze_pattern(A);
  expect_matches_eigen(portable, A, 22);
  expect_matches_eigen(fast, A, 22);
  const Eigen::VectorXd b = rhs(A.rows(), 23);
  const Eigen::VectorXd x1 = portable.solve(b), x2 = fast.solve(b);
  EXPECT_LT((x1 - x2).norm() / x1.norm(), 1e-12);
}

TEST(BlockCholesky, ANonFiniteRightHandSideDoesNotPoisonTheNextSolve) {
  // The solve's workspace keeps a padding entry per node (block_kernels.hpp): a NaN or inf
  // in one right-hand side must not reach the next solution.
  const SpMat A = grid_block_matrix(6, 5, 31);
  BlockCholesky bc;
  bc.analyze_pattern(A);
  ASSERT_TRUE(bc.factorize(A));
  const Eigen::VectorXd b = rhs(A.rows(), 32);
  const Eigen::VectorXd x = bc.solve(b);
  Eigen::VectorXd bad = b;
  bad[4] = std::numeric_limits<double>::quiet_NaN();
  bad[40] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bc.solve(bad).allFinite());
  EXPECT_EQ(bc.solve(b), x);
}

TEST(BlockCholesky, ClothNewtonMatrixMatchesSimplicialLLT) {
  // Newton matrix of a 7 x 7-node cloth in a randomly crumpled state with random velocities,
  // as ClothProblem hands it to ReducedSystem: K, C symmetrised, A = M - g C - g^2 K.
  const ClothModel m(make_rectangle(0.1, 0.1, 7, 7), {Fabric(test::seed_table1())});
  const int nv = m.num_nodes();
  const Eigen::Index n = 3 * nv;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::MatrixX3d X = horizontal_sheet(m.mesh().pattern_uv_m(), 0.0);
  Eigen::VectorXd x(n), v(n);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) {
      x[3 * i + k] = X(i, k) + 2e-3 * u(rng);
      v[3 * i + k] = 0.05 * u(rng);
    }
  Triplets Kt, Ct;
  m.jacobians(x, v, {}, Kt, Ct, JacobianKind::newton);
  SpMat K(n, n), C(n, n);
  K.setFromTriplets(Kt.begin(), Kt.end());
  C.setFromTriplets(Ct.begin(), Ct.end());
  K = 0.5 * (K + SpMat(K.transpose()));
  C = 0.5 * (C + SpMat(C.transpose()));
  SpMat M(n, n);
  for (int i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) M.insert(3 * i + k, 3 * i + k) = m.masses_kg()[i];
  BlockCholesky bc;
  bool analysed = false;
  for (double g : {1e-3, 1e-2, 0.1}) {
    SpMat A = M - g * C - g * g * K;
    A.makeCompressed();
    if (!analysed) {
      bc.analyze_pattern(A);
      analysed = true;
    }
    SCOPED_TRACE("gamma = " + std::to_string(g));
    expect_matches_eigen(bc, A, 5);
  }
}

TEST(BlockCholesky, ExplicitZeroAndPartialBlocksAreFactorisedExactly) {
  const int nx = 6, ny = 5, nn = nx * ny;
  SpMat A = grid_block_matrix(nx, ny, 2);
  // Explicit zero blocks coupling far-apart nodes (stored, value 0: they change the pattern
  // and the fill, not the matrix), a partial block (one stored entry of a coupling) and a
  // node whose diagonal block holds only its three diagonal entries.
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < A.outerSize(); ++k)
    for (SpMat::InnerIterator it(A, k); it; ++it) {
      const int i = static_cast<int>(it.row() / 3), j = static_cast<int>(k / 3);
      if (i == nn - 1 || j == nn - 1) continue;  // the last node is rebuilt below
      t.emplace_back(it.row(), it.col(), it.value());
    }
  auto zero_block = [&](int i, int j) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        t.emplace_back(3 * i + r, 3 * j + c, 0.0);
        t.emplace_back(3 * j + c, 3 * i + r, 0.0);
      }
  };
  zero_block(0, nn - 2);
  zero_block(3, 17);
  // Partial block between nodes 1 and 20: one coupling entry and its mirror.
  t.emplace_back(3 * 1 + 2, 3 * 20 + 0, 0.3);
  t.emplace_back(3 * 20 + 0, 3 * 1 + 2, 0.3);
  // Last node: diagonal entries only (no coupling, no off-diagonal entry in its block).
  for (int c = 0; c < 3; ++c) t.emplace_back(3 * (nn - 1) + c, 3 * (nn - 1) + c, 2.0 + c);
  SpMat B(A.rows(), A.cols());
  B.setFromTriplets(t.begin(), t.end());
  B.makeCompressed();
  // The zeros are stored (the test would not test them otherwise).
  int stored_zeros = 0;
  for (Eigen::Index k = 0; k < B.nonZeros(); ++k) stored_zeros += B.valuePtr()[k] == 0.0;
  ASSERT_GE(stored_zeros, 36);
  BlockCholesky bc;
  bc.analyze_pattern(B);
  expect_matches_eigen(bc, B, 7);
  // The isolated node's unknowns solve as x = b / diag.
  const Eigen::VectorXd b = rhs(B.rows(), 7);
  const Eigen::VectorXd x = bc.solve(b);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(x[3 * (nn - 1) + c], b[3 * (nn - 1) + c] / (2.0 + c), 1e-15);
}

TEST(BlockCholesky, SingleNode) {
  Eigen::Matrix3d D;
  D << 4.0, 1.0, -0.5, 1.0, 3.0, 0.25, -0.5, 0.25, 2.0;
  SpMat A = D.sparseView();
  A.makeCompressed();
  BlockCholesky bc;
  bc.analyze_pattern(A);
  expect_matches_eigen(bc, A, 9);
  const Eigen::Vector3d b(1.0, -2.0, 0.5);
  const Eigen::Vector3d x_dense = D.llt().solve(b);
  EXPECT_LT((bc.solve(b) - x_dense).norm() / x_dense.norm(), 1e-14);
}

TEST(BlockCholesky, IndefiniteOrNonFiniteMatrixIsRefused) {
  const SpMat A = grid_block_matrix(5, 5, 4);
  BlockCholesky bc;
  bc.analyze_pattern(A);
  ASSERT_TRUE(bc.factorize(A));
  // A - s I with s above the smallest eigenvalue of A but below the largest: indefinite.
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es{Eigen::MatrixXd(A)};
  const double lmin = es.eigenvalues()[0];
  const double lmax = es.eigenvalues()[A.rows() - 1];
  ASSERT_GT(lmin, 0.0);
  SpMat I(A.rows(), A.cols());
  I.setIdentity();
  const SpMat B = A - (0.5 * (lmin + lmax)) * I;  // same pattern: A stores its diagonal
  ASSERT_EQ(B.nonZeros(), A.nonZeros());
  EXPECT_FALSE(bc.factorize(B));
  EXPECT_FALSE(bc.factorized());
  Eigen::SimplicialLLT<SpMat, Eigen::Lower> llt(B);
  EXPECT_NE(llt.info(), Eigen::Success);  // the reference agrees
  // Negative definite, and a NaN entry: refused, not NaN out.
  EXPECT_FALSE(bc.factorize(-A));
  SpMat N = A;
  N.valuePtr()[N.nonZeros() / 2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bc.factorize(N));
  SpMat Inf = A;
  Inf.coeffRef(7, 7) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bc.factorize(Inf));
  // Solving without a successful factorisation is an error, not garbage.
  EXPECT_THROW(bc.solve(Eigen::VectorXd::Ones(A.rows())), InvalidInput);
  // And the object recovers on valid values.
  expect_matches_eigen(bc, A, 3);
}

TEST(BlockCholesky, RefactorisesNewValuesOnTheSamePattern) {
  const SpMat A1 = grid_block_matrix(8, 8, 5);
  const SpMat A2 = grid_block_matrix(8, 8, 6, 2.0);  // same pattern, other values
  ASSERT_EQ(A1.nonZeros(), A2.nonZeros());
  BlockCholesky bc;
  bc.analyze_pattern(A1);
  expect_matches_eigen(bc, A1, 1);
  expect_matches_eigen(bc, A2, 2);
  expect_matches_eigen(bc, A1, 3);  // and back: nothing of the earlier values survives
}

TEST(BlockCholesky, RefusesSizeNotMultipleOfThreeAndForeignPatterns) {
  BlockCholesky bc;
  SpMat A7(7, 7);
  A7.setIdentity();
  try {
    bc.analyze_pattern(A7);
    FAIL() << "n = 7 accepted";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("n = 7"), std::string::npos) << what;
    EXPECT_NE(what.find("multiple of 3"), std::string::npos) << what;
  }
  SpMat R(6, 9);
  EXPECT_THROW(bc.analyze_pattern(R), InvalidInput);
  const SpMat A = grid_block_matrix(3, 3, 8);
  bc.analyze_pattern(A);
  const SpMat B = grid_block_matrix(4, 3, 8);  // other size
  EXPECT_THROW(bc.factorize(B), InvalidInput);
}

TEST(BlockCholesky, TwoThreadFactorisationIsBitIdenticalAndSplitsTheWork) {
  // A 50 x 50-node grid (Example 1's size): the factor and the solution with the two subtree
  // sets on a helper thread equal those without, bit for bit, and match Eigen's simplicial
  // Cholesky; the plan gives each subtree set a real share of the work (measured on this
  // matrix: printed below) and the top stays below half of it.
  const SpMat A = grid_block_matrix(50, 50, 9);
  BlockCholesky serial, parallel;
  serial.analyze_pattern(A);
  parallel.analyze_pattern(A);
  const std::array<double, 3> share = serial.lane_work_fractions();
  std::printf("[ measured ] 50 x 50 work shares: subtree sets %.3f and %.3f, top %.3f\n",
              share[0], share[1], share[2]);
  EXPECT_NEAR(share[0] + share[1] + share[2], 1.0, 1e-12);
  EXPECT_GT(std::min(share[0], share[1]), 0.2);
  EXPECT_LT(share[2], 0.5);
  TaskPair lanes(2);
  ASSERT_TRUE(serial.factorize(A));
  ASSERT_TRUE(parallel.factorize(A, &lanes));
  const Eigen::VectorXd b = rhs(A.rows(), 4);
  const Eigen::VectorXd x1 = serial.solve(b), x2 = parallel.solve(b);
  EXPECT_EQ(x1, x2);
  EXPECT_LT((A * x2 - b).norm() / b.norm(), kTol);
  expect_matches_eigen(parallel, A, 6);
  // An indefinite matrix is refused with the helper too (a pivot fails in a subtree set or
  // in the top), and the object recovers on the next good matrix.
  SpMat bad = A;
  for (int k = 0; k < bad.outerSize(); ++k)
    for (SpMat::InnerIterator it(bad, k); it; ++it)
      if (it.row() == it.col() && (it.row() == 3 * 7 || it.row() == 3 * 2490)) it.valueRef() = -1.0;
  EXPECT_FALSE(parallel.factorize(bad, &lanes));
  EXPECT_FALSE(parallel.factorized());
  ASSERT_TRUE(parallel.factorize(A, &lanes));
  EXPECT_EQ(parallel.solve(b), x1);
}
