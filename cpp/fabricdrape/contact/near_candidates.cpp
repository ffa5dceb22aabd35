#include "fabricdrape/contact/near_candidates.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <vector>

#include "fabricdrape/collision/distance_bound.hpp"
#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

// Grows [lo, hi] (per axis) by the displacements x - x_ref.
void displacement_box(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& x_ref,
                      Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  for (Eigen::Index i = 0; i < x.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      const double d = x[i + k] - x_ref[i + k];
      lo[k] = std::min(lo[k], d);
      hi[k] = std::max(hi[k], d);
    }
}

// max_i |x_i - x_ref_i - c|^2, m^2.
double max_offset2(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::VectorXd& x_ref,
                   const Eigen::Vector3d& c) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < x.size(); i += 3) {
    const double a = x[i] - x_ref[i] - c[0], b = x[i + 1] - x_ref[i + 1] - c[1],
                 d = x[i + 2] - x_ref[i + 2] - c[2];
    m = std::max(m, a * a + b * b + d * d);
  }
  return m;
}

// True when 2 D(c) < slack at every state of `xs` for one c, the centre of the common box of
// their displacements (the slack reduced by a relative 1e-9 for rounding), and every state
// is finite and of the refresh's size.
bool covered(const NearCandidates& near, double reach_m,
             std::initializer_list<const Eigen::Ref<const Eigen::VectorXd>*> xs) {
  if (near.reach_m != reach_m || near.refreshes == 0) return false;
  for (const auto* x : xs)
    if (x->size() != near.x_ref_m.size() || x->size() % 3 != 0 || !x->allFinite()) return false;
  if (near.x_ref_m.size() == 0) return true;
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(inf), hi = Eigen::Vector3d::Constant(-inf);
  for (const auto* x : xs) displacement_box(*x, near.x_ref_m, lo, hi);
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  const double half = 0.5 * std::min(near.slack_m, near.refreshed_slack_m) * (1.0 - 1e-9);
  for (const auto* x : xs)
    if (!(max_offset2(*x, near.x_ref_m, c) < half * half)) return false;
  return true;
}

}  // namespace

bool near_covers(const NearCandidates& near, double reach_m,
                 const Eigen::Ref<const Eigen::VectorXd>& x) {
  return covered(near, reach_m, {&x});
}

bool near_covers_path(const NearCandidates& near, double reach_m,
                      const Eigen::Ref<const Eigen::VectorXd>& x0,
                      const Eigen::Ref<const Eigen::VectorXd>& x1) {
  return covered(near, reach_m, {&x0, &x1});
}

void refresh_near(NearCandidates& near, const SelfContactCandidates& all,
                  const Eigen::MatrixX3i& F, const Eigen::MatrixX2i& E,
                  const Eigen::Ref<const Eigen::VectorXd>& x, double reach_m, TaskPair* lanes) {
  if (!(near.slack_m > 0) || !std::isfinite(near.slack_m))
    throw InvalidInput("NearCandidates",
                       {{"slack_m", format_number(near.slack_m), "must be finite and > 0 (m)"}});
  if (!(reach_m >= 0) || !std::isfinite(reach_m))
    throw InvalidInput("refresh_near",
                       {{"reach_m", format_number(reach_m), "must be finite and >= 0 (m)"}});
  const double R = reach_m + near.slack_m, R2 = R * R;
  const size_t npt = all.point_triangle.size(), n = npt + all.edge_edge.size();
  // Candidates [first, last) of the point-triangle pairs followed by the edge-edge pairs,
  // closer than R: the cheap bound first (distance_bound.hpp), then the exact distance.
  const auto scan = [&](size_t first, size_t last, SelfContactCandidates& out) {
    out.point_triangle.clear();
    out.edge_edge.clear();
    for (size_t q = first; q < std::min(last, npt); ++q) {
      const auto& pt = all.point_triangle[q];
      const Eigen::Vector3d P = x.segment<3>(3 * pt[0]), A = x.segment<3>(3 * F(pt[1], 0)),
                            B = x.segment<3>(3 * F(pt[1], 1)), C = x.segment<3>(3 * F(pt[1], 2));
      if (point_triangle_distance_bound(P, A, B, C, R) >= R) continue;
      if (point_triangle_distance2(P, A, B, C) < R2) out.point_triangle.push_back(pt);
    }
    for (size_t q = std::max(first, npt); q < last; ++q) {
      const auto& ee = all.edge_edge[q - npt];
      const Eigen::Vector3d A0 = x.segment<3>(3 * E(ee[0], 0)), A1 = x.segment<3>(3 * E(ee[0], 1)),
                            B0 = x.segment<3>(3 * E(ee[1], 0)), B1 = x.segment<3>(3 * E(ee[1], 1));
      if (edge_edge_distance_bound(A0, A1, B0, B1, R) >= R) continue;
      if (edge_edge_distance2(A0, A1, B0, B1) < R2) out.edge_edge.push_back(ee);
    }
  };
  SelfContactCandidates second;
  const size_t mid = n / 2;
  run_pair(lanes, [&] { scan(0, mid, near.pairs); }, [&] { scan(mid, n, second); });
  near.pairs.point_triangle.insert(near.pairs.point_triangle.end(),
                                   second.point_triangle.begin(), second.point_triangle.end());
  near.pairs.edge_edge.insert(near.pairs.edge_edge.end(), second.edge_edge.begin(),
                              second.edge_edge.end());
  // A canonical order (ascending index pairs), whatever the broad phase's list and its
  // history: the narrow phases sum their pairs' terms in this order, so the forces and the
  // trajectory do not depend on when the Verlet list was rebuilt or with which margin.
  std::sort(near.pairs.point_triangle.begin(), near.pairs.point_triangle.end());
  std::sort(near.pairs.edge_edge.begin(), near.pairs.edge_edge.end());
  near.x_ref_m = x;
  near.reach_m = reach_m;
  near.refreshed_slack_m = near.slack_m;
  ++near.refreshes;
}

}  // namespace fabricdrape
