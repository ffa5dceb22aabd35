// Internal to libfabricdrape_cvode (not exported): the reduced n x n Newton matrix
//   A = M - a C - b K
// shared by CvodeIntegrator (a = gamma, b = gamma^2) and ImplicitEuler (a = h, b = h^2),
// with its sparse factorisation. See cvode_integrator.cpp for where this matrix comes from.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <vector>

#include "fabricdrape/integrate/block_cholesky.hpp"
#include "fabricdrape/integrate/export.hpp"
#include "fabricdrape/integrate/integrator_stats.hpp"

namespace fabricdrape {
namespace detail {

using SparseMatrixD = Eigen::SparseMatrix<double>;

/// True if |S - S^T| <= rel_tol * max|S| entry-wise (an empty matrix is symmetric).
bool is_symmetric(const SparseMatrixD& S, double rel_tol = 1e-12);

/// True if every stored value of S is finite.
bool all_finite(const SparseMatrixD& S);

/// Assembles and factorises A = diag(masses) - a C - b K, then solves A z = r.
/// Chooses a Cholesky factorisation when `symmetric` (BlockCholesky on 3x3 node blocks when
/// n % 3 == 0, else Eigen's SimplicialLLT; both AMD-ordered), falling back to
/// SimplicialLDLT if A is not positive definite and to SparseLU if LDL^T meets a zero pivot;
/// else SparseLU. Redoes the symbolic analysis only when the sparsity pattern of A or the
/// chosen solver changed. Counts and times go to the given stats.
class FABRICDRAPE_CVODE_API ReducedSystem {
 public:
  /// masses: n, kg, > 0.
  explicit ReducedSystem(const Eigen::VectorXd& masses_kg);

  /// Factorises A for the given K (n x n, N/m), C (n x n or empty, N s/m) and a (s), b (s^2).
  /// Returns false if the matrix is numerically singular (callers treat it as recoverable).
  /// `lanes`: a helper thread for BlockCholesky's two independent halves (same result).
  bool factorize(const SparseMatrixD& K, const SparseMatrixD& C, double a, double b,
                 bool symmetric, IntegratorStats& stats, TaskPair* lanes = nullptr);

  /// z = A^{-1} r (both n); requires a successful factorize(). Returns false if z is not
  /// finite.
  bool solve(const Eigen::Ref<const Eigen::VectorXd>& r, Eigen::Ref<Eigen::VectorXd> z,
             IntegratorStats& stats);

 private:
  enum class Solver { llt = 0, ldlt = 1, lu = 2 };
  // A_ = M_ - a C - b K. While the patterns of K and C are those of the previous call (the
  // Newton matrices' block pattern is fixed between contact changes), the values are
  // scattered through cached index maps instead of Eigen's sparse sum, which merges the
  // three patterns again each time (measured at 4 % of an Example 1 run).
  void assemble(const SparseMatrixD& K, const SparseMatrixD& C, double a, double b);
  void stream_values(const SparseMatrixD& K, const SparseMatrixD& C, double a, double b);
  void update_pattern_id();
  bool needs_analysis(Solver s) const;
  void mark_analysed(Solver s);

  SparseMatrixD M_;  // diag(masses), stored as a sparse matrix to add to C and K
  SparseMatrixD A_;
  // Measured on Example 1's Newton matrices (2026-12-13, 2-core machine, single-threaded
  // OpenBLAS): 50 x 50 nodes (L with 316,000 non-zeros) 10-14 ms against 33-47 ms for
  // CHOLMOD 3.0.14's supernodal and 13-25 ms for its simplicial factorisation; 100 x 100
  // 106 ms against 155 ms; a 72 x 72 cloth with self-contact pairs 32 ms against 99 ms.
  // METIS or nested-dissection orderings changed CHOLMOD's times by less than that gap.
  // BlockCholesky (3x3 node blocks, same ordering quality and fill) on the same three
  // matrices, in one process against SimplicialLLT (median of 20, two runs): 50 x 50
  // 3.0-3.1 ms against 10.4-10.7 ms (3.4x), 100 x 100 3.3-3.7x, 72 x 72 with self-contact
  // 3.0-3.3x faster factorisation; solves 1.6-2.0x faster.
  // SimplicialLLT stays for n % 3 != 0 (problems that are not made of 3-dof nodes).
  BlockCholesky block_llt_;
  bool use_block_ = false;  // n % 3 == 0
  Eigen::SimplicialLLT<SparseMatrixD, Eigen::Lower> llt_;
  Eigen::SimplicialLDLT<SparseMatrixD> ldlt_;
  Eigen::SparseLU<SparseMatrixD> lu_;
  Solver solver_ = Solver::lu;
  long pattern_id_ = 0;                    // bumped whenever the pattern of A changes
  long analysed_id_[3] = {-1, -1, -1};     // pattern each solver's analysis was made for
  std::vector<SparseMatrixD::StorageIndex> outer_, inner_;
  // assemble()'s cache: the patterns of K and C of the last sparse sum (patterns_seen_),
  // and, from the second call with those patterns on, the position in A_ of every stored
  // entry of M_, C and K (maps_valid_).
  std::vector<SparseMatrixD::StorageIndex> k_outer_, k_inner_, c_outer_, c_inner_;
  std::vector<int> map_m_, map_c_, map_k_;
  bool patterns_seen_ = false, maps_valid_ = false;
  // K (and C, if any) have exactly A's pattern (map_k_, map_c_ are the identity): A's
  // values are then -a C - b K entry by entry, plus M on the diagonal.
  bool same_as_a_ = false;
  Eigen::VectorXd z_tmp_;
};

}  // namespace detail
}  // namespace fabricdrape
