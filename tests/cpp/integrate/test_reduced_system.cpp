// ReducedSystem: A = diag(m) - a C - b K solved against a dense solve of the same matrix,
// across calls that keep the patterns of K and C (the cached scatter of assemble()), change
// a pattern (a new contact block), drop C, and bring it back.
#include "fabricdrape/integrate/reduced_system.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "fabricdrape/integrate/integrator_stats.hpp"

using namespace fabricdrape;
using fabricdrape::detail::ReducedSystem;
using SparseMatrixD = Eigen::SparseMatrix<double>;

namespace {

// A symmetric negative semi-definite n x n matrix (n = 3 k) on a banded block pattern plus
// the extra blocks `extra` (node pairs), random values of the given seed.
SparseMatrixD nsd_matrix(int nodes, const std::vector<std::pair<int, int>>& extra, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<std::pair<int, int>> pairs = extra;
  for (int i = 0; i + 1 < nodes; ++i) pairs.emplace_back(i, i + 1);
  std::vector<Eigen::Triplet<double>> t;
  // Sum of -v v^T over random 6-vectors on each node pair: NSD by construction.
  for (const auto& [i, j] : pairs) {
    Eigen::Matrix<double, 6, 1> v;
    for (int k = 0; k < 6; ++k) v[k] = U(rng);
    const Eigen::Matrix<double, 6, 6> B = -v * v.transpose();
    const int n[2] = {i, j};
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) t.emplace_back(3 * n[a] + r, 3 * n[b] + c, B(3 * a + r, 3 * b + c));
  }
  SparseMatrixD S(3 * nodes, 3 * nodes);
  S.setFromTriplets(t.begin(), t.end());
  S.makeCompressed();
  return S;
}

double solve_error(ReducedSystem& R, const Eigen::VectorXd& m, const SparseMatrixD& K,
                   const SparseMatrixD& C, double a, double b, IntegratorStats& st) {
  EXPECT_TRUE(R.factorize(K, C, a, b, true, st));
  Eigen::MatrixXd A = Eigen::MatrixXd(m.asDiagonal()) - b * Eigen::MatrixXd(K);
  if (C.nonZeros() > 0) A -= a * Eigen::MatrixXd(C);
  const Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(m.size(), -1.0, 2.0);
  Eigen::VectorXd z(m.size());
  EXPECT_TRUE(R.solve(r, z, st));
  return (z - A.ldlt().solve(r)).norm() / z.norm();
}

}  // namespace

TEST(ReducedSystem, RepeatedPatternsChangedPatternsAndNoDampingMatchADenseSolve) {
  const int nodes = 12;
  Eigen::VectorXd m = Eigen::VectorXd::Constant(3 * nodes, 2e-3);
  for (int i = 0; i < m.size(); ++i) m[i] *= 1.0 + 0.1 * (i % 5);
  ReducedSystem R(m);
  IntegratorStats st;
  const std::vector<std::pair<int, int>> none, contact = {{2, 9}, {0, 7}};
  const SparseMatrixD C = nsd_matrix(nodes, none, 7);
  struct Step {
    SparseMatrixD K, C;
    double a, b;
  };
  const std::vector<Step> steps = {
      {nsd_matrix(nodes, none, 1), C, 1e-3, 1e-6},
      {nsd_matrix(nodes, none, 2), C, 2e-3, 4e-6},             // same patterns: the cached scatter
      {nsd_matrix(nodes, none, 3), nsd_matrix(nodes, none, 8), 5e-4, 2.5e-7},
      {nsd_matrix(nodes, contact, 4), C, 1e-3, 1e-6},          // K gains blocks
      {nsd_matrix(nodes, contact, 5), C, 3e-3, 9e-6},          // cached again
      {nsd_matrix(nodes, contact, 6), SparseMatrixD(), 1e-3, 1e-6},  // no C
      {nsd_matrix(nodes, contact, 9), SparseMatrixD(), 2e-3, 4e-6},
      {nsd_matrix(nodes, contact, 10), C, 1e-3, 1e-6},         // C back
      // K and C share a new pattern (A's is then copied from K), twice, then a smaller one
      {nsd_matrix(nodes, contact, 11), nsd_matrix(nodes, contact, 12), 1e-3, 1e-6},
      {nsd_matrix(nodes, contact, 13), nsd_matrix(nodes, contact, 14), 2e-3, 4e-6},
      {nsd_matrix(nodes, none, 15), nsd_matrix(nodes, none, 16), 5e-4, 2.5e-7},
  };
  for (size_t k = 0; k < steps.size(); ++k) {
    const Step& s = steps[k];
    EXPECT_LE(solve_error(R, m, s.K, s.C, s.a, s.b, st), 1e-10) << "step " << k;
  }
}
