// A fixed sparsity pattern of 3x3 node blocks for the Jacobians of a cloth, with direct
// scatter of triplets into it.
//
// Every Jacobian term of a ClothModel couples only nodes that share a triangle (membrane,
// its strain-rate damping) or a node with itself (contact, friction, contact damping, the
// Newton form of bending: JacobianKind::newton). So the pattern is fixed by the mesh: the
// 1-ring blocks, all 3x3, symmetric. Assembling K and C into it directly replaces Eigen's
// setFromTriplets (15 % of Example 1's wall time, measured with perf) and the transposed
// sums of the symmetrisation, and keeps the factorisation's symbolic analysis valid.
#pragma once

#include <Eigen/SparseCore>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// The 1-ring block pattern of a mesh (n = 3 #V rows and columns). Immutable.
class BlockPattern {
 public:
  explicit BlockPattern(const ClothMesh& mesh);

  Eigen::Index size() const { return 3 * static_cast<Eigen::Index>(neighbors_.size()); }

  /// `out` := the sum of the triplets (3 #V square, same units as the triplets), with this
  /// pattern (explicit zeros kept) and, with `symmetrize`, replaced by (S + S^T) / 2. The
  /// first call allocates `out`'s pattern; later calls only write values. Returns false,
  /// leaving `out` unspecified, if a triplet lies outside the pattern (then use
  /// setFromTriplets).
  bool assemble(const Triplets& triplets, bool symmetrize, Eigen::SparseMatrix<double>& out) const;

  /// The positions of the last triplet list assembled with it, so that a list whose
  /// triplets come in the same order (the element terms do; contact terms vary) skips the
  /// lookups: per triplet index, its (row, col) and value position. Mutable state of one
  /// caller, kept outside the immutable pattern.
  struct Cache {
    std::vector<int> row, col;
    std::vector<Eigen::Index> pos;
  };
  /// As assemble() above, using and updating `cache`. With `outside` given, triplets (in
  /// range) that lie outside the pattern are appended there instead of failing, and `out`
  /// holds the rest (the caller adds them: self-contact pairs couple distant nodes); put
  /// such triplets last so the cached positions of the others stay valid.
  bool assemble(const Triplets& triplets, bool symmetrize, Eigen::SparseMatrix<double>& out,
                Cache& cache, Triplets* outside = nullptr) const;

  /// The pieces of assemble(), for callers that also write blocks directly:
  /// set_zero() gives `out` this pattern with all values 0 (allocating only the first time),
  /// add() scatters triplets into it (false if one lies outside the pattern and `outside` is
  /// null, as for assemble(); `out` must come from set_zero()), symmetrize() replaces it by (S + S^T) / 2.
  void set_zero(Eigen::SparseMatrix<double>& out) const;
  bool add(const Triplets& triplets, Eigen::SparseMatrix<double>& out, Cache& cache,
           Triplets* outside = nullptr) const;
  void symmetrize(Eigen::SparseMatrix<double>& out) const;

  /// Position in the value array of entry (3 i, 3 j) of the block of nodes (i, j), or -1 if
  /// the block is not in the pattern. Entry (3 i + r, 3 j + c) is at
  /// block_position(i, j) + r + c * column_stride(j).
  Eigen::Index block_position(int i, int j) const;
  /// Distance in the value array between columns 3 j + c and 3 j + c + 1 of node j's blocks.
  Eigen::Index column_stride(int j) const { return 3 * static_cast<Eigen::Index>(neighbors_[j].size()); }

 private:
  // Position in the value array of entry (r, c), or -1 outside the pattern.
  Eigen::Index position(int r, int c) const;

  std::vector<std::vector<int>> neighbors_;  // per node: sorted 1-ring incl. itself
  std::vector<int> outer_;                   // CSC column starts (n + 1)
  std::vector<int> inner_;                   // CSC row indices
  std::vector<Eigen::Index> transpose_;      // per value: position of the transposed entry
};

}  // namespace fabricdrape
