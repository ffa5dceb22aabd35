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
