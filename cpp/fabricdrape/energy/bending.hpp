// Orthotropic bending energy of the cloth: 1/2 kappa^T C_B kappa per unit rest area
// (seed paper Wu, Au & Yuen 2003, eq. 1; tensor C_B of eq. 8, docs/fabric-model.md), with
// kappa the change of the second fundamental form in each triangle's warp/weft frame.
//
// Each triangle's curvature is the discrete divergence theorem over the triangle,
// kappa_f = 1/A_f sum_edges l_i sigma_i nu_i nu_i^T (Onate & Zarate 2000, BST), with the
// normal slope sigma_i at each edge midpoint taken as the average of the two six-node
// quadratic patches (Phaal & Calladine 1992) of the triangles sharing the edge, written
// through the exact hinge (dihedral) angles. Exact for quadratic surfaces on any mesh AND
// conservative (single-valued edge slopes), which removes the checkerboard mode that the
// plain patch curvature has on alternating-diagonal meshes. Formulas, the mode, the hinge
// function and the free-edge rule: see bending.cpp.
#pragma once

#include <Eigen/Core>
#include <cstddef>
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
  /// Appends d2E/dx2 (N/m) as triplets, one 3x3 block per coupled node pair (summed here
  /// over the triangles; a triangle couples its stencil of up to 12 nodes: corners, the 3
  /// nodes across its edges and the 6 nodes across its neighbours' other edges). The
  /// pattern does not depend on x. Without `project_psd` the Hessian is exact. With
  /// `project_psd` it is the Gauss-Newton part J^T K J (J = d psi / dx of the element's
  /// hinges, K = A L^T C_B L >= 0), positive semi-definite by construction and much cheaper
  /// than an eigen-projection; it drops the term sum_e (dE/dpsi_e) d2 psi_e / dx2, which
  /// vanishes at the flat state. Same errors as value().
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  /// Appends only the node-diagonal 3x3 blocks of the Gauss-Newton Hessian (the blocks
  /// add_hessian(x, hess, true) puts on the diagonal), one block per node, N/m. Positive
  /// semi-definite (diagonal blocks of a PSD matrix). An approximate Newton matrix: bending
  /// is the softest force of a cloth (mesh-scale frequencies of tens of rad/s against 1e4
  /// for the membrane), so dropping its couplings barely changes Newton's contraction, while
  /// the 12-node stencil made the factorisation's fill several times that of the 3-node
  /// membrane stencil. Same errors as value().
  void add_hessian_node_blocks(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess) const;

  /// Per-triangle curvature change [k11, k22, 2 k12] in the warp/weft frame, #F x 3, 1/m.
  /// Sign: positive k11 when the surface bends towards the triangle normal
  /// (x1 - x0) x (x2 - x0) along the warp. On a free-edge triangle the slope across the free
  /// edge minimises the element energy (no normal moment across it, bending.cpp). Same
  /// errors as value().
  Eigen::MatrixX3d curvatures(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  HingeFunction hinge_function() const { return hinge_; }

  class Shared;  // a value or gradient with its hinge angles shared out (bending_shared.hpp)

 private:
  static constexpr int kMaxNodes = 12;   // element stencil: nodes
  static constexpr int kMaxHinges = 9;   // element stencil: interior edges (hinges)
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat3x9 = Eigen::Matrix<double, 3, 9>;
  using Vec36 = Eigen::Matrix<double, 36, 1>;
  using Mat36 = Eigen::Matrix<double, 36, 36>;
  using Mat36x9 = Eigen::Matrix<double, 36, 9>;
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  using Mat12 = Eigen::Matrix<double, 12, 12>;

  // An interior edge: nodes (a, b) of the edge, c opposite in its first triangle, d opposite
  // in the second; psi = g(theta / 2) with theta the dihedral angle, positive when d lies on
  // the normal side of triangle (a, b, c).
  struct Hinge {
    int node[4];
    int tri[2];
  };
  // Per-triangle element data in three arrays, by the passes that read them: every value,
  // gradient and Hessian pass reads ElementCurvature (kappa = L psi, E = 1/2 kappa^T AC
  // kappa); the Hessian passes also read the stencil (Element), and the full Hessian the
  // element's block positions (block_). Kept apart, a pass streams only what it uses
  // (bending.cpp, "Memory layout"). Unused slots are -1 (nodes, hinges) or 0 (L).
  struct ElementCurvature {
    Mat3x9 L;                  // psi (local hinges) -> kappa Voigt, 1/m
    // A_f C_B, N*m^3: E_f = 1/2 kappa^T AC kappa = 1/2 psi^T K psi with K = L^T AC L. The
    // products go through L and AC (rank 3) rather than the 9 x 9 K: a third of the memory
    // streamed per element and fewer operations in every pass.
    Eigen::Matrix3d AC;
    int hinge[kMaxHinges];     // global hinge (edge) index of each local hinge column
    int num_hinges = 0;
  };
  struct Element {
    int node[kMaxNodes];       // global node of each local node slot
    int slot[kMaxHinges][4];   // local node slots of each local hinge's (a, b, c, d)
    int num_nodes = 0;
    int owned[3];              // local hinge columns whose d2 psi term this element adds
    int num_owned = 0;
  };
  // Per-call hinge values, per mesh edge (struct of arrays: the element passes read psi
  // alone): psi, dpsi/dtheta, d2psi/dtheta2 and, when gradients are asked for,
  // dtheta/dx (a, b, c, d).
  struct HingeValues {
    std::vector<double> psi, dps, d2ps;
    std::vector<Vec12> grad;
  };

  // Fills psi (and with `grad`, dps, d2ps, dtheta/dx) of every hinge; throws SimulationError
  // on a collapsed or non-finite hinge.
  void eval_hinges(const double* x, bool grad, HingeValues& hs) const;
  // eval_hinges in two parts: the arrays sized (and zeroed), then the interior hinges
  // interior_[first, last) evaluated (each writes only its own entries).
  void size_hinges(bool grad, HingeValues& hs) const;
  void eval_hinge_range(const double* x, bool grad, HingeValues& hs, size_t first,
                        size_t last) const;
  size_t num_interior_hinges() const { return interior_.size(); }
  // psi, dps, d2ps of hinge e from its angle (rad); throws where the hinge function is
  // infinite.
  void set_hinge(int e, double theta, HingeValues& hs) const;
  // value() and add_gradient() from the hinge values at x.
  double value_from_hinges(const HingeValues& hs) const;
  void add_gradient_from_hinges(const HingeValues& hs, Eigen::Ref<Eigen::VectorXd> grad) const;
  // kappa_f = L psi of element e (Voigt, 1/m).
  Eigen::Vector3d curvature(const ElementCurvature& e, const HingeValues& hs) const;
  // J = d psi / dx of the element's hinges (36 x 9, zero beyond its nodes and hinges).
  void hinge_jacobian(const ElementCurvature& c, const Element& e, const HingeValues& hs,
                      Mat36x9& J) const;
  // m_e = dE/dpsi_e summed over the elements, #hinges.
  double moments(const HingeValues& hs, std::vector<double>& m) const;
  void check_x(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // InvalidInput unless grad has 3 #V entries (check_x has checked x has them).
  void check_grad(const Eigen::Ref<const Eigen::VectorXd>& grad) const;

  int num_nodes_;
  std::vector<Hinge> hinges_;  // indexed by mesh edge; boundary edges have node[0] = -1
  std::vector<int> interior_;  // indices of the interior edges (real hinges)
  std::vector<ElementCurvature> curv_;  // per triangle
  std::vector<Element> elements_;       // per triangle
  // Per triangle, kMaxNodes^2 entries: node slot pair (a, b) -> index into the block pattern.
  std::vector<int> block_;
  // Sparsity pattern of the Hessian in 3x3 node blocks (row node, column node): add_hessian
  // sums the element blocks into it and emits each block once (6x fewer triplets than one
  // 36x36 block per element).
  std::vector<int> block_row_, block_col_;
  HingeFunction hinge_;
  bool batch_ = false;  // hinge angles four at a time (hinge_batch.hpp; this CPU has AVX2)
};

}  // namespace fabricdrape
