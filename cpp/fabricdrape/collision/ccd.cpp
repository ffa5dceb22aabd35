#include "fabricdrape/collision/ccd.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fabricdrape/collision/box_broad_phase.hpp"
#include "fabricdrape/collision/distance_bound.hpp"
#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/collision/primitive_pairs.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

using Eigen::Vector3d;

// One pair's displacements over the step with their mean removed (a common translation
// changes no distance), and the bound lp on the rate at which its distance can shrink
// (header comment, step 1).
struct RelativeMotion {
  Vector12d dx;
  double lp = 0.0;
};

RelativeMotion relative_motion(Vector12d dx, bool edge_edge) {
  const Vector3d mean = 0.25 * (dx.segment<3>(0) + dx.segment<3>(3) + dx.segment<3>(6) +
                                dx.segment<3>(9));
  double n[4];
  for (int k = 0; k < 4; ++k) {
    dx.segment<3>(3 * k) -= mean;
    n[k] = dx.segment<3>(3 * k).norm();
  }
  return {dx, edge_edge ? std::max(n[0], n[1]) + std::max(n[2], n[3])
                        : n[0] + std::max({n[1], n[2], n[3]})};
}

double pair_distance2(const Vector12d& y, bool edge_edge) {
  return edge_edge ? edge_edge_distance2(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6),
                                         y.segment<3>(9))
                   : point_triangle_distance2(y.segment<3>(0), y.segment<3>(3),
                                              y.segment<3>(6), y.segment<3>(9));
}

// Additive CCD of one pair (header comment; Li et al. 2021, Algorithm 1). `x` holds the
// four points at t = 0 and `m` their relative motion over the whole step, `d0` the
// distance at t = 0 (> xi, checked by the caller); `edge_edge` selects the distance.
// Returns the pair's safe time of impact, or tmax + 1 when the pair stays safe over
// [0, tmax].
double additive_ccd(Vector12d x, const RelativeMotion& m, double d0, bool edge_edge, double xi,
                    double tmax, double eta, int max_iterations) {
  if (!(m.lp > 0.0)) return tmax + 1.0;  // no relative motion: the distance is constant
  // The gap d - xi is evaluated as (d^2 - xi^2) / (d + xi), the paper's form.
  double gap = (d0 * d0 - xi * xi) / (d0 + xi);
  const double target = (1.0 - eta) * gap;
  double t = 0.0;
  for (int it = 0; it < max_iterations; ++it) {
    const double tl = eta * gap / m.lp;
    // The first advance past tmax ends the pair (t = 0 cannot be returned), so its
    // distance need not be evaluated.
    if (it == 0 && tl > tmax) return tmax + 1.0;
    x += tl * m.dx;
    const double d = std::sqrt(pair_distance2(x, edge_edge));
    gap = (d * d - xi * xi) / (d + xi);
    if (t > 0.0 && gap < target) return t;
    t += tl;
    if (t > tmax) return tmax + 1.0;
  }
  return t;  // iteration cap: t is still safe (see header)
}

}  // namespace

