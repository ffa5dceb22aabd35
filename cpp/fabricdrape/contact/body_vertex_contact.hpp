// The contact barrier between the VERTICES of a rigid body mesh and the TRIANGLES of the
// cloth.
//
// Why. ContactBarrier keeps cloth NODES out of an obstacle's signed distance field, so on a
// coarse cloth (6 cm edges) a mannequin's shoulder or chest pokes through the interior of a
// cloth triangle, where nothing acts. IPC (Li et al. 2020, "Incremental Potential Contact",
// ACM TOG 39(4), sec. 4) closes the gap with point-triangle pairs: here every body vertex p
// (a fixed point during one evaluation; the body is rigid and posed by the caller) against
// every cloth triangle T = (a, b, c).
//
// Energy (IPC log barrier b of contact_barrier.hpp, Li et al. 2020 eq. 6):
//
//   E = kappa sum_(p, T) w_T b(g_pT),   g_pT = d(p, T) - thickness_m,
//   w_T = (m_a + m_b + m_c) / 3  (kg),
//
// d the exact point-triangle distance of primitive_distance.hpp (its type by Voronoi region,
// so E is C1 across types and C2 inside each), thickness_m the cloth's half thickness (the
// body surface has none). Only pairs with g < dhat contribute (b = 0 beyond). The weight
// w_T is the triangle's share of node mass, so, as in ContactBarrier, kappa is in 1/s^2
// (energy per kg per m^2) and the contact force scales with mass like gravity: the gap at
// which cloth rests on the body does not depend on the mesh resolution or the areal density.
// The default kappa is ContactBarrier's, kappa_for_rest_gap(dhat, 1/2, g): one pair carrying
// the weight w_T g rests at gap dhat/2; n pairs sharing that weight rest where
// G(s) = G(1/2) / n (contact_barrier.hpp), a larger gap, still below dhat.
//
// Derivatives are taken with respect to the cloth positions only (3 #V): per pair the
// gradient has the 9 entries of the triangle's nodes and the Hessian is the 9 x 9
// triangle-node block of the 12 x 12 point-triangle Hessian (the point is not a degree of
// freedom). The three nodes of a triangle are mutually adjacent, so every Hessian entry lies
// inside the mesh's 1-ring pattern (node i couples only with nodes sharing a triangle with
// i): callers that preallocate the 1-ring sparsity pattern rely on this. The force on the
// body, point_forces_N(), is minus the gradient with respect to the point; as d depends on
// differences of positions only, it is exactly minus the sum of the forces on the triangle's
// nodes (Newton's third law), and the pair's torques balance too.
//
// Limits. Admissibility is "every pair gap > 0" as in IPC: a state reached without CCD can
// have a body vertex already through a triangle and farther than thickness + dhat from it,
// which this term does not see; keep states intersection-free by CCD or small steps. Body
// edges against cloth edges (Li et al. 2020's edge-edge pairs) are body_edge_contact.hpp's
// job, cloth nodes against body triangles ContactBarrier's (signed distance). Cost (test_body_vertex_contact.cpp,
// 20,000 points under a 50 x 50 node cloth, 7,203 active pairs, 2-core machine): grid build
// 1.3 ms, broad phase 1.2 ms, value 0.8 ms, gradient 1.3 ms, Hessian 3.9 ms, 30 ms with the
// per-pair 9 x 9 eigen-clamping PSD projection (about 3.6 us a pair), which dominates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/contact/contact_barrier.hpp"
#include "fabricdrape/contact/feature_grid.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Parameters of the body-vertex barrier; lengths in m.
struct BodyVertexContactParameters {
  double dhat_m = kDefaultBarrierSupport_m;      ///< barrier support, m, > 0
  /// Cloth half thickness, m, >= 0: gap = d - thickness_m, the barrier is infinite at 0.
  double thickness_m = kDefaultContactOffset_m;
  /// Stiffness, 1/s^2 (energy per kg per m^2), > 0; if unset kappa_for_rest_gap(dhat,
  /// kDefaultRestGapFraction, kStandardGravity_m_s2), ContactBarrier's default.
  std::optional<double> kappa_1_s2;
};

