// Orthotropic bending energy of the cloth: 1/2 kappa^T C_B kappa per unit rest area
// (seed paper Wu, Au & Yuen 2003, eq. 1; tensor C_B of eq. 8, docs/fabric-model.md), with
// kappa the change of the second fundamental form in each triangle's warp/weft frame.
//
// The discrete second fundamental form of each triangle comes from a quadratic patch through
// the triangle and the three nodes opposite its edges (Phaal & Calladine 1992; Onate & Zarate
// 2000), with the out-of-plane heights of those nodes written through the exact hinge
// (dihedral) angles. Exact for quadratic surfaces on any mesh. Formula, hinge function,
// free-edge rule and why not the averaged mid-edge operator: see bending.cpp.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// How a hinge with dihedral angle theta sets the height of the opposite node above the
/// triangle plane: z = hbar * 2 g(theta / 2), hbar its rest distance from the edge
/// (see bending.cpp for the trade-offs near theta = pi).
enum class HingeFunction {
  kAngle,  ///< g(a) = a: finite, monotone, exact turning angle of a crease (default)
  kSin,    ///< g(a) = sin a (the mid-edge unit-normal rotation of libshell's Sin variant)
  kTan,    ///< g(a) = tan a (Grinspun et al. 2006, libshell's Tan variant); infinite at pi
};

/// Bending energy of a ClothMesh whose rest shape is flat (B0 = 0).
///
/// Energy E = sum_f A_f * 1/2 kappa_f^T C_B(panel f) kappa_f, J, with A_f the rest area
/// (m^2) and kappa_f = [k11, k22, 2 k12] (1/m) in the warp/weft frame of triangle f.
/// Immutable after construction; all methods are const and thread-compatible.
class BendingEnergy : public EnergyTerm {
 public:
  /// Everything needed from `mesh` is copied: the mesh need not outlive this object.
  /// `C_B_per_panel`: one 3x3 bending tensor (N*m, Voigt [11,22,12], engineering twist, as
  /// Fabric::C_bending()) per mesh panel. Throws InvalidInput (all violations at once) if
  /// the count differs from mesh.panels().size(), or a tensor is non-finite, not symmetric
  /// (relative 1e-12) or not positive semi-definite.
  BendingEnergy(const ClothMesh& mesh, std::vector<Eigen::Matrix3d> C_B_per_panel,
                HingeFunction hinge = HingeFunction::kAngle);

  std::string name() const override { return "bending"; }

  /// Energy at packed positions `x` (3*#V, m), J. Throws InvalidInput on a wrong size,
  /// SimulationError when a triangle or hinge is collapsed (zero area: angle undefined) or
  /// x is not finite.
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  /// Adds dE/dx (3*#V, N) to `grad`. Same errors as value().
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Appends the exact d2E/dx2 (N/m) as triplets: one 18x18 block per triangle (its 3
  /// corners and up to 3 opposite neighbour nodes). With `project_psd`, each block's
  /// eigenvalues are clamped at 0 first. Same errors as value().
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  /// Per-triangle curvature change [k11, k22, 2 k12] in the warp/weft frame, #F x 3, 1/m.
  /// Sign: positive k11 when the surface bends towards the triangle normal
  /// (x1 - x0) x (x2 - x0) along the warp. On a free-edge triangle the unconstrained mode
  /// is the energy-minimising one (bending.cpp). Same errors as value().
  Eigen::MatrixX3d curvatures(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  HingeFunction hinge_function() const { return hinge_; }

 private:
  // Per-triangle element data, fixed size.
  struct Element {
    int node[6];            // 3 corners, then the node opposite edge i (or -1: boundary)
    Eigen::Matrix3d L;      // psi (3) -> kappa Voigt (3), 1/m: G Bmat^-1 diag(2 hbar)
    Eigen::Matrix3d K;      // A * L^T C_B L, J: E_f = 1/2 psi^T K psi
  };
  using Vec18 = Eigen::Matrix<double, 18, 1>;
  using Mat18 = Eigen::Matrix<double, 18, 18>;

  // psi_i = g(theta_i / 2) of the three edges of element f. With `dpsi`, also dpsi_i/dx in
  // the element's 18 local dofs (column i). With `hess` (needs `dpsi`), the exact element
  // Hessian d2/dx2 of 1/2 psi^T K psi.
  void element_psi(const Element& e, int f, const double* x, Eigen::Vector3d& psi,
                   Eigen::Matrix<double, 18, 3>* dpsi, Mat18* hess) const;
  void check_x(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  int num_nodes_;
  std::vector<Element> elements_;
  HingeFunction hinge_;
};

}  // namespace fabricdrape
