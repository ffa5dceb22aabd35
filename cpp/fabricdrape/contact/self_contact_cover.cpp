// Validity of the self-contact Verlet list (SelfContactCandidateCache, self_contact.hpp):
// covers(), covers_path() and updated_at().
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "fabricdrape/contact/self_contact.hpp"

namespace fabricdrape {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The "apart" refinement's grid has at most this many cells along each of its two axes (a
// cell side above c only makes the test stricter), and a node's swept interval may span at
// most kMaxSpan cells along each (else the test gives up: the step moved it too far).
constexpr int kMaxCells = 64;
constexpr int kMaxSpan = 8;

bool usable(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x) {
  return cache.x_ref_m.size() == x.size() && x.size() % 3 == 0 && x.allFinite();
}

bool has_orders(const SelfContactCandidateCache& cache, Eigen::Index n) {
  for (int k = 0; k < 3; ++k)
    if (cache.order[k].size() != static_cast<size_t>(n) ||
        cache.sorted_ref_m[k].size() != static_cast<size_t>(n))
      return false;
  return true;
}

// The displacement span test: along each axis the displacements x - x_ref span at most
// margin (it implies the order criterion; used for caches without sorted orders).
bool span_within_margin(const SelfContactCandidateCache& cache,
                        const Eigen::Ref<const Eigen::VectorXd>& x) {
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = x[k] - cache.x_ref_m[k];
  for (Eigen::Index i = 3; i < x.size(); ++i) {
    const double d = x[i] - cache.x_ref_m[i];
    const int k = static_cast<int>(i % 3);
    lo[k] = std::min(lo[k], d);
    hi[k] = std::max(hi[k], d);
  }
  for (int k = 0; k < 3; ++k)
    if (!(hi[k] - lo[k] <= cache.margin_m)) return false;
  return true;
}

// Left-out pairs were more than T = reach + margin apart along their axis; T is lowered by a
// relative 1e-9 so that the rounding of the broad phase's box inflation cannot leave such a
// pair unchecked (checking more node pairs only makes the test stricter).
double order_gap(const SelfContactCandidateCache& cache) {
  return (cache.reach_m + cache.margin_m) * (1.0 - 1e-9);
}

// The plain order criterion along axis k at x.
bool order_holds(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x,
                 int k) {
  const double T = order_gap(cache);
  const std::vector<int>& o = cache.order[k];
  const std::vector<double>& u = cache.sorted_ref_m[k];
  // Sweep j up the x_ref order; `below` is the largest current coordinate among the nodes
  // i with u_i <= u_j - T (a prefix of the order, since u is sorted).
  double below = -kInf;
  size_t i = 0;
  for (size_t j = 0; j < o.size(); ++j) {
    for (; i < j && u[i] <= u[j] - T; ++i) below = std::max(below, x[3 * o[i] + k]);
    if (!(x[3 * o[j] + k] - below > cache.reach_m)) return false;
  }
  return true;
}

// The longest edge of `E` at x, m.
double longest_edge_m(const Eigen::MatrixX2i& E, const Eigen::Ref<const Eigen::VectorXd>& x) {
  double m2 = 0.0;
  for (Eigen::Index e = 0; e < E.rows(); ++e)
    m2 = std::max(m2, (x.segment<3>(3 * E(e, 0)) - x.segment<3>(3 * E(e, 1))).squaredNorm());
  return std::sqrt(m2);
}

// Cells along one axis of the refinement's grid, over the nodes' swept intervals
// [min(x0, x1), max(x0, x1)] along axis a.
struct CellAxis {
  double origin = 0.0, side = 1.0;
  int count = 1;
  CellAxis(const Eigen::Ref<const Eigen::VectorXd>& x0, const Eigen::Ref<const Eigen::VectorXd>& x1,
           int a, double c) {
    double lo = kInf, hi = -kInf;
    for (Eigen::Index i = a; i < x0.size(); i += 3) {
      lo = std::min({lo, x0[i], x1[i]});
      hi = std::max({hi, x0[i], x1[i]});
    }
    origin = lo;
    side = std::max(c, (hi - lo) / (kMaxCells - 1));
    count = std::min(kMaxCells, static_cast<int>(std::floor((hi - lo) / side)) + 1);
  }
  int cell(double v) const {
    return std::clamp(static_cast<int>(std::floor((v - origin) / side)), 0, count - 1);
  }
};

// The order criterion along axis k on the segment x0 -> x1 with the "apart" refinement
// (self_contact.hpp): for each node j (up the x_ref order), the largest current coordinate
// along k, at each end, of the nodes i with u_i <= u_j - T whose swept cells along both
// other axes come within one cell of j's. A node i missed by that query has a swept interval
// more than one cell side (>= c) from j's along some other axis, so the two stay more than
// c apart there at every state of the segment.
bool apart_order_holds(const SelfContactCandidateCache& cache,
                       const Eigen::Ref<const Eigen::VectorXd>& x0,
                       const Eigen::Ref<const Eigen::VectorXd>& x1, int k, double c) {
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const CellAxis A(x0, x1, a, c), B(x0, x1, b, c);
  const std::vector<int>& o = cache.order[k];
  const std::vector<double>& u = cache.sorted_ref_m[k];
  const size_t n = o.size();
  // Each node's swept cell ranges [lo, hi] along a and b.
  std::vector<std::array<int, 4>> range(n);
  for (size_t v = 0; v < n; ++v) {
    const double pa = x0[3 * v + a], qa = x1[3 * v + a], pb = x0[3 * v + b], qb = x1[3 * v + b];
    range[v] = {A.cell(std::min(pa, qa)), A.cell(std::max(pa, qa)), B.cell(std::min(pb, qb)),
                B.cell(std::max(pb, qb))};
    if (range[v][1] - range[v][0] >= kMaxSpan || range[v][3] - range[v][2] >= kMaxSpan)
      return false;
  }
  // Per cell, the largest coordinate along k at each end among the prefix's nodes.
  std::vector<double> top0(static_cast<size_t>(A.count) * B.count, -kInf), top1(top0);
  const double T = order_gap(cache);
  size_t i = 0;
  for (size_t j = 0; j < n; ++j) {
    for (; i < j && u[i] <= u[j] - T; ++i) {
      const int v = o[i];
      const auto& r = range[v];
      for (int p = r[0]; p <= r[1]; ++p)
        for (int q = r[2]; q <= r[3]; ++q) {
          double& t0 = top0[static_cast<size_t>(p) * B.count + q];
          double& t1 = top1[static_cast<size_t>(p) * B.count + q];
          t0 = std::max(t0, x0[3 * v + k]);
          t1 = std::max(t1, x1[3 * v + k]);
        }
    }
    const int w = o[j];
    const auto& r = range[w];
    double m0 = -kInf, m1 = -kInf;
    for (int p = std::max(r[0] - 1, 0); p <= std::min(r[1] + 1, A.count - 1); ++p)
      for (int q = std::max(r[2] - 1, 0); q <= std::min(r[3] + 1, B.count - 1); ++q) {
        m0 = std::max(m0, top0[static_cast<size_t>(p) * B.count + q]);
        m1 = std::max(m1, top1[static_cast<size_t>(p) * B.count + q]);
      }
    if (!(x0[3 * w + k] - m0 > cache.reach_m) || !(x1[3 * w + k] - m1 > cache.reach_m))
      return false;
  }
  return true;
}

}  // namespace

