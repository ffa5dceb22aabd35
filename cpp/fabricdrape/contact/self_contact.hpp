// The contact barrier of the cloth against itself (cloth-on-cloth, folds, layers).
//
// Pairs (Li et al. 2020, "Incremental Potential Contact", ACM TOG 39(4), sec. 4): every
// point-triangle pair (node p, triangle T) with p not a corner of T, and every edge-edge pair
// (edges a, b) with no common node. Pairs sharing a node are excluded: their distance is 0 at
// every state. Each pair k has the gap g_k = d_k - thickness_m, d_k the primitive distance of
// primitive_distance.hpp and thickness_m the contact offset of BOTH sheets (2 x the cloth's
// half thickness: two layers of cloth touch when their mid-surfaces are one thickness apart).
//
// Energy (IPC log barrier b of contact_barrier.hpp, Li et al. 2020 eq. 6; edge-edge mollifier
// of Li et al. 2020 sec. 4.3):
//
//   E = kappa [ sum_PT w_PT b(g_PT) + sum_EE w_EE m(c_EE) b(g_EE) ],
//   w_PT = m_p (lumped mass of the point, kg),  w_EE = (m_a0 + m_a1 + m_b0 + m_b1) / 4,
//   m(c) = (2 - c/eps) c/eps for c < eps, 1 beyond,  c = |ea x eb|^2,
//   eps = 1e-3 |ea_rest|^2 |eb_rest|^2.
//
// The mollifier makes an edge-edge term vanish smoothly (C1) as the two edges become
// parallel, where the edge-edge distance changes type non-smoothly and the line-line formula
// degenerates; parallel contact is then carried by the point-triangle pairs of the edges'
// endpoints. kappa is in 1/s^2 (energy per kg per m^2) as in ContactBarrier, so the force
// scales with mass like gravity does.
//
// Default stiffness (derivation). Flat cloth resting flat on flat cloth at separation d:
// every active pair has the same gap g = d - thickness when it is a point-plane pair (a node
// over the interior of a triangle of the other sheet) or a line-line pair (two edges whose
// projections cross), and nodes or edges more than sqrt((thickness + dhat)^2 - d^2) (< 2 mm)
// apart horizontally from the other sheet's features give no other active pair. Each pair
// pushes the sheets apart with kappa w |b'(g)|. Per node of the upper sheet (area h^2 of a
// make_rectangle grid of spacing h, alternating diagonals, both sheets alike and parallel),
// the active pairs are: 1 upper node over a lower triangle, 1 lower node under an upper
// triangle, and the crossing edge pairs. A straight family of segments of length density
// lambda_i crosses another at angle theta_ij lambda_i lambda_j |sin theta_ij| times per unit
// area; with lambda = 1/h for the horizontal and vertical edges and 1/(sqrt 2 h) for each
// diagonal direction, the crossings per h^2 are 2 (horizontal x vertical, both ways) + 4
// (diagonal x axis-parallel, both ways) + 1 (diagonal x crossing diagonal, on average over
// offsets; parallel families give none) = 7. With all weights equal to the node mass m,
// the active weight is R = 1 + 1 + 7 = 9 node masses per node, so equilibrium of the upper
// sheet's weight, m g = kappa R m |b'(g*)|, with b'(s dhat) = -dhat G(s) gives
//
//   kappa = g / (R dhat G(s*)),  G(s) = 2 (1 - s)(-ln s) + (1 - s)^2 / s,
//
// i.e. kappa_for_rest_gap(dhat, s*, g) / R: 913.2 1/s^2 for s* = 1/2, dhat = 1 mm. Other
// layouts change R (the diagonal crossings depend on the offset; rotated sheets cross more
// or fewer families; sheets of different resolution weigh their PT families differently),
// and since G(s) ~ 1/s the rest gap moves less than R: R = 6 or 12 gives s = 0.42 or 0.55.
// A lone node poking onto a sheet (R = 1) rests at G(s) = 9 G(1/2), s = 0.114 (114 um):
// still a positive gap. test_self_contact.cpp checks a finite sheet against the exact count of its
// active pairs (1 %) and the infinite-sheet value s* (10 %, boundary effects).
//
// Limits. Admissibility is "every gap > 0", as in IPC: a state reached without CCD can
// interpenetrate with every pair gap positive (an edge through the middle of a large
// triangle); keep states intersection-free with ccd.hpp and check with
// self_intersection.hpp. The rest mesh must not put non-adjacent primitives closer than
// thickness: triangles must be taller than thickness_m + dhat (~2 mm), or flat cloth already
// feels itself.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/collision/primitive_pairs.hpp"
#include "fabricdrape/contact/contact_barrier.hpp"
#include "fabricdrape/contact/near_candidates.hpp"
#include "fabricdrape/contact/self_contact_candidates.hpp"
#include "fabricdrape/energy/energy_term.hpp"

