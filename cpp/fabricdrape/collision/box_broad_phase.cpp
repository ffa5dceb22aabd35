#include "fabricdrape/collision/box_broad_phase.hpp"

// fabricdrape_core is compiled with -UNDEBUG for Simbody's sake; this file includes no
// Simbody header, so CGAL's internal assertions are switched off (as in
// triangle_mesh_tree.cpp).
#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include <CGAL/Box_intersection_d/Box_with_info_d.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <limits>

#include "fabricdrape/common/task_pair.hpp"

namespace fabricdrape {
namespace {

// ID_EXPLICIT: CGAL gives each box a unique id at construction, used to break ties between
// boxes with equal coordinates and to report each self pair once.
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int,
                                                      CGAL::Box_intersection_d::ID_EXPLICIT>;

// CGAL's segment-tree recursion switches to a plain two-way scan below `cutoff` boxes
// (CGAL 5.5 manual, "Intersecting Sequences of dD Iso-oriented Boxes", sec. "Runtime
// Performance": the default 10 is a tuning parameter). Measured on the self-contact
// candidates of Example 1's 50 x 50 cloth draped at 0.3 s (inflated boxes, 2,500 nodes
// against 4,802 triangles; 7,203 edges among themselves): 6.0 and 11.8 ms with 10,
// 2.1 and 3.7 ms with 300, 3.0 and 4.4 ms with 1,000.
constexpr std::ptrdiff_t kScanCutoff = 300;

Box to_box(const Aabb& b, int id) {
  double lo[3] = {b.lo.x(), b.lo.y(), b.lo.z()};
  double hi[3] = {b.hi.x(), b.hi.y(), b.hi.z()};
  return Box(lo, hi, id);
}

void to_boxes(const std::vector<Aabb>& in, std::vector<Box>& out) {
  out.clear();
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i)
    if (!in[i].empty()) out.push_back(to_box(in[i], static_cast<int>(i)));  // empty: meets nothing
}

// Appends every overlapping pair within `bx` as (min id, max id).
void self_pairs(std::vector<Box>& bx, std::vector<std::pair<int, int>>& out) {
  if (bx.size() < 2) return;
  CGAL::box_self_intersection_d(bx.begin(), bx.end(), [&out](const Box& x, const Box& y) {
    out.emplace_back(std::min(x.info(), y.info()), std::max(x.info(), y.info()));
  }, kScanCutoff);
}

}  // namespace

void overlapping_box_pairs(const std::vector<Aabb>& a, const std::vector<Aabb>& b,
                           std::vector<std::pair<int, int>>& out) {
  out.clear();
  std::vector<Box> ba, bb;
  to_boxes(a, ba);
  to_boxes(b, bb);
  if (ba.empty() || bb.empty()) return;
  CGAL::box_intersection_d(ba.begin(), ba.end(), bb.begin(), bb.end(),
                           [&out](const Box& x, const Box& y) {
                             out.emplace_back(x.info(), y.info());
                           },
                           kScanCutoff);
}

void overlapping_box_pairs(const std::vector<Aabb>& boxes, std::vector<std::pair<int, int>>& out) {
  out.clear();
  std::vector<Box> bx;
  to_boxes(boxes, bx);
  self_pairs(bx, out);
}

void overlapping_box_pairs(const std::vector<Aabb>& boxes,
                           std::array<std::vector<std::pair<int, int>>, 2>& out, TaskPair* lanes) {
  out[0].clear();
  out[1].clear();
  std::vector<int> ids;
  ids.reserve(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i)
    if (!boxes[i].empty()) ids.push_back(static_cast<int>(i));
  if (ids.size() < 2) return;
  // The cut: the median centre along the axis of widest centre spread.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int i : ids) {
    const Eigen::Vector3d c = boxes[i].lo + boxes[i].hi;  // twice the centre
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  int k = 0;
  (hi - lo).maxCoeff(&k);
  const auto centre = [&](int i) { return boxes[i].lo[k] + boxes[i].hi[k]; };
  const auto mid = ids.begin() + static_cast<std::ptrdiff_t>(ids.size() / 2);
  // Ties broken by index, so the halves are a function of the boxes alone.
  std::nth_element(ids.begin(), mid, ids.end(), [&](int a, int b) {
    const double ca = centre(a), cb = centre(b);
    return ca < cb || (ca == cb && a < b);
  });
  std::vector<Box> lower, upper, lower_cut, upper_cut;
  lower.reserve(ids.size() / 2);
  upper.reserve(ids.size() - ids.size() / 2);
  double lower_hi = -std::numeric_limits<double>::infinity();
  double upper_lo = std::numeric_limits<double>::infinity();
  for (auto it = ids.begin(); it != mid; ++it) lower_hi = std::max(lower_hi, boxes[*it].hi[k]);
  for (auto it = mid; it != ids.end(); ++it) upper_lo = std::min(upper_lo, boxes[*it].lo[k]);
  // A pair across the cut overlaps along k, so its lower box reaches up to upper_lo and its
  // upper box down to lower_hi: only those boxes take part in the crossing call.
  for (auto it = ids.begin(); it != mid; ++it) {
    lower.push_back(to_box(boxes[*it], *it));
    if (boxes[*it].hi[k] >= upper_lo) lower_cut.push_back(lower.back());
  }
  for (auto it = mid; it != ids.end(); ++it) {
    upper.push_back(to_box(boxes[*it], *it));
    if (boxes[*it].lo[k] <= lower_hi) upper_cut.push_back(upper.back());
  }
  run_pair(
      lanes,
      [&] {
        self_pairs(lower, out[0]);
        if (lower_cut.empty() || upper_cut.empty()) return;
        CGAL::box_intersection_d(lower_cut.begin(), lower_cut.end(), upper_cut.begin(),
                                 upper_cut.end(),
                                 [&](const Box& x, const Box& y) {
                                   out[0].emplace_back(std::min(x.info(), y.info()),
                                                       std::max(x.info(), y.info()));
                                 },
                                 kScanCutoff);
      },
      [&] { self_pairs(upper, out[1]); });
}

}  // namespace fabricdrape
