// The contact barrier between the EDGES of a rigid body (a mesh's edges, the chords of a table
// rim or a box edge) and the EDGES of the cloth.
//
// Why. ContactBarrier keeps cloth nodes out of a body and BodyVertexContact keeps body
// vertices off the cloth's triangles, yet a body edge can still cross a cloth edge with every
// node and every vertex outside: where a cloth edge bridges a convex ridge of the body (a
// shoulder, a table rim) its chord sags into the body between two body vertices. Measured on
// the default shawl (size 38 body, silk, 41 x 41 nodes) before this term: 21 intersecting
// body/cloth triangle pairs at 2 s, 22 at rest (collision/body_cloth_intersection.hpp). IPC
// (Li et al. 2020, "Incremental Potential Contact", ACM TOG 39(4), sec. 4) closes this with
// edge-edge pairs; together with the point-triangle pairs of both directions they make every
// pair of nearby primitives of two meshes feel each other.
//
// Energy (IPC log barrier b of contact_barrier.hpp, Li et al. 2020 eq. 6, and the edge-edge
// mollifier of edge_mollifier.hpp, sec. 4.3):
//
//   E = kappa sum_(e, q) w_e m(c_eq) b(g_eq),   g_eq = d(e, q) - thickness_m,
//   w_e = (m_e0 + m_e1) / 2  (kg: the cloth edge's share of node mass),
//   c_eq = |e x q|^2,  eps_eq = 1e-3 |e_rest|^2 |q|^2,
//
// e a cloth edge, q a body edge (a fixed segment during one evaluation: the body is rigid and
// posed by the caller), d the exact segment-segment distance of primitive_distance.hpp (its
// type by closest features, so E is C1 across types), thickness_m the cloth's half thickness.
// The mollifier switches a pair off smoothly as the edges become parallel; parallel contact
// is then carried by the vertex-triangle and node-body pairs. kappa is in 1/s^2 as in
// BodyVertexContact, so the force scales with mass like gravity.
//
// Derivatives are taken with respect to the cloth positions only: per pair the gradient has
// the 6 entries of the cloth edge's two nodes and the Hessian is the 6 x 6 block of the
// 12 x 12 edge-edge Hessian. Both nodes of an edge share a triangle, so every Hessian entry
// lies inside the mesh's 1-ring pattern. The force on the body, point_forces_N(), is minus
// the gradient with respect to the body edge's endpoints at fixed eps (a rigid body keeps
// |q|); as d and c depend on differences of positions only, it is exactly minus the force
// on the cloth nodes (Newton's third law).
//
// Limits. This term is conservative; its pairs' normal damping and friction are
// body_edge_damping.hpp. Admissibility is "every pair gap > 0", so states must be reached by
// CCD (max_safe_fraction) to stay intersection-free.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/contact/body_vertex_contact.hpp"
#include "fabricdrape/contact/feature_grid.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// One (body edge, cloth edge) pair within the support (0 < gap < dhat).
struct BodyEdgePair {
  int body_edge = -1;            ///< row of body_edges()
  int cloth_edge = -1;           ///< row of the cloth mesh's edges()
  int type = 0;                  ///< EdgeEdgeDistanceType (primitive_distance.hpp)
  double distance_m = 0.0;       ///< segment-segment distance d, m
  double gap_m = 0.0;            ///< d - thickness, m, in (0, dhat)
  double weight_kg = 0.0;        ///< w_e = (m_e0 + m_e1) / 2, kg
  double mollifier = 1.0;        ///< m(c), in [0, 1]
  double normal_force_N = 0.0;   ///< -kappa w_e m b'(gap) >= 0, N
};

/// Broad-phase candidates: (body edge, cloth edge) pairs whose boxes overlap once the cloth
/// edge's is inflated by thickness + dhat; a superset of the pairs with gap < dhat.
using BodyEdgeCandidates = std::vector<std::array<int, 2>>;

/// The barrier of a rigid body's edges against the cloth's edges. Immutable (body geometry,
/// masses and parameters are fixed at construction; for a moving body build one per pose).
///
/// value() is +inf for an inadmissible state (some pair gap <= 0, or non-finite x);
/// add_gradient()/add_hessian()/active_pairs()/point_forces_N() throw SimulationError naming
/// the body edge, cloth edge and gap there, and InvalidInput for non-finite or wrongly sized x.
class BodyEdgeContact : public EnergyTerm {
 public:
  using Points = Eigen::Matrix<double, Eigen::Dynamic, 3>;