namespace fabricdrape {

/// Active weight per node of the reference layout (two alike parallel make_rectangle sheets):
/// 1 + 1 point-triangle + 7 edge-edge pairs (derivation in the header comment).
inline constexpr double kSelfContactReferencePairWeight = 9.0;

/// Parameters of the self-contact barrier; lengths in m.
struct SelfContactParameters {
  double dhat_m = kDefaultBarrierSupport_m;  ///< barrier support, m, > 0
  /// Contact offset of both sheets (2 x half thickness), m, >= 0: the distance at which the
  /// barrier is infinite.
  double thickness_m = 2.0 * kDefaultContactOffset_m;
  double rest_gap_fraction = kDefaultRestGapFraction;  ///< s* in (0, 1) used to derive kappa
  double gravity_m_s2 = kStandardGravity_m_s2;          ///< g used to derive kappa, m/s^2
  /// Explicit kappa, 1/s^2; if unset kappa = g / (R dhat G(s*)), R =
  /// kSelfContactReferencePairWeight.
  std::optional<double> kappa_1_s2;
};

/// Broad-phase candidates kept between evaluations (a Verlet neighbour list: Verlet 1967,
/// Phys. Rev. 159, 98), found at x_ref with the boxes inflated by an extra margin/2, so that
/// a pair left out was, along some axis k, more than T = reach + margin apart box to box
/// (reach = thickness + dhat: the farthest a pair acts). Its nodes' coordinates along k were
/// then ordered: every node i of one primitive and j of the other had x_ref_jk - x_ref_ik
/// > T. The list stays a superset of the pairs within reach at x while that order holds with
/// a gap:
///
///   for every axis k and nodes i, j with x_ref_jk - x_ref_ik >= T:  x_jk - x_ik > reach,
///
/// since the left-out pair's boxes are then still more than reach apart along k. Nodes
/// closer than T along an axis (for instance a flat sheet's nodes along its normal, or one
/// column's nodes across it) constrain nothing on it, and a pair moving apart never does: a
/// skirt swinging down past the part resting on a body keeps the list until some pair has
/// closed in by about a margin. The older test, every node's displacement x - x_ref within
/// one span of margin per axis (max_i d_ik - min_i d_ik <= margin), implies this one, and a
/// common translation keeps both. Checked in O(#V) per axis from the nodes sorted by x_ref
/// (covers()).
///
/// Nodes far apart need not keep their order. A node pair that breaks it (x_ref_jk - x_ref_ik
/// >= T but x_jk - x_ik <= reach) matters only through the primitives holding i and j, and
/// these span at most L (the longest edge at x) along any axis: if the two nodes are more
/// than c = reach + 2 L apart along another axis, no such primitive pair is within reach.
/// So the order need hold only between nodes within c of each other along both other axes
/// (the "apart" refinement): two flaps on either side of a sphere may pass each other in
/// height without a rebuild. Checked with a grid of cells of side >= c over the other two
/// axes, in O(#V) per axis, only where the plain order test fails.
///
/// Mutable state of one caller (e.g. one Simbody State), never shared between
/// threads; SelfContactBarrier::update_candidates() refreshes it.
struct SelfContactCandidateCache {
  double margin_m = 5e-3;       ///< extra inflation, m (> 0): larger = rarer rebuilds, more pairs
  Eigen::VectorXd x_ref_m;      ///< positions the candidates were found at (3 #V, m)
  SelfContactCandidates candidates;
  long rebuilds = 0;            ///< broad phases run so far
  /// Set by update_candidates(): reach = thickness + dhat of the barrier, m, and per axis the
  /// node indices sorted by x_ref along it with their sorted coordinates (m). Without them
  /// (a cache filled by hand) covers() falls back to the span test.
  double reach_m = 0.0;
  std::array<std::vector<int>, 3> order;
  std::array<std::vector<double>, 3> sorted_ref_m;
  /// The cloth's edges (#E x 2 node indices), set by update_candidates() for the "apart"
  /// refinement (the longest edge bounds a primitive's extent). Without them only the plain
  /// order criterion applies.
  Eigen::MatrixX2i edges;
  /// The candidates that can come within reach before the nodes move much (near_candidates.hpp),
  /// kept valid by update_candidates() beside `candidates`: the narrow phases read these.
  NearCandidates near;
  /// The positions of the last update_candidates() call (3 #V, m), which both lists cover:
  /// a repeated call at the same positions returns at once, and covers() is true there
  /// without its sweeps (updated_at()).
  Eigen::VectorXd x_last_m;
  /// The list the last rebuild replaced, with its sorted orders and near list (empty before
  /// the second rebuild; its own `previous` and counters unused). A state this list does
  /// not cover but that one does gets it back by a swap instead of a broad phase: a trial
  /// state far off (an extrapolation through a barrier, a Newton iterate that overshot) is
  /// usually followed by states near the one before it. Example 1 with self-collision
  /// (2026-12-25): 361 rebuilds and 147 swaps instead of 456 rebuilds, the same trajectory.
  std::vector<SelfContactCandidateCache> previous;
  long swaps = 0;  ///< times `previous` was swapped back in instead of a rebuild
};

/// The upkeep of self-contact Verlet caches so far (SelfContactCandidateCache's counters),
/// for performance reports.
struct SelfContactUpkeep {
  long rebuilds = 0;        ///< broad phases run
  long swaps = 0;           ///< spare lists swapped back in instead of a broad phase
  long near_refreshes = 0;  ///< near lists refreshed (one at each rebuild, and between them)
};

/// True when the cache's candidates are valid at x (3 #V, m): x is finite, of the size the
/// candidates were found at, and the order criterion of SelfContactCandidateCache holds
/// (with its "apart" refinement when the cache has the edges; for a cache without its sorted
/// orders, the displacement span along each axis is at most margin). True at once at the
/// positions of the last update_candidates() (updated_at()). covers(x0) and covers(x1) do
/// NOT make the candidates valid between x0 and x1 (the refinement's region is not convex):
/// ask covers_path().
bool covers(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x);

/// True when the cache's candidates are valid at every state of the segment x0 -> x1 (both
/// 3 #V, m), so that continuous collision detection can trace them instead of running a
/// broad phase. The plain order criterion (and the span test) hold on the segment when they
/// hold at both ends (each is an intersection of half-spaces in x). The "apart" refinement
/// is applied to the nodes' swept intervals: node pairs apart by more than c along another
/// axis over the whole segment (their intervals x0 -> x1 along it), with L the longer of the
/// longest edges at the two ends (an edge's length is convex along the segment), need not
/// keep their order; every other pair must keep it at both ends. covers_path(x, x) ==
/// covers(x).
bool covers_path(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x0,
                 const Eigen::Ref<const Eigen::VectorXd>& x1);

/// True when x (3 #V, m) are exactly the positions of the cache's last update_candidates(),
/// where both its lists are valid (NaN never compares equal).
bool updated_at(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x);

/// One pair within the barrier's support (0 < gap < dhat).
struct SelfContactPair {
  bool edge_edge = false;         ///< false: point-triangle
  std::array<int, 4> nodes{};     ///< (p, t0, t1, t2) or (ea0, ea1, eb0, eb1)
  int type = 0;                   ///< PointTriangleDistanceType or EdgeEdgeDistanceType
  double distance_m = 0.0;        ///< primitive distance d, m
  double gap_m = 0.0;             ///< d - thickness, m, in (0, dhat)
  double weight_kg = 0.0;         ///< w of the header comment, kg
  double mollifier = 1.0;         ///< m(c) for edge-edge pairs, 1 for point-triangle
};

/// Kinematics of one active pair, for its dissipation (self_contact_damping.hpp). With
/// alpha_k >= 0 on the first primitive's nodes (the point, or edge a) and <= 0 on the
/// second's (the triangle, or edge b), the closest points are q_a = sum_{alpha_k > 0}
/// alpha_k x_k and q_b = -sum_{alpha_k < 0} alpha_k x_k, so r = q_a - q_b =
/// sum_k alpha_k x_k, sum_k alpha_k = 0, and the relative
/// velocity of the closest points is u = sum_k alpha_k v_k (the closest-point weights are
/// held fixed: the envelope theorem makes grad_x |r| = alpha (x) n exactly).
struct SelfContactKinematics {
  std::array<int, 4> nodes{};       ///< as SelfContactPair::nodes
  std::array<double, 4> alpha{};    ///< (1, -b0, -b1, -b2) or (1 - s, s, -(1 - t), -t)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< r / |r|: from the second to the first
  double gap_m = 0.0;               ///< |r| - thickness, m, in (0, dhat)
  double weight_kg = 0.0;           ///< the pair's weight w times its mollifier m(c), kg
  /// The barrier's force along the normal, kappa w m(c) |b'(gap)|, N (the mollifier's own
  /// gradient, which acts only between nearly parallel edges, is not included).
  double normal_force_N = 0.0;
};

/// One active pair's part of the barrier's gradient: its nodes (as SelfContactPair::nodes)
/// and dE/dx at them (node k's three components at 3k), J/m.
struct SelfContactPairGradient {
  std::array<int, 4> nodes{};
  Eigen::Matrix<double, 12, 1> grad = Eigen::Matrix<double, 12, 1>::Zero();
};

/// The self-contact barrier of one cloth. Immutable. Every evaluation runs its own broad
/// phase (candidates(x) is rebuilt, not cached, so const methods stay thread-safe); the
/// overloads taking SelfContactCandidates let a caller share one broad phase among
/// value/gradient/Hessian at the same x (the candidates must come from candidates(x) at
/// that x, or from positions with every node within the same boxes).
///
/// value() is +inf for an inadmissible state (some pair gap <= 0, or non-finite x);
/// add_gradient()/add_hessian()/active_pairs() throw SimulationError naming the pair.
class SelfContactBarrier : public EnergyTerm {
 public:
  /// `mesh`: the cloth (its topology and rest edge lengths are used); `node_mass_kg`: #V
  /// lumped masses, kg, each > 0. Throws InvalidInput naming every bad mass or parameter.
  SelfContactBarrier(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg,
                     SelfContactParameters params = {});

