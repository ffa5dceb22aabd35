// Internal to libfabricdrape_cvode: a sparse Cholesky factorisation L L^T = P A P^T of the
// reduced Newton matrix that works on 3x3 node blocks (unknowns 3i, 3i+1, 3i+2 belong to
// node i). Exported only so that the unit tests can reach it.
//
// Why blocks: every node of the cloth carries three unknowns and every coupling of two nodes
// couples all of them, so the scalar structure of L is the node structure of L with each
// entry blown up to a dense 3x3 block. Ordering, elimination tree and symbolic factorisation
// on the node graph are 9x smaller, and the numeric kernels run on fixed-size 3x3 blocks
// (unrolled, no index chasing per scalar) instead of Eigen's scalar simplicial loops. The
// blocks are stored with each column padded to 4 rows, and the loops over a column's
// blocks are chosen at run time (block_kernels.hpp: AVX2 + FMA where the CPU has them).
// Measured on a 50 x 50-node grid matrix (2026-12-22): a factorisation 3.2 ms serial with
// the AVX2 loops against 5.5-6.0 ms with the 3x3 blocks before, a solve 0.25 against 0.35 ms.
//
// Algorithms (node level, blocks in place of scalars):
//   - ordering: approximate minimum degree (Amestoy, Davis & Duff 1996) via Eigen's
//     AMDOrdering on the node graph;
//   - elimination tree and row structure by row subtrees: Davis, "Direct Methods for Sparse
//     Linear Systems", SIAM 2006, sec. 4.1 (cs_etree) and 4.2 (cs_ereach);
//   - numeric: left-looking (column) Cholesky, Davis 2006 sec. 4.8, with Liu's linked lists
//     of the columns that update each column (as in Ng & Peyton 1993, "Block sparse Cholesky
//     algorithms on advanced uniprocessor computers", SIAM J. Sci. Comput. 14(5)).
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/integrate/block_kernels.hpp"
#include "fabricdrape/integrate/export.hpp"

namespace fabricdrape {
namespace detail {

/// Sparse L L^T of a symmetric positive definite matrix made of 3x3 node blocks.
///
/// Usage like Eigen's SimplicialLLT: analyze_pattern(A) once per sparsity pattern, then
/// factorize(A) for each new set of values on that pattern, then solve(b).
/// A: n x n, n = 3 * nodes, column-major, FULL symmetric storage (both triangles stored);
/// only the entries of the lower block triangle (node row >= node column, and within a
/// diagonal block row >= column) are read. Entries missing from a block that is present are
/// treated as zeros, so a pattern that is not blockwise full is still factorised exactly.
class FABRICDRAPE_CVODE_API BlockCholesky {
 public:
  using SparseMatrixD = Eigen::SparseMatrix<double>;

  /// `kernels`: the block loops of the numeric factorisation (block_kernels.hpp; the fastest
  /// this CPU runs by default). Different kernels round differently, so their factors agree
  /// only to rounding; one kernel gives the same factor with or without lanes.
  explicit BlockCholesky(BlockKernels kernels = best_block_kernels()) : kernels_(kernels) {}

  /// Orders the node graph (AMD), builds the node elimination tree, the block structure of L
  /// and the map from A's stored values to L's blocks. Throws InvalidInput if A is not square
  /// or n % 3 != 0 (naming n).
  void analyze_pattern(const SparseMatrixD& A);

  /// Numeric factorisation of A, which must have the pattern given to analyze_pattern (same
  /// n and number of stored entries, checked; same positions, not checked). Returns false
  /// (and leaves the object unable to solve) if A is not positive definite: a pivot that is
  /// not finite or not > 0. No heap allocation.
  /// The columns are factorised in three groups planned by analyze_pattern: two disjoint
  /// sets of elimination subtrees (independent of each other: a column is updated only by
  /// its descendants), then the columns above them (the top), whose updates are summed in
  /// two lanes: lane 0 takes those from the first set and from every other top column,
  /// lane 1 the rest. With `lanes` the two sets, and then the two lanes of each top column,
  /// run side by side; the arithmetic is the same either way, so the factor is
  /// bit-identical.
  bool factorize(const SparseMatrixD& A, TaskPair* lanes = nullptr);

