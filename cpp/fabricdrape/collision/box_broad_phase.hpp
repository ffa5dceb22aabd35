// Broad phase: all overlapping pairs among axis-aligned boxes, by CGAL's box_intersection_d
// (Zomorodian & Edelsbrunner 2002, "Fast software for box intersections": a streamed segment
// tree, O(n log^3 n + k)). Used by the self-contact barrier, CCD and the self-intersection
// count; CGAL stays inside box_broad_phase.cpp, this header speaks Eigen only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

namespace fabricdrape {

class TaskPair;

/// A closed axis-aligned box [lo, hi] (m). An empty box has some lo > hi.
struct Aabb {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1.0);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1.0);

  /// Grows the box to contain p (m).
  void extend(const Eigen::Vector3d& p) {
    if (lo.x() > hi.x()) {
      lo = hi = p;
    } else {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  /// True when some lo > hi (the box holds no point).
  bool empty() const { return (lo.array() > hi.array()).any(); }
  /// True when the closed boxes meet (touching counts); false when either is empty.
  bool overlaps(const Aabb& o) const {
    return !empty() && !o.empty() && (lo.array() <= o.hi.array()).all() &&
           (o.lo.array() <= hi.array()).all();
  }
  /// True when o lies inside this box (an empty o lies in any box).
  bool contains(const Aabb& o) const {
    return o.empty() || ((lo.array() <= o.lo.array()).all() && (o.hi.array() <= hi.array()).all());
  }
  /// Inflates the box by r (m) on every side.
  void inflate(double r) {
    lo.array() -= r;
    hi.array() += r;
  }
};

/// Every (i, j) such that boxes a[i] and b[j] intersect (closed boxes, touching counts),
/// each pair once, in no particular order; `out` is cleared first. Boxes must be finite.
void overlapping_box_pairs(const std::vector<Aabb>& a, const std::vector<Aabb>& b,
                           std::vector<std::pair<int, int>>& out);

/// Every (i, j), i < j, such that boxes[i] and boxes[j] intersect, each pair once; `out`
/// is cleared first.
void overlapping_box_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& out);

/// The same pairs as the self version above, found in two halves side by side with `lanes`
/// (serially when null): the boxes are split at the median of their centres along the axis
/// where the centres spread most; out[0] gets the pairs within the lower half and the pairs
/// across the cut, out[1] those within the upper half. Each pair (i < j) is in exactly one
/// list, and the lists do not depend on `lanes`.
void overlapping_box_pairs(const std::vector<Aabb>& boxes,
                           std::array<std::vector<std::pair<int, int>>, 2>& out, TaskPair* lanes);

}  // namespace fabricdrape
