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

void to_boxes(const std::vector<Aabb>& in, std::vector<Box>& out) {
  out.clear();
  out.reserve(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    double lo[3] = {in[i].lo.x(), in[i].lo.y(), in[i].lo.z()};
    double hi[3] = {in[i].hi.x(), in[i].hi.y(), in[i].hi.z()};
    if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) continue;  // empty: meets nothing
    out.emplace_back(lo, hi, static_cast<int>(i));
  }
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
  if (bx.size() < 2) return;
  CGAL::box_self_intersection_d(bx.begin(), bx.end(), [&out](const Box& x, const Box& y) {
    out.emplace_back(std::min(x.info(), y.info()), std::max(x.info(), y.info()));
  }, kScanCutoff);
}

}  // namespace fabricdrape