namespace {

void check_ccd_inputs(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                      const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                      const CcdOptions& options) {
  const int nv = mesh.num_nodes();
  ViolationList vl("max_safe_fraction");
  if (x0.size() != 3 * nv)
    vl.add("x0", "size " + std::to_string(x0.size()), "must be 3 * #V = " + std::to_string(3 * nv));
  if (x1.size() != 3 * nv)
    vl.add("x1", "size " + std::to_string(x1.size()), "must be 3 * #V = " + std::to_string(3 * nv));
  if (x0.size() == 3 * nv && !x0.allFinite()) vl.add("x0", "non-finite entries", "must be finite (m)");
  if (x1.size() == 3 * nv && !x1.allFinite()) vl.add("x1", "non-finite entries", "must be finite (m)");
  vl.require_non_negative("min_separation_m", min_separation_m, "m");
  if (!(options.conservative_rescaling > 0 && options.conservative_rescaling < 1))
    vl.add("options.conservative_rescaling", format_number(options.conservative_rescaling),
           "must be in (0, 1)");
  if (options.max_iterations < 1)
    vl.add("options.max_iterations", std::to_string(options.max_iterations), "must be >= 1");
  vl.throw_if_any();
}

/// Additive CCD of the pairs [begin, end) of one kind (point-triangle, or edge-edge when
/// `ee`; pairs sharing a node skipped), continuing a pass whose smallest time of impact so
/// far is `t` (1 at the start): lowers `t` to each pair's time of impact at or below it and
/// sets `limiting` to that pair (a later pair at an equal time takes over). Inputs checked
/// by the caller.
using PairIt = std::vector<std::array<int, 2>>::const_iterator;
void trace_kind(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                PairIt begin, PairIt end, bool ee, const CcdOptions& options, double& t,
                CcdPair& limiting) {
  const Eigen::MatrixX3i& F = mesh.triangles();
  const Eigen::MatrixX2i& E = mesh.edges();
  const auto P0 = [&](int i) { return Vector3d(x0.segment<3>(3 * i)); };
  const auto P1 = [&](int i) { return Vector3d(x1.segment<3>(3 * i)); };
  const double eta = options.conservative_rescaling;
  const double xi = min_separation_m;
  const auto run = [&](const int (&nodes)[4]) {
    Vector12d x, dx;
    for (int k = 0; k < 4; ++k) {
      x.segment<3>(3 * k) = P0(nodes[k]);
      dx.segment<3>(3 * k) = P1(nodes[k]) - P0(nodes[k]);
    }
    const RelativeMotion m = relative_motion(dx, ee);
    // A pair so far apart (distance_bound.hpp) that even its first advance,
    // eta (d0 - xi) / lp >= eta (lb - xi) / lp, passes t is safe without an exact
    // distance (additive_ccd would return at its first advance); the factor keeps the
    // bound's rounding on the safe side. Then d0 > lb > xi, so the start check holds too.
    const double enough = xi + m.lp * t / (eta * (1.0 - 1e-12));
    const Vector3d q[4] = {x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9)};
    const double lb = ee ? edge_edge_distance_bound(q[0], q[1], q[2], q[3], enough)
                         : point_triangle_distance_bound(q[0], q[1], q[2], q[3], enough);
    if (lb > xi && m.lp * t < eta * (lb - xi) * (1.0 - 1e-12)) return;
    const double d0 = std::sqrt(pair_distance2(x, ee));
    if (!(d0 > xi))
      throw SimulationError(
          std::string("max_safe_fraction: the start state x0 already has ") +
          (ee ? "edges (" : "node ") + std::to_string(nodes[0]) +
          (ee ? "-" + std::to_string(nodes[1]) + ") and (" : " and triangle (") +
          std::to_string(nodes[ee ? 2 : 1]) + "-" + std::to_string(nodes[ee ? 3 : 2]) +
          (ee ? "" : "-" + std::to_string(nodes[3])) + ") at distance " + format_number(d0) +
          " m <= min_separation_m = " + format_number(min_separation_m) + " m");
    // Only pairs that could end before the current minimum matter: tmax = t.
    const double toi = additive_ccd(x, m, d0, ee, xi, t, eta, options.max_iterations);
    if (toi <= t) {
      t = toi;
      limiting = CcdPair{ee, {{nodes[0], nodes[1], nodes[2], nodes[3]}}};
    }
  };
  for (PairIt it = begin; it != end; ++it) {
    const auto& [p, q] = *it;
    if (ee) {
      const int nodes[4] = {E(p, 0), E(p, 1), E(q, 0), E(q, 1)};
      if (nodes[0] == nodes[2] || nodes[0] == nodes[3] || nodes[1] == nodes[2] ||
          nodes[1] == nodes[3])
        continue;
      run(nodes);
    } else {
      if (F(q, 0) == p || F(q, 1) == p || F(q, 2) == p) continue;
      const int nodes[4] = {p, F(q, 0), F(q, 1), F(q, 2)};
      run(nodes);
    }
  }
}

/// Additive CCD of every listed pair: the smallest time of impact, or 1. With `lanes` the
/// caller traces the point-triangle pairs and then the first edge-edge pairs, the helper the
/// rest of the edge-edge pairs (split so that both trace about as many pairs); the result
/// and `limiting` are those of one pass over the point-triangle pairs and then the edge-edge
/// pairs (a later pair at an equal or earlier time takes over): a pair's time of impact at
/// or below a pass's running minimum does not depend on that minimum, so the minimum does
/// not depend on the split, and a helper pair found before 1 at a time <= the caller's
/// minimum would have taken over in the one pass too. The first pair already too close at
/// x0 throws, the caller's pairs first (so point-triangle pairs first).
double trace_pairs(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                   const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                   const std::vector<std::array<int, 2>>& point_triangle,
                   const std::vector<std::array<int, 2>>& edge_edge, const CcdOptions& options,
                   CcdPair* limiting, TaskPair* lanes) {
  CcdPair here_pair, there_pair;
  double t_here = 1.0, t_there = 1.0;
  const size_t n_pt = point_triangle.size(), n_ee = edge_edge.size();
  const size_t split = n_ee > n_pt ? (n_ee - n_pt) / 2 : 0;
  const PairIt ee_split = edge_edge.begin() + static_cast<std::ptrdiff_t>(split);
  run_pair(
      lanes,
      [&] {
        trace_kind(mesh, x0, x1, min_separation_m, point_triangle.begin(), point_triangle.end(),
                   false, options, t_here, here_pair);
        trace_kind(mesh, x0, x1, min_separation_m, edge_edge.begin(), ee_split, true, options,
                   t_here, here_pair);
      },
      [&] {
        trace_kind(mesh, x0, x1, min_separation_m, ee_split, edge_edge.end(), true, options,
                   t_there, there_pair);
      });
  const bool there_wins = there_pair.nodes[0] >= 0 && t_there <= t_here;
  if (limiting) *limiting = there_wins ? there_pair : here_pair;
  return std::min(t_here, t_there);
}

}  // namespace