/// One (body point, cloth triangle) pair within the support (0 < gap < dhat).
struct BodyVertexPair {
  int point = -1;                ///< row of points_W_m
  int triangle = -1;             ///< cloth triangle index
  int type = 0;                  ///< PointTriangleDistanceType (primitive_distance.hpp)
  double distance_m = 0.0;       ///< point-triangle distance d, m
  double gap_m = 0.0;            ///< d - thickness, m, in (0, dhat)
  double weight_kg = 0.0;        ///< w_T = (m_a + m_b + m_c) / 3, kg
  double normal_force_N = 0.0;   ///< -kappa w_T b'(gap) >= 0, N
};

/// Broad-phase candidates: (point, triangle) pairs whose point lies in the triangle's box
/// inflated by thickness + dhat; a superset of the pairs with gap < dhat.
using BodyVertexCandidates = std::vector<std::array<int, 2>>;

/// The barrier of fixed body points against the cloth's triangles. Immutable (points, masses
/// and parameters are fixed at construction; for a moving body build a new one per pose).
/// Every evaluation runs its own broad phase unless given candidates from candidates(x).
///
/// value() is +inf for an inadmissible state (some pair gap <= 0, or non-finite x);
/// add_gradient()/add_hessian()/active_pairs()/point_forces_N() throw SimulationError naming
/// the point, triangle and gap there, and InvalidInput for non-finite or wrongly sized x.
class BodyVertexContact : public EnergyTerm {
 public:
  using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