  /// Estimated shares of the factorisation's work (block updates) in the two subtree sets
  /// and in the columns above them (sum 1; {1, 0, 0} before analyze_pattern).
  std::array<double, 3> lane_work_fractions() const { return lane_work_; }

  /// x = A^{-1} b (both n); requires a successful factorize(). Allocates the result.
  Eigen::VectorXd solve(const Eigen::Ref<const Eigen::VectorXd>& b) const;

  /// x = A^{-1} b without heap allocation (x, b: n; may alias). Requires factorize() true.
  void solve_into(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) const;

  /// True after a successful factorize() (and until the next analyze_pattern/factorize).
  bool factorized() const { return factorized_; }
  /// Number of unknowns n (0 before analyze_pattern).
  Eigen::Index rows() const { return 3 * nodes_; }
  /// Number of 3x3 blocks in L, diagonal blocks included.
  Eigen::Index block_nonzeros() const { return static_cast<Eigen::Index>(Li_.size()); }
  /// Scalar non-zeros of L (lower triangle, 9 per off-diagonal block, 6 per diagonal block),
  /// comparable with Eigen's SimplicialLLT::matrixL().nonZeros().
  Eigen::Index scalar_nonzeros() const { return 9 * block_nonzeros() - 3 * nodes_; }

 private:
  int nodes_ = 0;
  Eigen::Index a_nonzeros_ = -1;  // A's stored entries at analysis (pattern check)
  std::vector<int> perm_;         // perm_[new node] = old node
  std::vector<int> Lp_;           // block column pointers of L (nodes_ + 1)
  std::vector<int> Li_;           // block row (new node index) of each block; diagonal first
  BlockKernels kernels_;
  std::vector<double> Lx_;        // kBlockDoubles per block (block_kernels.hpp)
  std::vector<double> Dinv_;      // 9 doubles per node: inverse of the diagonal block L_jj
  // A's stored values by L's block column j: W[dst_[e]] = A.valuePtr()[src_[e]] for e in
  // [col_entry_[j], col_entry_[j + 1]) loads column j into the accumulator W.
  std::vector<int> src_, dst_, col_entry_;
  // Workspace of factorize (sized in analyze_pattern).
  std::vector<double> W_;         // dense block column accumulator, a stored block per node
  std::vector<int> next_, link_;
  std::vector<int> head_[2];      // per lane: heads of Liu's update lists
  std::vector<double> W1_;        // lane 1's accumulator (lane 0 uses W_)
  std::vector<int> group_cols_[3];  // columns of the two subtree sets and of the top, ascending
  std::vector<char> top_lane_;      // per top column: the lane that owns and finishes it
  std::array<double, 3> lane_work_{{1.0, 0.0, 0.0}};

  // Splits the elimination tree (parent[j], -1 at a root) into the three column groups and
  // the top columns between the lanes.
  void plan_groups(const std::vector<int>& parent);
  // Column j of A (with_A; else zeros) into the accumulator W, on column j's pattern.
  void load_column(int j, const double* Ax, bool with_A, double* W) const;
  // W -= the updates of column j by lane L's columns on its list at j; they move on.
  void update_column(int L, int j, double* W);
  // L(:, j) from the summed column W; j joins lane L's lists. False at a pivot <= 0.
  bool finish_column(int L, int j, const double* W);
  // The columns of subtree set g (lane g), in order. False at a pivot <= 0.
  bool factor_subtrees(int g, const double* Ax);
  // Lane L's part of top column j (A's values if it owns j, its updates), into its W.
  void accumulate_top_column(int L, int j, const double* Ax);
  // The owner of top column j adds the other lane's part and finishes it.
  bool finish_top_column(int j);
  mutable std::vector<double> y_;  // solve workspace, n
  bool factorized_ = false;
};

}  // namespace detail
}  // namespace fabricdrape