namespace {

// One pair's CCD with its inputs checked (point_triangle_safe_fraction, edge_edge_safe_fraction).
double pair_safe_fraction(const char* who, const Vector12d& x0, const Vector12d& dx,
                          bool edge_edge, double min_separation_m, const CcdOptions& options) {
  if (!x0.allFinite() || !dx.allFinite() || !(min_separation_m >= 0) ||
      !(options.conservative_rescaling > 0 && options.conservative_rescaling < 1) ||
      options.max_iterations < 1)
    throw InvalidInput(who,
                       {{"x0_m, dx_m, min_separation_m, options", "non-finite or out of range",
                         "must be finite, min_separation_m >= 0, rescaling in (0, 1), "
                         "max_iterations >= 1"}});
  const Vector3d a = x0.segment<3>(0), b = x0.segment<3>(3), c = x0.segment<3>(6),
                 d = x0.segment<3>(9);
  const double d0 = std::sqrt(edge_edge ? edge_edge_distance2(a, b, c, d)
                                        : point_triangle_distance2(a, b, c, d));
  if (!(d0 > min_separation_m))
    throw SimulationError(std::string(who) + ": the start distance " + format_number(d0) +
                          " m is <= min_separation_m = " + format_number(min_separation_m) + " m");
  return std::min(1.0, additive_ccd(x0, relative_motion(dx, edge_edge), d0, edge_edge,
                                    min_separation_m, 1.0, options.conservative_rescaling,
                                    options.max_iterations));
}

}  // namespace

double point_triangle_safe_fraction(const Vector12d& x0, const Vector12d& dx,
                                    double min_separation_m, const CcdOptions& options) {
  return pair_safe_fraction("point_triangle_safe_fraction", x0, dx, false, min_separation_m,
                            options);
}

double edge_edge_safe_fraction(const Vector12d& x0, const Vector12d& dx,
                               double min_separation_m, const CcdOptions& options) {
  return pair_safe_fraction("edge_edge_safe_fraction", x0, dx, true, min_separation_m, options);
}

double max_safe_fraction(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                         const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                         const CcdOptions& options, CcdPair* limiting, TaskPair* lanes) {
  check_ccd_inputs(mesh, x0, x1, min_separation_m, options);
  const int nv = mesh.num_nodes();
  const Eigen::MatrixX3i& F = mesh.triangles();
  const Eigen::MatrixX2i& E = mesh.edges();
  const double r = 0.5 * min_separation_m;
  std::vector<Aabb> vb(nv), fb(F.rows()), eb(E.rows());
  const auto P0 = [&](int i) { return Vector3d(x0.segment<3>(3 * i)); };
  const auto P1 = [&](int i) { return Vector3d(x1.segment<3>(3 * i)); };
  for (int i = 0; i < nv; ++i) {
    vb[i].extend(P0(i));
    vb[i].extend(P1(i));
    vb[i].inflate(r);
  }
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      fb[f].extend(P0(F(f, k)));
      fb[f].extend(P1(F(f, k)));
    }
    fb[f].inflate(r);
  }
  for (int e = 0; e < E.rows(); ++e) {
    for (int k = 0; k < 2; ++k) {
      eb[e].extend(P0(E(e, k)));
      eb[e].extend(P1(E(e, k)));
    }
    eb[e].inflate(r);
  }
  std::vector<std::array<int, 2>> pt, ee;
  overlapping_primitive_pairs(F, E, PrimitiveOwners(mesh), vb, eb, fb, pt, ee, lanes);
  return trace_pairs(mesh, x0, x1, min_separation_m, pt, ee, options, limiting, lanes);
}

double max_safe_fraction(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                         const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                         const std::vector<std::array<int, 2>>& point_triangle,
                         const std::vector<std::array<int, 2>>& edge_edge,
                         const CcdOptions& options, CcdPair* limiting, TaskPair* lanes) {
  check_ccd_inputs(mesh, x0, x1, min_separation_m, options);
  const int nv = mesh.num_nodes();
  const long nf = mesh.triangles().rows(), ne = mesh.edges().rows();
  for (const auto& [v, f] : point_triangle)
    if (v < 0 || v >= nv || f < 0 || f >= nf)
      throw InvalidInput("max_safe_fraction",
                         {{"point_triangle", "(" + std::to_string(v) + ", " + std::to_string(f) + ")",
                           "node must be in [0, #V), triangle in [0, #F)"}});
  for (const auto& [a, b] : edge_edge)
    if (a < 0 || a >= ne || b < 0 || b >= ne)
      throw InvalidInput("max_safe_fraction",
                         {{"edge_edge", "(" + std::to_string(a) + ", " + std::to_string(b) + ")",
                           "edges must be in [0, #E)"}});
  return trace_pairs(mesh, x0, x1, min_separation_m, point_triangle, edge_edge, options, limiting,
                     lanes);
}

}  // namespace fabricdrape
