// The membrane's share of the Newton matrix, written straight into a BlockPattern.
//
// Per triangle the Newton matrix needs three 9 x 9 Jacobians of the membrane: its elastic
// Hessian (K -= H), and the strain-rate damping's velocity and position Jacobians (C += Dv,
// K += Dx). Going through triplets cost 243 triplets (16 bytes each) per triangle, written,
// copied (K = -H), looked up and summed: 1.2 million per Jacobian of Example 1. Here the
// three come from one fused element evaluation (MembraneEnergy::element_newton_jacobians) and
// are added at block positions precomputed once per triangle. The air drag's velocity
// Jacobian (energy/air_drag.hpp), another 9 x 9 block per triangle at the same positions,
// is added to C in the same pass.
#pragma once

#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "fabricdrape/energy/air_drag.hpp"
#include "fabricdrape/energy/membrane.hpp"
#include "fabricdrape/sim/block_pattern.hpp"

namespace fabricdrape {

/// Adds a MembraneEnergy's Newton-matrix terms into K and C laid out by a BlockPattern of the
/// same mesh. Immutable after construction; both arguments must outlive it.
class MembraneAssembly {
 public:
  /// Precomputes, per triangle, the value positions of its 9 node blocks in `pattern`.
  /// Throws SimulationError if a triangle's block is missing (pattern of another mesh).
  MembraneAssembly(const MembraneEnergy& membrane, const BlockPattern& pattern);

  /// K += -H + Dx (N/m) and C += Dv (N s/m) for every triangle, at positions x (3 #V, m)
  /// and velocities v (3 #V, m/s), H PSD-projected with `project_psd`, damping coefficient
  /// beta_s (s; 0 skips both damping terms). Without `damping_dx` the damping's position
  /// Jacobian Dx is left out (K += -H): the damping force is then linearised at frozen
  /// geometry, as a Newton matrix may be (see ClothProblem::force_jacobians for why). K and
  /// C must have the pattern's layout (BlockPattern::set_zero). No per-element allocation.
  /// With `drag` (a drag of the same mesh), C += its dF/dv as well.
  void add(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
           double beta_s, bool project_psd, bool damping_dx, Eigen::SparseMatrix<double>& K,
           Eigen::SparseMatrix<double>& C, const AirDrag* drag = nullptr) const;

 private:
  const MembraneEnergy& membrane_;
  // Per triangle: position of block (corner a, corner b) at [3 b + a], and the column
  // stride of corner b's node at stride_[3 f + b].
  std::vector<std::array<Eigen::Index, 9>> pos_;
  std::vector<Eigen::Index> stride_;
};

}  // namespace fabricdrape
