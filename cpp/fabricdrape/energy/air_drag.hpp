// Aerodynamic (pressure) drag of still air on the cloth's triangles, as a force.
//
// A cloth moving through air feels a pressure drag along its normal, quadratic in the normal
// speed. Per triangle t with nodes (0, 1, 2) at x_k moving at v_k:
//
//   a   = (x1 - x0) x (x2 - x0) / 2      area vector, |a| = A the area, a / |a| = n
//   vb  = (v0 + v1 + v2) / 3             the triangle's mean velocity (air at rest)
//   s   = a . vb = A (n . vb)            area-weighted normal speed, m^3/s
//   F_t = -k |s| s a / |a|^2,  k = rho_air C_d / 2
//       = -(rho_air C_d / 2) A |v_n| v_n n,   v_n = n . vb,
//
// the drag law of a flat plate normal to the flow (Hoerner 1965, "Fluid-Dynamic Drag",
// ch. 3), applied per triangle with the normal component of its velocity only (the
// tangential skin friction of a cloth is one to two orders smaller and is left out). Each
// node of t gets F_t / 3. The power sum_i F_i . v_i = F_t . vb = -k |s|^3 / |a|^2 <= 0:
// drag only dissipates, so the system stays passive (the energy guard's premise,
// sim/cloth_problem.hpp). F is C1 in v (|s| s) and vanishes with the area (|F_t| = k A v_n^2).
//
// Why it matters for a drape: without it a falling cloth has no terminal speed. A flat
// 0.125 kg/m^2 sheet in air falls at most at sqrt(2 rho_A g / (rho_air C_d)) ~ 1.3 m/s, and
// the free edges of Example 1 whipped at 3-4 m/s around the sphere with the weak
// mass-proportional damping alone (alpha = 0.5 1/s gives 0.04 of this drag's force at 4 m/s).
//
// Jacobians (exact):
//   dF_i/dv_j = -(2 k |s| / (9 |a|^2)) a a^T          symmetric, negative semi-definite
//   dF_i/dx_j = (1/3) dF_t/da  D_j,
//   dF_t/da   = -k [ 2 |s| a vb^T / |a|^2 + |s| s (I / |a|^2 - 2 a a^T / |a|^4) ],
//   D_0 = [x2 - x1]x / 2,  D_1 = [x0 - x2]x / 2,  D_2 = [x1 - x0]x / 2   (da/dx_j; [u]x y = u x y).
// A triangle of zero area contributes nothing (its force tends to 0 with the area).
#pragma once

#include <Eigen/Core>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Density of dry air at 20 degC and 101.325 kPa, kg/m^3 (ISO 2533 standard atmosphere
/// gives 1.225 at 15 degC; ideal gas at 293.15 K: 1.204).
inline constexpr double kAirDensity_kg_m3 = 1.204;
/// Pressure drag coefficient of a square flat plate normal to the flow, dimensionless
/// (Hoerner 1965, "Fluid-Dynamic Drag", ch. 3: 1.17). Porous or crumpled cloth lies lower.
inline constexpr double kFlatPlateDragCoefficient = 1.17;

/// Parameters of the air drag; 0 for either switches it off.
struct AirDragParameters {
  double air_density_kg_m3 = kAirDensity_kg_m3;       ///< rho_air, kg/m^3, finite, >= 0
  double drag_coefficient = kFlatPlateDragCoefficient;  ///< C_d, dimensionless, finite, >= 0
};

/// Normal pressure drag of still air on the triangles of a cloth. Immutable.
class AirDrag {
 public:
  /// Throws InvalidInput naming a negative or non-finite parameter.
  AirDrag(const ClothMesh& mesh, AirDragParameters params = {});

  /// False when rho_air C_d = 0 (every method then adds nothing).
  bool active() const { return k_ > 0; }
  const AirDragParameters& parameters() const { return params_; }

  /// The drag force (3 #V, N) at positions x (3 #V, m) and velocities v (3 #V, m/s).
  /// Throws InvalidInput for wrong sizes.
  Eigen::VectorXd force_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& v) const;
  /// Adds the force to f (3 #V, N).
  void add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> f) const;
  /// Appends dF/dv (3 #V x 3 #V, N s/m): a symmetric NSD 9 x 9 block per triangle.
  void add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const;
  /// Appends dF/dx (3 #V x 3 #V, N/m): a 9 x 9 block per triangle, not symmetric.
  void add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const;
  /// Triangle f's velocity Jacobian in rank-one form: returns c (N s/m^5, <= 0) and sets
  /// `a` (the area vector, m^2) so that dF_i/dv_j = c a a^T for each pair of its corners
  /// (0 at zero area or zero normal speed; 0 with a = 0 when inactive). x, v: packed
  /// (3 #V), unchecked.
  double element_velocity_jacobian(const double* x, const double* v, int f,
                                   Eigen::Vector3d& a) const;
  int num_triangles() const { return static_cast<int>(F_.rows()); }
  /// The dissipated power sum_i F_i . v_i, W (<= 0).
  double power_W(const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v) const;

 private:
  void check_sizes(const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& v) const;
  // The rank-one coefficient c of dF_i/dv_j = c a a^T from |s| (m^3/s) and |a|^2 (m^4).
  double velocity_coefficient(double abs_s, double aa) const;
  // One pass over the triangles; each non-null output is accumulated.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& v, double* f, Triplets* jv,
                Triplets* jx) const;

  Eigen::MatrixX3i F_;
  int num_nodes_ = 0;
  AirDragParameters params_;
  double k_ = 0.0;  // rho_air C_d / 2, kg/m^3
};

}  // namespace fabricdrape