  std::string name() const override { return "self_contact"; }
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override;
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Per pair one 12 x 12 block; with `project_psd` its eigenvalues are clamped at 0.
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  double value(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c) const;
  /// With `kinematics`, also what kinematics() gives (cleared first), from the same pass
  /// over the candidates (as for add_hessian below).
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                    Eigen::Ref<Eigen::VectorXd> grad,
                    std::vector<SelfContactKinematics>* kinematics = nullptr) const;
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                   Triplets& hess, bool project_psd,
                   std::vector<SelfContactKinematics>* kinematics = nullptr) const;

  /// Candidates are indexed as the point-triangle pairs of `c` followed by its edge-edge
  /// pairs. The energies of the active pairs with indices in [first, last), appended to
  /// `out` in that order; false (at once) at an inadmissible pair, where value() is +inf.
  /// Unlike value(), it does not check the whole of x for non-finite values.
  bool pair_values(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                   size_t first, size_t last, std::vector<double>& out) const;
  /// Their gradients, appended in that order; SelfContactPair rules as add_gradient()
  /// (throws SimulationError at an inadmissible pair). add_gradient() adds exactly these.
  void pair_gradients(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                      size_t first, size_t last, std::vector<SelfContactPairGradient>& out) const;

  /// Their Hessian blocks, appended to `hess` in that order (each pair's as add_hessian()
  /// appends it; PSD-projected with `project_psd`). add_hessian() appends exactly these.
  void pair_hessians(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                     size_t first, size_t last, bool project_psd, Triplets& hess) const;

  /// Broad phase at x (3 #V, m; must be finite, else InvalidInput naming the first bad entry),
  /// boxes inflated by an extra `extra_margin_m` / 2. `lanes`: with a helper thread, the
  /// edge-edge broad phase runs on it beside the point-triangle one (same result).
  void candidates(const Eigen::Ref<const Eigen::VectorXd>& x, SelfContactCandidates& out,
                  double extra_margin_m = 0.0, TaskPair* lanes = nullptr) const;
  /// Makes cache.candidates valid at x (3 #V, m, finite): reuses them while covers(cache, x),
  /// else swaps cache.previous back in if it covers x, else runs the broad phase at x (the
  /// current list becoming cache.previous) and records x_ref, reach and the sorted orders. Then
  /// makes cache.near valid at x (near_covers()), refreshing it from the candidates at x
  /// after a broad phase or when the nodes have moved too far since its last refresh.
  void update_candidates(const Eigen::Ref<const Eigen::VectorXd>& x,
                         SelfContactCandidateCache& cache, TaskPair* lanes = nullptr) const;
  /// admissible() with candidates valid at x.
  bool admissible(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c) const;
  /// Every pair with 0 < gap < dhat, appended to `out` (cleared first).
  void active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                    std::vector<SelfContactPair>& out) const;
  /// True when x is finite and every non-adjacent pair has gap > 0.
  bool admissible(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// The kinematics of every active pair of `c` (candidates valid at x), appended to `out`
  /// (cleared first). Throws SimulationError at an inadmissible pair, as add_gradient().
  void kinematics(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                  std::vector<SelfContactKinematics>& out) const;
  /// Smallest gap d - thickness over the pairs within thickness + dhat, m; +inf if there is
  /// none (pairs farther apart are not examined), NaN if x holds a non-finite value.
  double min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const;

  int num_nodes() const { return static_cast<int>(mass_.size()); }
  const SelfContactParameters& parameters() const { return params_; }
  double dhat_m() const { return params_.dhat_m; }
  double thickness_m() const { return params_.thickness_m; }
  double kappa_1_s2() const { return kappa_; }  ///< stiffness in use, 1/s^2
  const Eigen::MatrixX3i& triangles() const { return F_; }
  const Eigen::MatrixX2i& edges() const { return E_; }

 private:
  void check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // Calls f(pair, energy, grad12, hess12) for every active pair of `c` (grad/hess filled
  // when requested). At an inadmissible pair: throws SimulationError if `throw_on_bad`,
  // else returns false at once.
  // One pair's 12 x 12 Hessian H as node blocks (PSD-projected with `project_psd`).
  static void append_pair_hessian(const SelfContactPair& p, const Eigen::Matrix<double, 12, 12>& H,
                                  bool project_psd, Triplets& hess);
  // The kinematics of one active pair into k; false (k unusable) at a zero distance.
  bool pair_kinematics(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactPair& p,
                       SelfContactKinematics& k) const;
  // Only the candidates with indices in [first, last) of the point-triangle pairs followed
  // by the edge-edge pairs.
  template <class Fn>
  bool for_each_active(const Eigen::Ref<const Eigen::VectorXd>& x, const SelfContactCandidates& c,
                       bool want_grad, bool want_hess, bool throw_on_bad, Fn&& f,
                       size_t first = 0, size_t last = SIZE_MAX) const;

  Eigen::MatrixX3i F_;
  Eigen::MatrixX2i E_;
  PrimitiveOwners owners_;  // for the broad phase over triangles (primitive_pairs.hpp)
  Eigen::VectorXd rest_edge_length_m_;
  Eigen::VectorXd mass_;
  SelfContactParameters params_;
  double kappa_ = 0.0;
};

}  // namespace fabricdrape
