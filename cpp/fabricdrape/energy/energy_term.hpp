// The interface every conservative energy term of the cloth implements.
//
// Each term lives in its own file with value, gradient and Hessian together, and has its
// own finite-difference test (tests/cpp/energy/). Positions are packed: node i is at
// x[3i], x[3i+1], x[3i+2], in metres, world frame. Energies are in J, gradients in J/m
// (= N), Hessians in J/m^2 (= N/m), both with respect to x.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace fabricdrape {

using Triplets = std::vector<Eigen::Triplet<double>>;

/// Appends the 3 x 3 blocks of an element Hessian H (3K x 3K, over the K nodes `nodes`, in
/// that order) as triplets at the nodes' rows and columns; blocks that are exactly zero
/// (e.g. a point-vertex contact touches only two nodes) are skipped.
template <int K>
void append_node_blocks(const Eigen::Matrix<double, 3 * K, 3 * K>& H, const int (&nodes)[K],
                        Triplets& out) {
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) {
      const auto blk = H.template block<3, 3>(3 * a, 3 * b);
      if (blk.isZero(0.0)) continue;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out.emplace_back(3 * nodes[a] + i, 3 * nodes[b] + j, blk(i, j));
    }
}

class EnergyTerm {
 public:
  virtual ~EnergyTerm() = default;
  /// Short name for statistics and messages, e.g. "membrane".
  virtual std::string name() const = 0;
  /// Energy at positions `x` (3*#V), J.
  virtual double value(const Eigen::Ref<const Eigen::VectorXd>& x) const = 0;
  /// Adds dE/dx (3*#V, N) to `grad`.
  virtual void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                            Eigen::Ref<Eigen::VectorXd> grad) const = 0;
  /// Appends d2E/dx2 (3*#V x 3*#V, N/m) as triplets, duplicates summed by the caller.
  /// With `project_psd`, each element's block is projected to the nearest positive
  /// semi-definite matrix (eigenvalues clamped at 0) so that the implicit solve stays SPD.
  virtual void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                           bool project_psd) const = 0;
};

}  // namespace fabricdrape
