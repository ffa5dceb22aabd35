#include "fabricdrape/collision/obstacle_ccd.hpp"

#include <cmath>
#include <string>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

namespace {

// The first node in [lo, hi) whose path from R x0 + shift to x1 comes within `offset` of
// obstacle o, or -1 (first_unsafe_obstacle_path).
int first_unsafe_node(const PosedObstacle& o, const Eigen::Matrix3d& R, const Eigen::Vector3d& shift,
                      const Eigen::Ref<const Eigen::VectorXd>& x0,
                      const Eigen::Ref<const Eigen::VectorXd>& x1, int lo, int hi,
                      double offset, double eta, int max_iterations) {
  for (int i = lo; i < hi; ++i) {
    const Eigen::Vector3d p0 = R * x0.segment<3>(3 * i) + shift, p1 = x1.segment<3>(3 * i);
    const Eigen::Vector3d d = p1 - p0;
    const double len = d.norm();
    if (len == 0.0) continue;  // the end state's own gap check covers it
    const double g1 = o.distance_m(p1) - offset;
    if (!(g1 > 0)) return i;
    if (g1 > len) continue;   // the whole segment lies in the empty ball around p1
    double s = 0.0;  // path parameter
    bool safe = false;
    for (int it = 0; it < max_iterations; ++it) {
      if ((1.0 - s) * len <= g1) {  // the rest of the path lies in the ball around p1
        safe = true;
        break;
      }
      const double g = o.distance_m(p0 + s * d) - offset;
      if (!(g > 0)) break;
      s += eta * g / len;
      if (s >= 1.0) {
        safe = true;
        break;
      }
    }
    if (!safe) return i;
  }
  return -1;
}

}  // namespace

int first_unsafe_obstacle_path(const Eigen::Ref<const Eigen::VectorXd>& x0,
                               const Eigen::Ref<const Eigen::VectorXd>& x1,
                               const std::vector<PosedObstacle>& obstacles, double offset,
                               const ObstacleCcdOptions& options) {
  return first_unsafe_obstacle_path(x0, x1, obstacles, obstacles, offset, options);
}

int first_unsafe_obstacle_path(const Eigen::Ref<const Eigen::VectorXd>& x0,
                               const Eigen::Ref<const Eigen::VectorXd>& x1,
                               const std::vector<PosedObstacle>& at_start,
                               const std::vector<PosedObstacle>& at_end, double offset,
                               const ObstacleCcdOptions& options, TaskPair* lanes) {
  ViolationList v("first_unsafe_obstacle_path");
  if (at_start.size() != at_end.size())
    v.add("obstacles_at_start", std::to_string(at_start.size()) + " obstacles",
          "must pose the same obstacles as obstacles_at_end (" + std::to_string(at_end.size()) + ")");
  if (x0.size() != x1.size() || x0.size() % 3 != 0)
    v.add("x1", "size " + std::to_string(x1.size()),
          "x0 and x1 must have the same size 3 #V (x0: " + std::to_string(x0.size()) + ")");
  if (!x0.allFinite()) v.add("x0_m", "non-finite", "positions must be finite");
  if (!x1.allFinite()) v.add("x1_m", "non-finite", "positions must be finite");
  if (!(offset >= 0) || !std::isfinite(offset)) v.add("offset_m", format_number(offset), "must be finite and >= 0 (m)");
  const double eta = options.conservative_rescaling;
  if (!(eta > 0 && eta < 1)) v.add("conservative_rescaling", format_number(eta), "must be in (0, 1)");
  if (options.max_iterations < 1)
    v.add("max_iterations", std::to_string(options.max_iterations), "must be >= 1");
  v.throw_if_any();
  const Eigen::Index nodes = x0.size() / 3;
  for (size_t k = 0; k < at_end.size(); ++k) {
    const PosedObstacle& o = at_end[k];
    // start -> end rigid motion of obstacle k: p' = R p + t
    const Pose& P0 = at_start[k].pose();
    const Pose& P1 = o.pose();
    const Eigen::Matrix3d R = P1.R_WS * P0.R_WS.transpose();
    const Eigen::Vector3d shift = P1.p_WS - R * P0.p_WS;
    // The first unsafe node of each half of the nodes (side by side with `lanes`).
    int first[2] = {-1, -1};
    run_halves(lanes, static_cast<int>(nodes), [&](int lo, int hi, int half) {
      first[half] = first_unsafe_node(o, R, shift, x0, x1, lo, hi, offset, eta, options.max_iterations);
    });
    if (first[0] >= 0) return first[0];
    if (first[1] >= 0) return first[1];
  }
  return -1;
}

}  // namespace fabricdrape
