// Continuous collision detection of a cloth against itself along a linear step x0 -> x1.
//
// Additive CCD (Li et al. 2021, "Codimensional Incremental Potential Contact", ACM TOG 40(4),
// sec. 5, Algorithm 1). For one pair (point-triangle or edge-edge) with displacements p_i:
//  1. Remove the mean displacement (a common translation changes no distance) and bound the
//     rate at which the distance can shrink: l_p = |p_0| + max(|p_1|, |p_2|, |p_3|) for a
//     point and a triangle, max(|p_0|, |p_1|) + max(|p_2|, |p_3|) for two edges (the distance
//     between two convex combinations changes by at most that per unit t).
//  2. From t = 0, advance by t_l = eta (d - xi) / l_p (d the current distance, xi the
//     minimum separation), which cannot bring the gap d - xi below (1 - eta) of its current
//     value; re-evaluate d and repeat until the gap falls below (1 - eta) times the initial
//     gap (then the previous t is returned as the pair's time of impact) or t exceeds 1.
// The gap stays > 0 on [0, t] by construction (conservative, no root finding, robust for
// any motion), and eta = 0.9 is the paper's and the IPC toolkit's choice: each step covers
// 90 % of the provable safe distance and the pair stops at 10 % of its initial gap, so the
// returned fraction leaves every pair with a gap of at least 0.1 x its gap at x0 within one
// further barrier-driven Newton step. max_safe_fraction is the minimum over all pairs whose
// swept boxes (both states, inflated by xi/2) overlap. A pair whose boxes or bounding
// spheres are so far apart at t = 0 that the first advance already passes the step is
// cleared without an exact distance (it would end there anyway).
//
// A pair whose iteration count reaches max_iterations (a fast tangential slide at a tiny gap
// needs about |p| / (eta gap) steps) returns the t reached so far, which is safe; the step is
// then shorter than it could be, never unsafe.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"
#include "fabricdrape/common/task_pair.hpp"

namespace fabricdrape {

/// The pair that limits a CCD fraction, for messages: point-triangle (p, t0, t1, t2) or
/// edge-edge (ea0, ea1, eb0, eb1) node indices; nodes[0] = -1 when no pair limits it.
struct CcdPair {
  bool edge_edge = false;
  std::array<int, 4> nodes{{-1, -1, -1, -1}};
};

/// Options of the additive CCD.
struct CcdOptions {
  /// eta in (0, 1): step fraction of the safe distance and 1 - target gap fraction (0.9:
  /// Li et al. 2021, Algorithm 1).
  double conservative_rescaling = 0.9;
  /// Iteration cap per pair (>= 1); on reaching it the pair's current safe t is used.
  int max_iterations = 100000;
};

/// The largest fraction t in (0, 1] (conservatively, by additive CCD) such that along
/// x(s) = x0 + s (x1 - x0), s in [0, t], no non-adjacent point-triangle or edge-edge pair of
/// `mesh` comes closer than `min_separation_m`. x0, x1: packed positions (3 #V, m).
/// Returns 1 when the whole step is safe. Throws InvalidInput for wrong sizes, non-finite
/// positions, min_separation_m < 0 or bad options (all violations at once), and
/// SimulationError naming the pair when x0 itself has a pair at distance <= min_separation_m
/// (then no t > 0 is safe).
/// `limiting`, if given, receives the pair that sets the result (nodes[0] = -1 when 1).
/// `lanes`: with a helper thread, the edge-edge broad phase runs on it beside the
/// point-triangle one, and the pairs' CCD is shared between the two threads; the result and
/// `limiting` are the same as without.
double max_safe_fraction(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                         const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                         const CcdOptions& options = {}, CcdPair* limiting = nullptr,
                         TaskPair* lanes = nullptr);

/// Additive CCD of one point-triangle pair moving linearly from (p0, t0, t1, t2) by
/// displacements (dp, dt0, dt1, dt2) (12-vectors in that order, m): the largest fraction in
/// (0, 1] of the step along which the pair stays farther than min_separation_m apart and
/// closes at most to conservative_rescaling of its gap; 1 when safe. Requires the start
/// distance > min_separation_m (else SimulationError) and finite inputs (else InvalidInput).
double point_triangle_safe_fraction(const Eigen::Matrix<double, 12, 1>& x0_m,
                                    const Eigen::Matrix<double, 12, 1>& dx_m,
                                    double min_separation_m, const CcdOptions& options = {});

/// The same for one edge-edge pair: edges (ea0, ea1) and (eb0, eb1) moving linearly by
/// (dea0, dea1, deb0, deb1) (12-vectors in that order, m).
double edge_edge_safe_fraction(const Eigen::Matrix<double, 12, 1>& x0_m,
                               const Eigen::Matrix<double, 12, 1>& dx_m,
                               double min_separation_m, const CcdOptions& options = {});

/// The same over given candidate pairs only, without a broad phase: `point_triangle` holds
/// (node, triangle) and `edge_edge` (edge a, edge b) index pairs (those of a
/// SelfContactCandidates). The result is max_safe_fraction's whenever the candidates hold
/// every pair that comes within min_separation_m along the path (e.g. Verlet candidates
/// valid at every point of it); pairs sharing a node are skipped. Throws as above, and
/// InvalidInput for an index out of range.
double max_safe_fraction(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                         const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                         const std::vector<std::array<int, 2>>& point_triangle,
                         const std::vector<std::array<int, 2>>& edge_edge,
                         const CcdOptions& options = {}, CcdPair* limiting = nullptr,
                         TaskPair* lanes = nullptr);

}  // namespace fabricdrape
