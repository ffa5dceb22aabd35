// The in-plane (membrane) strain energy of the cloth: orthotropic St. Venant-Kirchhoff on
// linear triangles, in the warp/weft material frame of each triangle's panel.
//
// Source: seed paper (Wu, Au & Yuen 2003), eq. 1, membrane part
//   U = 1/2 eps : C_G : eps  per unit rest area,
// with eps the Green strain of the surface metric, eps = (G - G0)/2, and C_G the Voigt
// tensor [11, 22, 12] with engineering shear gamma12 = 2 eps12 (seed eq. 7;
// docs/fabric-model.md, "Energy density"). On a linear triangle the deformation gradient is
// constant, so the element energy is exactly A0 * 1/2 e^T C e.
//
// The model is linear in Green strain: a uniaxial strip pulled along the warp has
// S11 / E11 = D1 at any stretch, while its nominal force per width over engineering strain
// grows like D1 * lambda (lambda + 1) / 2 (15.5 % stiffer at 10 %). A reflected triangle has
// the same metric as the original, so in 3D a fold costs no membrane energy: resisting folds
// is the bending term's job.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Per-triangle strain measures of a deformed cloth, for metrics and output.
struct MembraneStrains {
  /// #F x 3 Green strain in the material frame, [E11 (warp), E22 (weft), gamma12 = 2 E12].
  Eigen::MatrixX3d green;
  /// #F, the larger eigenvalue of the 2x2 Green strain tensor [[E11, E12], [E12, E22]].
  Eigen::VectorXd max_principal;
  /// Largest max_principal over all triangles (dimensionless).
  double max_strain = 0.0;
  /// Rest-area-weighted mean of max_principal (dimensionless).
  double mean_strain = 0.0;
};

/// Orthotropic St. Venant-Kirchhoff membrane energy (seed eq. 1) of a ClothMesh. Immutable:
/// the rest shape (inverse rest edge matrices, areas) is precomputed once.
class MembraneEnergy : public EnergyTerm {
 public:
  /// 9 x 9 Hessian of one triangle, dofs ordered [x_a, x_b, x_c] (corners in triangle order,
  /// x, y, z each), N/m.
  using ElementHessian = Eigen::Matrix<double, 9, 9>;

  /// `mesh`: rest geometry; its per-corner material coordinates (warp, weft) define the rest
  ///   metric, so the grain angle is already applied.
  /// `C_membrane_N_per_m`: one 3x3 membrane tensor per panel of `mesh` (mesh.panels()
  ///   order), Voigt [11, 22, 12] with engineering shear, N/m, e.g. Fabric::C_membrane().
  /// Throws InvalidInput (all violations at once) when the count does not match the panels or
  /// a tensor is non-finite, not symmetric (relative 1e-12) or not positive definite.
  MembraneEnergy(const ClothMesh& mesh, std::vector<Eigen::Matrix3d> C_membrane_N_per_m);

  std::string name() const override { return "membrane"; }
  /// Total membrane energy, J. Throws InvalidInput if x is not 3*#V finite values.
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  /// Adds dE/dx (3*#V, N) to `grad`. Throws InvalidInput on sizes or non-finite x.
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Appends 81 triplets per triangle (3*#V x 3*#V, N/m). With `project_psd` every element
  /// block is replaced by its nearest PSD matrix (eigenvalues < 0 set to 0).
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  /// Energy of triangle `f` alone, J. Checks the size of x and the range of f (InvalidInput)
  /// but, to stay O(1), not that x is finite.
  double element_value(const Eigen::Ref<const Eigen::VectorXd>& x, int f) const;
  /// Hessian of triangle `f` alone (see ElementHessian), N/m, optionally PSD-projected.
  /// Checks as element_value.
  ElementHessian element_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, int f,
                                 bool project_psd) const;

