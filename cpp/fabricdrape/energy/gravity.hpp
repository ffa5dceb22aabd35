// The gravitational potential energy of the cloth's lumped node masses.
#pragma once

#include <Eigen/Core>
#include <string>

#include "fabricdrape/energy/energy_term.hpp"
#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// E = -sum_i m_i g . x_i (uniform field; world +Y up, so the default g points down -Y).
/// Linear in x: constant gradient -m_i g, zero Hessian. Immutable.
class GravityEnergy : public EnergyTerm {
 public:
  /// `masses_kg`: #V lumped node masses, kg (e.g. ClothMesh::lumped_masses_kg), each finite
  /// and >= 0. `g_m_s2`: gravitational acceleration, m/s^2, finite.
  /// Throws InvalidInput listing every bad mass (first 10) and a bad g.
  explicit GravityEnergy(Eigen::VectorXd masses_kg,
                         const Eigen::Vector3d& g_m_s2 = Eigen::Vector3d(0.0, -kStandardGravity_m_s2,
                                                                         0.0));

  std::string name() const override { return "gravity"; }
  /// -sum_i m_i g . x_i, J. Throws InvalidInput unless x has 3*#V finite values.
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  /// Adds -m_i g to node i of `grad` (3*#V, N).
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Appends nothing: the energy is linear in x. Still checks x.
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  int num_nodes() const { return static_cast<int>(m_.size()); }
  const Eigen::VectorXd& masses_kg() const { return m_; }  ///< #V, kg
  const Eigen::Vector3d& g_m_s2() const { return g_; }     ///< m/s^2
  double total_mass_kg() const { return total_mass_; }     ///< sum of masses, kg

 private:
  void check_positions(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  Eigen::VectorXd m_;
  Eigen::Vector3d g_;
  double total_mass_;
};

}  // namespace fabricdrape