bool updated_at(const SelfContactCandidateCache& cache,
                const Eigen::Ref<const Eigen::VectorXd>& x) {
  return cache.x_last_m.size() == x.size() && cache.x_last_m == x;
}

bool covers(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x) {
  return covers_path(cache, x, x);
}

bool covers_path(const SelfContactCandidateCache& cache, const Eigen::Ref<const Eigen::VectorXd>& x0,
                 const Eigen::Ref<const Eigen::VectorXd>& x1) {
  const bool same = &x0 == &x1 || (x0.size() == x1.size() && x0 == x1);
  if (updated_at(cache, x0) && (same || updated_at(cache, x1))) return true;
  if (!usable(cache, x0) || !usable(cache, x1)) return false;
  if (x0.size() == 0) return true;
  const Eigen::Index n = x0.size() / 3;
  if (!has_orders(cache, n))
    return span_within_margin(cache, x0) && (same || span_within_margin(cache, x1));
  double c = -1.0;  // reach + 2 L, computed when the plain sweep first fails
  for (int k = 0; k < 3; ++k) {
    if (order_holds(cache, x0, k) && (same || order_holds(cache, x1, k))) continue;
    if (c < 0.0) {
      const bool refine = cache.edges.rows() > 0 && cache.edges.minCoeff() >= 0 &&
                          cache.edges.maxCoeff() < n;
      if (!refine) return false;
      c = (cache.reach_m + 2.0 * std::max(longest_edge_m(cache.edges, x0),
                                          same ? 0.0 : longest_edge_m(cache.edges, x1))) *
          (1.0 + 1e-9);
    }
    if (!apart_order_holds(cache, x0, x1, k, c)) return false;
  }
  return true;
}

}  // namespace fabricdrape
