#include "fabricdrape/collision/ccd.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fabricdrape/collision/box_broad_phase.hpp"
#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

using Eigen::Vector3d;

// Additive CCD of one pair (header comment; Li et al. 2021, Algorithm 1). `x` holds the
// four points at t = 0, `dx` their displacements over the whole step; `edge_edge` selects
// the distance and the rate bound. Returns the pair's safe time of impact, or tmax + 1 when
// the pair stays safe over [0, tmax]. Requires d(x) > xi (checked by the caller).
double additive_ccd(Vector12d x, Vector12d dx, bool edge_edge, double xi, double tmax,
                    double eta, int max_iterations) {
  const auto d2 = [edge_edge](const Vector12d& y) {
    return edge_edge ? edge_edge_distance2(y.segment<3>(0), y.segment<3>(3), y.segment<3>(6),
                                           y.segment<3>(9))
                     : point_triangle_distance2(y.segment<3>(0), y.segment<3>(3),
                                                y.segment<3>(6), y.segment<3>(9));
  };
  const Vector3d mean = 0.25 * (dx.segment<3>(0) + dx.segment<3>(3) + dx.segment<3>(6) +
                                dx.segment<3>(9));
  double n[4];
  for (int k = 0; k < 4; ++k) {
    dx.segment<3>(3 * k) -= mean;
    n[k] = dx.segment<3>(3 * k).norm();
  }
  const double lp = edge_edge ? std::max(n[0], n[1]) + std::max(n[2], n[3])
                              : n[0] + std::max({n[1], n[2], n[3]});
  if (!(lp > 0.0)) return tmax + 1.0;  // no relative motion: the distance is constant
  double d = std::sqrt(d2(x));
  // The gap d - xi is evaluated as (d^2 - xi^2) / (d + xi), the paper's form.
  double gap = (d * d - xi * xi) / (d + xi);
  const double target = (1.0 - eta) * gap;
  double t = 0.0;
  for (int it = 0; it < max_iterations; ++it) {
    const double tl = eta * gap / lp;
    x += tl * dx;
    d = std::sqrt(d2(x));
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

/// Additive CCD of the listed pairs of one kind (point-triangle, or edge-edge when `ee`;
/// pairs sharing a node skipped): the smallest time of impact, or 1, and its pair in
/// `limiting` (left as it is when none comes before 1). Inputs checked by the caller.
double trace_kind(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                  const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                  const std::vector<std::array<int, 2>>& pairs, bool ee,
                  const CcdOptions& options, CcdPair& limiting) {
  const Eigen::MatrixX3i& F = mesh.triangles();
  const Eigen::MatrixX2i& E = mesh.edges();
  const auto P0 = [&](int i) { return Vector3d(x0.segment<3>(3 * i)); };
  const auto P1 = [&](int i) { return Vector3d(x1.segment<3>(3 * i)); };
  double t = 1.0;
  const double eta = options.conservative_rescaling;
  const auto run = [&](const int (&nodes)[4]) {
    Vector12d x, dx;
    for (int k = 0; k < 4; ++k) {
      x.segment<3>(3 * k) = P0(nodes[k]);
      dx.segment<3>(3 * k) = P1(nodes[k]) - P0(nodes[k]);
    }
    const double d0 = std::sqrt(
        ee ? edge_edge_distance2(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6), x.segment<3>(9))
           : point_triangle_distance2(x.segment<3>(0), x.segment<3>(3), x.segment<3>(6),
                                      x.segment<3>(9)));
    if (!(d0 > min_separation_m))
      throw SimulationError(
          std::string("max_safe_fraction: the start state x0 already has ") +
          (ee ? "edges (" : "node ") + std::to_string(nodes[0]) +
          (ee ? "-" + std::to_string(nodes[1]) + ") and (" : " and triangle (") +
          std::to_string(nodes[ee ? 2 : 1]) + "-" + std::to_string(nodes[ee ? 3 : 2]) +
          (ee ? "" : "-" + std::to_string(nodes[3])) + ") at distance " + format_number(d0) +
          " m <= min_separation_m = " + format_number(min_separation_m) + " m");
    // Only pairs that could end before the current minimum matter: tmax = t.
    const double toi = additive_ccd(x, dx, ee, min_separation_m, t, eta, options.max_iterations);
    if (toi <= t) {
      t = toi;
      limiting = CcdPair{ee, {{nodes[0], nodes[1], nodes[2], nodes[3]}}};
    }
  };
  for (const auto& [p, q] : pairs) {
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
  return t;
}

/// Additive CCD of every listed pair: the smallest time of impact, or 1. The two kinds run
/// side by side with `lanes`; the result and `limiting` are those of one pass over the
/// point-triangle pairs and then the edge-edge pairs (a later pair at an equal or earlier
/// time takes over): the minimum does not depend on the order, and an edge-edge pair found
/// before 1 at a time <= the point-triangle minimum would have taken over in that pass too.
/// The first pair already too close at x0 throws, point-triangle pairs first.
double trace_pairs(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x0,
                   const Eigen::Ref<const Eigen::VectorXd>& x1, double min_separation_m,
                   const std::vector<std::array<int, 2>>& point_triangle,
                   const std::vector<std::array<int, 2>>& edge_edge, const CcdOptions& options,
                   CcdPair* limiting, TaskPair* lanes) {
  CcdPair pt_pair, ee_pair;
  double t_pt = 1.0, t_ee = 1.0;
  run_pair(
      lanes,
      [&] { t_pt = trace_kind(mesh, x0, x1, min_separation_m, point_triangle, false, options, pt_pair); },
      [&] { t_ee = trace_kind(mesh, x0, x1, min_separation_m, edge_edge, true, options, ee_pair); });
  const bool ee_wins = ee_pair.nodes[0] >= 0 && t_ee <= t_pt;
  if (limiting) *limiting = ee_wins ? ee_pair : pt_pair;
  return std::min(t_pt, t_ee);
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
  return std::min(1.0, additive_ccd(x0, dx, edge_edge, min_separation_m, 1.0,
                                    options.conservative_rescaling, options.max_iterations));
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
  // The two broad phases side by side with `lanes` (each fills its own list).
  std::vector<std::array<int, 2>> pt, ee;
  run_pair(
      lanes,
      [&] {
        std::vector<std::pair<int, int>> pairs;
        overlapping_box_pairs(vb, fb, pairs);
        pt.reserve(pairs.size());
        for (const auto& [v, f] : pairs) pt.push_back({v, f});
      },
      [&] {
        std::vector<std::pair<int, int>> pairs;
        overlapping_box_pairs(eb, pairs);
        ee.reserve(pairs.size());
        for (const auto& [a, b] : pairs) ee.push_back({a, b});
      });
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