  /// `mesh`: the cloth (its edges and rest edge lengths are used); `node_mass_kg`: #V lumped
  /// masses, kg, each finite and > 0; `points_W_m`: P x 3 body points in the world frame, m,
  /// finite; `body_edges`: Q x 2 row indices into points_W_m (Q = 0 allowed: E = 0).
  /// Zero-length body edges are kept but never paired (a point is BodyVertexContact's job).
  /// The same parameters as BodyVertexContact. Throws InvalidInput naming every bad input
  /// ("node_mass_kg[i]", "points_W_m(i, k)", "body_edges(i, k)", "params.*") at once.
  BodyEdgeContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg, Points points_W_m,
                  Eigen::MatrixX2i body_edges, BodyVertexContactParameters params = {});
  /// The same with a grid of the edges built once in the body's frame S (a MeshShape's
  /// edge_grid(), over the same points and edges): `grid_S` must hold body_edges over
  /// points_W_m carried into S by the inverse of `pose_WS`, in the same order (InvalidInput
  /// if its count differs). The broad phase then carries the cloth into S.
  BodyEdgeContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg, Points points_W_m,
                  Eigen::MatrixX2i body_edges, std::shared_ptr<const SegmentGrid> grid_S,
                  const Pose& pose_WS, BodyVertexContactParameters params = {});

  std::string name() const override { return "body_edge_contact"; }
  /// E at cloth positions x (3 #V, m), J; +inf if inadmissible.
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  /// Adds dE/dx (3 #V, N): 6 entries per pair.
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Appends d2E/dx2 (3 #V x 3 #V, N/m): one 6 x 6 block per pair, inside the 1-ring
  /// pattern; with `project_psd` each block's eigenvalues are clamped at 0.
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  /// As above with candidates from candidates() at this x.
  double value(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyEdgeCandidates& c) const;
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyEdgeCandidates& c,
                    Eigen::Ref<Eigen::VectorXd> grad) const;
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyEdgeCandidates& c,
                   Triplets& hess, bool project_psd) const;

  /// Broad phase at x (3 #V, m, finite, else InvalidInput naming the first bad entry):
  /// through a uniform grid of the body edges' boxes (feature_grid.hpp), in the grid's
  /// frame. `out` is cleared first; ordered by cloth edge.
  void candidates(const Eigen::Ref<const Eigen::VectorXd>& x, BodyEdgeCandidates& out) const;
  /// Broad phase of a straight step x0 -> x1 (3 #V each, m, finite): every body edge whose
  /// box meets the hull of a cloth edge's boxes at x0 and x1 inflated by thickness + dhat +
  /// extra_m (the largest motion of a body point during the step, m, >= 0).
  void swept_candidates(const Eigen::Ref<const Eigen::VectorXd>& x0,
                        const Eigen::Ref<const Eigen::VectorXd>& x1, BodyEdgeCandidates& out,
                        double extra_m = 0.0) const;
  /// Continuous collision detection of the step x0 -> x1 of the cloth with the body points
  /// moving from `points_at_start_W_m` (P x 3, m; null: the body does not move) to
  /// points_W_m(): the largest fraction in (0, 1] along which no pair comes within the
  /// thickness, by additive CCD (collision/ccd.hpp). x0 must be admissible (else
  /// SimulationError).
  /// `limiting`, if given, receives the (body edge, cloth edge) pair that sets the result ({-1, -1} when 1).
  double max_safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                           const Eigen::Ref<const Eigen::VectorXd>& x1,
                           const Points* points_at_start_W_m = nullptr,
                           std::array<int, 2>* limiting = nullptr) const;
  /// Every pair with 0 < gap < dhat, appended to `out` (cleared first).
  void active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                    std::vector<BodyEdgePair>& out) const;
  /// As above with candidates from candidates() at this x.
  void active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyEdgeCandidates& c,
                    std::vector<BodyEdgePair>& out) const;
  /// True when x is finite and every (body edge, cloth edge) pair has gap > 0.
  bool admissible(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Smallest gap d - thickness over the pairs within thickness + dhat, m; +inf if there is
  /// none, NaN if x holds a non-finite value.
  double min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Force on each body point, N (P x 3): minus dE/dp, the reaction of the cloth on the body.
  Points point_forces_N(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  int num_nodes() const { return static_cast<int>(mass_.size()); }
  int num_points() const { return static_cast<int>(points_.rows()); }
  const Points& points_W_m() const { return points_; }             ///< P x 3, m
  const Eigen::MatrixX2i& body_edges() const { return body_edges_; }  ///< Q x 2
  const Eigen::MatrixX2i& cloth_edges() const { return E_; }          ///< #E x 2
  const BodyVertexContactParameters& parameters() const { return params_; }
  double dhat_m() const { return params_.dhat_m; }
  double thickness_m() const { return params_.thickness_m; }
  double kappa_1_s2() const { return kappa_; }  ///< stiffness in use, 1/s^2

 private:
  void check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // Calls f(pair, energy, grad12, hess12) for every active pair of `c` (12-vectors in the
  // order cloth e0, e1, body q0, q1). At an inadmissible pair: throws SimulationError if
  // `throw_on_bad`, else returns false at once.
  template <class Fn>
  bool for_each_active(const Eigen::Ref<const Eigen::VectorXd>& x, const BodyEdgeCandidates& c,
                       bool want_grad, bool want_hess, bool throw_on_bad, Fn&& f) const;

  Eigen::MatrixX2i E_;
  Eigen::VectorXd rest_length_m_;  // #E cloth rest edge lengths
  Eigen::VectorXd mass_;
  Points points_;
  Eigen::MatrixX2i body_edges_;
  std::shared_ptr<const SegmentGrid> grid_;  // the body edges in the grid's frame G
  Pose pose_WG_;                             // G in the world (identity: G = W)
  bool grid_is_world_ = true;
  BodyVertexContactParameters params_;
  double kappa_ = 0.0;
};

}  // namespace fabricdrape