  /// `mesh`: the cloth (its triangles are used); `node_mass_kg`: #V lumped masses, kg, each
  /// finite and > 0; `points_W_m`: P x 3 body vertex positions in the world frame, m, each
  /// finite (P = 0 is allowed: the energy is then 0). Throws InvalidInput naming every bad
  /// input ("node_mass_kg[i]", "points_W_m(i, k)", "params.dhat_m", "params.thickness_m",
  /// "params.kappa_1_s2") at once.
  BodyVertexContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg, Points points_W_m,
                    BodyVertexContactParameters params = {});
  /// The same with a grid of the points built once in the body's frame S (a MeshShape's
  /// vertex_grid()): `grid_S` must hold points_W_m carried into S by the inverse of
  /// `pose_WS` (p_S = R_WS^T (p_W - p_WS)), in the same order (InvalidInput if its count
  /// differs). The broad phase then carries the cloth into S instead of building a grid.
  BodyVertexContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg, Points points_W_m,
                    std::shared_ptr<const PointGrid> grid_S, const Pose& pose_WS,
                    BodyVertexContactParameters params = {});

  std::string name() const override { return "body_vertex_contact"; }
  /// E at cloth positions x (3 #V, m), J; +inf if inadmissible.
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  /// Adds dE/dx (3 #V, N): 9 entries per pair.
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Appends d2E/dx2 (3 #V x 3 #V, N/m): one 9 x 9 block per pair, inside the 1-ring
  /// pattern; with `project_psd` each block's eigenvalues are clamped at 0.
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  /// As above with candidates from candidates() at this x (lets value, gradient and Hessian
  /// at one x share a broad phase).
  double value(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyVertexCandidates& c) const;
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyVertexCandidates& c,
                    Eigen::Ref<Eigen::VectorXd> grad) const;
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyVertexCandidates& c,
                   Triplets& hess, bool project_psd) const;

  /// Broad phase at x (3 #V, m, finite, else InvalidInput naming the first bad entry): every
  /// point inside a triangle's box (in the grid's frame) inflated by thickness + dhat, found
  /// through a uniform grid of the fixed points (feature_grid.hpp; no O(P #F) loop; only the
  /// triangles move). `out` is cleared first; ordered by triangle.
  void candidates(const Eigen::Ref<const Eigen::VectorXd>& x, BodyVertexCandidates& out) const;
  /// Broad phase of a straight step x0 -> x1 (3 #V each, m, finite): every point inside the
  /// hull of a triangle's boxes at x0 and x1, inflated by thickness + dhat + extra_m (a
  /// superset of the pairs that come within reach during the step while each point moves
  /// by at most extra_m >= 0, m).
  void swept_candidates(const Eigen::Ref<const Eigen::VectorXd>& x0,
                        const Eigen::Ref<const Eigen::VectorXd>& x1, BodyVertexCandidates& out,
                        double extra_m = 0.0) const;
  /// Continuous collision detection of the step x0 -> x1 of the cloth with the points moving
  /// from `points_at_start_W_m` (P x 3, m; null: the points do not move) to points_W_m():
  /// the largest fraction in (0, 1] along which no pair comes within the thickness, by
  /// additive CCD (collision/ccd.hpp; a pair stops at 10 % of its gap). x0 must be
  /// admissible (else SimulationError). The barrier alone cannot stop a body vertex that
  /// passes through a triangle within one step (it only sees the end state).
  /// `limiting`, if given, receives the (point, triangle) pair that sets the result ({-1, -1} when 1).
  double max_safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                           const Eigen::Ref<const Eigen::VectorXd>& x1,
                           const Points* points_at_start_W_m = nullptr,
                           std::array<int, 2>* limiting = nullptr) const;
  /// Every pair with 0 < gap < dhat, appended to `out` (cleared first).
  void active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                    std::vector<BodyVertexPair>& out) const;
  /// As above with candidates from candidates() at this x.
  void active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyVertexCandidates& c,
                    std::vector<BodyVertexPair>& out) const;
  /// True when x is finite and every (point, triangle) pair has gap > 0 (a point within the
  /// thickness of a triangle is inadmissible).
  bool admissible(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Smallest gap d - thickness over the pairs within thickness + dhat, m; +inf if there is
  /// none (pairs farther apart are not examined), NaN if x holds a non-finite value.
  double min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Force on each body point, N (P x 3): minus dE/dp, the reaction of the cloth on the body.
  Points point_forces_N(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  int num_nodes() const { return static_cast<int>(mass_.size()); }
  int num_points() const { return static_cast<int>(points_.rows()); }
  const Points& points_W_m() const { return points_; }  ///< P x 3, m
  /// The cloth's triangles (#F x 3 node indices), as given by the mesh.
  const Eigen::MatrixX3i& triangles() const { return F_; }
  const BodyVertexContactParameters& parameters() const { return params_; }
  double dhat_m() const { return params_.dhat_m; }
  double thickness_m() const { return params_.thickness_m; }
  double kappa_1_s2() const { return kappa_; }  ///< stiffness in use, 1/s^2
  /// w_T of every triangle, kg (#F).
  const Eigen::VectorXd& triangle_weight_kg() const { return weight_; }

 private:
  void check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // Calls f(pair, energy, grad12, hess12) for every active pair of `c` (the 12-vectors in
  // the order point, t0, t1, t2; filled when requested). At an inadmissible pair: throws
  // SimulationError if `throw_on_bad`, else returns false at once.
  template <class Fn>
  bool for_each_active(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyVertexCandidates& c,
                       bool want_grad, bool want_hess, bool throw_on_bad, Fn&& f) const;

  Eigen::MatrixX3i F_;
  Eigen::VectorXd mass_;
  Eigen::VectorXd weight_;
  Points points_;
  std::shared_ptr<const PointGrid> grid_;  // the points in the grid's frame G
  Pose pose_WG_;                           // G in the world (identity: G = W)
  bool grid_is_world_ = true;
  BodyVertexContactParameters params_;
  double kappa_ = 0.0;
};

}  // namespace fabricdrape
