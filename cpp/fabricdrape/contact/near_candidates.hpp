// The near part of the cloth's self-contact Verlet list: the candidates that were within
// reach + slack of each other where it was last refreshed, a tighter Verlet list (Verlet
// 1967, Phys. Rev. 159, 98) inside the broad phase's one (SelfContactCandidateCache).
//
// Why. The broad phase's boxes are loose on a cloth: a grid triangle's box covers its whole
// cell, so every node and edge of the neighbouring cells is a candidate, tens of millimetres
// away. At Example 1's Verlet rebuilds (50 x 50 nodes, 2 s, with self-collision,
// 2026-12-24) the list held 3,000-10,000 point-triangle and 9,000-35,000 edge-edge
// candidates, of which 2-16 % were within reach + 3 mm; every force, Jacobian, energy and
// CCD pass went through all of them.
//
// Validity: a displacement bound with the common translation removed. The distance d of
// two primitives is the smallest |sum_a alpha_a x_a - sum_b beta_b x_b| over convex weights
// (alpha on one primitive's nodes, beta on the other's). Moving node i by Delta_i changes
// each such difference by sum_a alpha_a (Delta_a - c) - sum_b beta_b (Delta_b - c), for any
// vector c, whose length is at most 2 D(c), D(c) = max_i |Delta_i - c|. So a pair with
// d(x_ref) >= reach + slack is still beyond reach at x while 2 D(c) < slack, and the near
// pairs then hold every pair of the broad phase's list within reach. c is the centre of
// the displacements' bounding box, so a falling or sliding cloth keeps its near list. For
// one c, D(c) is convex in x, so along a segment x0 -> x1 it is at most its larger end
// value: the near pairs then hold every pair within reach along the whole step (CCD).
#pragma once

#include <Eigen/Core>

#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/contact/self_contact_candidates.hpp"

namespace fabricdrape {

/// The near candidates of one SelfContactCandidateCache. Mutable state of one caller.
struct NearCandidates {
  double slack_m = 3e-3;     ///< > 0: larger = rarer refreshes, more pairs
  double reach_m = 0.0;      ///< the reach it was refreshed for, m (0: never refreshed)
  /// The slack it was refreshed with, m: the coverage tests use the smaller of this and
  /// slack_m, so raising slack_m takes effect at the next refresh, never before.
  double refreshed_slack_m = 0.0;
  Eigen::VectorXd x_ref_m;   ///< positions of the last refresh (3 #V, m)
  SelfContactCandidates pairs;
  long refreshes = 0;        ///< refreshes so far
};

/// True when `near`, refreshed for `reach_m`, holds every pair of its broad-phase list that
/// is within reach at x (3 #V, m): x is finite and of the refresh's size and 2 D(c) < slack
/// (the smaller of slack_m and refreshed_slack_m; header comment; 1e-9 relative of it is
/// kept back for rounding).
bool near_covers(const NearCandidates& near, double reach_m,
                 const Eigen::Ref<const Eigen::VectorXd>& x);

/// The same at every point of the segment x0 -> x1 (both 3 #V, m): 2 D(c) < slack at both
/// ends for one c.
bool near_covers_path(const NearCandidates& near, double reach_m,
                      const Eigen::Ref<const Eigen::VectorXd>& x0,
                      const Eigen::Ref<const Eigen::VectorXd>& x1);

/// Refreshes `near` at x (3 #V, m, finite): its pairs become those of `all` (broad-phase
/// candidates valid at x, of the mesh with triangles F and edges E) closer than
/// reach_m + near.slack_m at x, each list sorted ascending (a canonical order: the same
/// pairs in the same order whatever `all`'s order, so the narrow phases' sums and the
/// trajectory do not depend on the Verlet list's history). `lanes`: the pairs are split
/// between two threads (same result). Throws InvalidInput for slack_m not finite and > 0 or
/// reach_m < 0, naming the value.
void refresh_near(NearCandidates& near, const SelfContactCandidates& all,
                  const Eigen::MatrixX3i& F, const Eigen::MatrixX2i& E,
                  const Eigen::Ref<const Eigen::VectorXd>& x, double reach_m,
                  TaskPair* lanes = nullptr);

}  // namespace fabricdrape