  /// The Newton matrix's form of the Hessian (N/m), PSD without an eigendecomposition: the
  /// material part A0 B^T C B plus the geometric part with the stress S replaced by its
  /// tensile part S+ = V max(Lambda, 0) V^T, i.e. the exact Hessian minus
  /// A0 (G (S - S+) G^T) (x) I3. Equal to the exact Hessian on a triangle whose stress is
  /// PSD (stretched both ways). Dropping the compressive geometric stiffness of a buckling
  /// membrane is Choi & Ko 2002 ("Stable but responsive cloth", ACM TOG 21(3), sec. 4).
  /// Measured on Example 1 without self-collision (50 x 50, 2 s, side by side on the
  /// 2-core machine): 11.5 s in Jacobians against 23.5 s with the nearest-PSD projection
  /// of add_hessian, 1,709 steps against 1,758, 56 s against 66 s wall. Checks as
  /// element_value.
  ElementHessian element_newton_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, int f) const;
  /// element_newton_hessian of every triangle, appended as add_hessian does (81 triplets per
  /// triangle).
  void add_newton_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess) const;

  /// Green strains and principal strains of every triangle at positions x (3*#V, m).
  MembraneStrains strains(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  /// Adds the strain-rate (viscous) membrane force -beta A0 B^T C_G B v per triangle
  /// (B = de/dx; Baraff & Witkin 1998, sec. 4.5) at positions x (3 #V, m) and velocities v
  /// (3 #V, m/s) to F (3 #V, N). beta_s (s) scales the elastic tensor into a viscous one.
  void add_strain_rate_damping(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& v, double beta_s,
                               Eigen::Ref<Eigen::VectorXd> F) const;
  /// Appends its exact velocity Jacobian -beta A0 B^T C_G B (N s/m, symmetric NSD) as
  /// triplets, 81 per triangle.
  void add_strain_rate_damping_jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        double beta_s, Triplets& dFdv) const;
  /// Appends its position Jacobian dF_d/dx (N/m, not symmetric) at velocities v, 81 per
  /// triangle.
  void add_strain_rate_damping_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                                          const Eigen::Ref<const Eigen::VectorXd>& v,
                                          double beta_s, Triplets& dFdx) const;

  /// The three Jacobians of triangle `f` the Newton matrix needs, computed together: they
  /// share the kinematics (F, B = de/dx, G), which the separate calls above recompute three
  /// times. `H`: the elastic Hessian as element_newton_hessian(x, f) when `project_psd`,
  /// else element_hessian(x, f, false) (N/m); `Dv`: the
  /// strain-rate damping's velocity Jacobian -beta A0 B^T C_G B (N s/m); `Dx` (skipped when
  /// null): its position Jacobian at velocities v (N/m), each 9 x 9 in the dof order of
  /// ElementHessian. Values equal those of add_newton_hessian (add_hessian without
  /// `project_psd`) / add_strain_rate_damping_jacobian(_x)
  /// (tested). No checks (hot loop): x and v must be 3 #V and finite, 0 <= f < num_triangles().
  void element_newton_jacobians(const double* x, const double* v, int f, double beta_s,
                                bool project_psd, ElementHessian& H, ElementHessian& Dv,
                                ElementHessian* Dx) const;

  /// Node indices of triangle f's corners (the dof order of ElementHessian).
  std::array<int, 3> triangle(int f) const { return {tris_(f, 0), tris_(f, 1), tris_(f, 2)}; }
  int num_nodes() const { return num_nodes_; }
  int num_triangles() const { return static_cast<int>(tris_.rows()); }
  /// Inverse rest edge matrix of triangle f, Dm^-1 with Dm = [X_b - X_a, X_c - X_a] in the
  /// material frame, 1/m.
  const Eigen::Matrix2d& rest_inverse(int f) const { return dm_inv_[f]; }
  /// The membrane tensors, one per panel, N/m.
  const std::vector<Eigen::Matrix3d>& C_membrane_N_per_m() const { return C_; }

 private:
  void check_positions(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  void check_element(const Eigen::Ref<const Eigen::VectorXd>& x, int f) const;
  double element_value_unchecked(const Eigen::Ref<const Eigen::VectorXd>& x, int f) const;
  // `tensile_stress`: the Newton form (element_newton_hessian) instead of the exact one.
  ElementHessian element_hessian_unchecked(const Eigen::Ref<const Eigen::VectorXd>& x, int f,
                                           bool project_psd, bool tensile_stress = false) const;
  void append_element(int f, const ElementHessian& H, Triplets& hess) const;

  int num_nodes_;
  Eigen::MatrixX3i tris_;                 // #F x 3 node indices
  std::vector<Eigen::Matrix2d> dm_inv_;   // #F, 1/m
  Eigen::VectorXd area_;                  // #F, rest area, m^2
  std::vector<int> panel_;                // #F, index into C_
  std::vector<Eigen::Matrix3d> C_;        // per panel, N/m
};

}  // namespace fabricdrape
