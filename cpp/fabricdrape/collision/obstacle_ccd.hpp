// Continuous collision detection of cloth nodes against rigid obstacles along a linear step
// x0 -> x1, by conservative advancement on the signed distance (sphere tracing, Hart 1996,
// "Sphere tracing: a geometric method for the antialiased ray tracing of implicit surfaces",
// The Visual Computer 12(10), sec. 2).
//
// Every obstacle's distance phi is 1-Lipschitz outside the solid (an exact Euclidean or
// signed distance, obstacle_shape.hpp; the shell of an open MeshShape is |d| - band, also
// 1-Lipschitz), so along p(t) = p0 + t (p1 - p0) the gap g(t) = phi(p(t)) - offset cannot
// reach 0 before t + g(t) / |p1 - p0|. Each node advances t by eta g(t) / |dp| (eta = 0.9,
// as in the additive CCD of ccd.hpp) until t reaches 1, or the remaining segment fits in the
// ball of radius g(p1) around p1 (then it cannot touch the surface), or g(t) <= 0 (the path
// enters the obstacle: not safe). A node that needs more than max_iterations steps (the path
// grazes the surface) is reported unsafe: refusing a step costs a smaller step, accepting a
// tunnel costs the guarantee.
//
// What this catches that checking the end state does not: a node that passes through a
// thin part of a body (a shell-mode scan, a finger, a table edge) within one step and ends
// outside on the far side. A moving obstacle is handled in its own frame: each node's start
// is carried by the obstacle's rigid motion over the step (from its pose at the start to
// that at the end) and the straight path from there to the node's end is traced against
// the obstacle at its end pose, i.e. the relative motion, linearised over the step.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/contact/obstacle_shape.hpp"

namespace fabricdrape {

/// Options of the obstacle CCD.
struct ObstacleCcdOptions {
  double conservative_rescaling = 0.9;  ///< eta in (0, 1)
  int max_iterations = 64;              ///< steps per node and obstacle before "unsafe" (>= 1)
};

/// The index of a node whose path x0 -> x1 comes within `offset_m` of an obstacle (gap
/// <= 0 somewhere on the path, or undecided within max_iterations), or -1 when every path is
/// safe (obstacles are examined in order, nodes in order within each). x0, x1: packed
/// positions (3 #V, m), x0 admissible against `obstacles_at_start`;
/// `obstacles_at_start` and `obstacles_at_end`: the same obstacles posed at the step's start
/// and end (equal lists for fixed obstacles). Throws InvalidInput on size mismatch,
/// non-finite positions, offset_m < 0 or bad options. `lanes`: the two halves of the nodes
/// side by side (the same result: the first unsafe node of the first obstacle with one).
int first_unsafe_obstacle_path(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                               const Eigen::Ref<const Eigen::VectorXd>& x1_m,
                               const std::vector<PosedObstacle>& obstacles_at_start,
                               const std::vector<PosedObstacle>& obstacles_at_end,
                               double offset_m, const ObstacleCcdOptions& options = {},
                               TaskPair* lanes = nullptr);

/// The same for obstacles that do not move during the step.
int first_unsafe_obstacle_path(const Eigen::Ref<const Eigen::VectorXd>& x0_m,
                               const Eigen::Ref<const Eigen::VectorXd>& x1_m,
                               const std::vector<PosedObstacle>& obstacles, double offset_m,
                               const ObstacleCcdOptions& options = {});

}  // namespace fabricdrape
