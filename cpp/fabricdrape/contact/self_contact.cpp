#include "fabricdrape/contact/self_contact.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "fabricdrape/collision/box_broad_phase.hpp"
#include "fabricdrape/collision/distance_bound.hpp"
#include "fabricdrape/collision/point_triangle.hpp"
#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/collision/primitive_pairs.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/small_matrix.hpp"
#include "fabricdrape/contact/distance2_barrier.hpp"
#include "fabricdrape/contact/edge_mollifier.hpp"

namespace fabricdrape {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x) { return format_number(x); }

}  // namespace

SelfContactBarrier::SelfContactBarrier(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg,
                                       SelfContactParameters params)
    : F_(mesh.triangles()),
      E_(mesh.edges()),
      owners_(mesh),
      mass_(std::move(node_mass_kg)),
      params_(params) {
  ViolationList vl("SelfContactBarrier");
  if (mass_.size() != mesh.num_nodes())
    vl.add("node_mass_kg", "size " + std::to_string(mass_.size()),
           "must have one mass per node (" + std::to_string(mesh.num_nodes()) + ")");
  check_barrier_inputs(vl, mass_, params_.dhat_m, params_.thickness_m,
                       params_.rest_gap_fraction, params_.gravity_m_s2, params_.kappa_1_s2);
  vl.throw_if_any();
  kappa_ = params_.kappa_1_s2
               ? *params_.kappa_1_s2
               : kappa_for_rest_gap(params_.dhat_m, params_.rest_gap_fraction,
                                    params_.gravity_m_s2) /
                     kSelfContactReferencePairWeight;
  rest_edge_length_m_ = mesh.rest_edge_lengths_m();  // for the mollifier's threshold
}

void SelfContactBarrier::check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * mass_.size())
    throw InvalidInput("SelfContactBarrier",
                       {{"x", "size " + std::to_string(x.size()),
                         "must have size 3 * #V = " + std::to_string(3 * mass_.size())}});
}

namespace {
// Exchanges the two caches' lists (the broad phase's with its sorted orders, and the near
// one), keeping each cache's settings and counters (margin_m, near.slack_m, rebuilds, ...).
void swap_lists(SelfContactCandidateCache& a, SelfContactCandidateCache& b) {
  using std::swap;
  swap(a.x_ref_m, b.x_ref_m);
  swap(a.candidates, b.candidates);
  swap(a.reach_m, b.reach_m);
  swap(a.order, b.order);
  swap(a.sorted_ref_m, b.sorted_ref_m);
  swap(a.edges, b.edges);
  swap(a.x_last_m, b.x_last_m);
  swap(a.near.reach_m, b.near.reach_m);
  swap(a.near.refreshed_slack_m, b.near.refreshed_slack_m);
  swap(a.near.x_ref_m, b.near.x_ref_m);
  swap(a.near.pairs, b.near.pairs);
}
}  // namespace

void SelfContactBarrier::update_candidates(const Eigen::Ref<const Eigen::VectorXd>& x,
                                           SelfContactCandidateCache& cache,
                                           TaskPair* lanes) const {
  check_size(x);
  if (!(cache.margin_m > 0) || !std::isfinite(cache.margin_m))
    throw InvalidInput("SelfContactCandidateCache",
                       {{"margin_m", num(cache.margin_m), "must be finite and > 0 (m)"}});
  const double reach = params_.thickness_m + params_.dhat_m;
  if (cache.reach_m == reach && updated_at(cache, x)) return;  // both lists hold there
  // Each list is tested with the margin it was built with (its own margin_m).
  const auto covered_by = [&](const SelfContactCandidateCache& list) {
    return list.reach_m == reach && covers(list, x);
  };
  const bool current = covered_by(cache);
  if (current || (!cache.previous.empty() && covered_by(cache.previous.front()))) {
    if (!current) {
      swap_lists(cache, cache.previous.front());
      ++cache.swaps;
    }
    if (!near_covers(cache.near, reach, x))
      refresh_near(cache.near, cache.candidates, F_, E_, x, reach, lanes);
    cache.x_last_m = x;
    return;
  }
  // A rebuild: the current list, if any, becomes the previous one, keeping the margin it
  // was built with (and the rebuild reuses the storage of the one before).
  if (cache.reach_m > 0) {
    if (cache.previous.empty()) cache.previous.emplace_back();
    swap_lists(cache, cache.previous.front());
    cache.previous.front().margin_m = cache.margin_m;
  }
  candidates(x, cache.candidates, cache.margin_m, lanes);
  cache.x_ref_m = x;
  cache.reach_m = reach;
  cache.edges = E_;
  const int n = num_nodes();
  for (int k = 0; k < 3; ++k) {
    std::vector<int>& o = cache.order[k];
    o.resize(n);
    for (int i = 0; i < n; ++i) o[i] = i;
    std::sort(o.begin(), o.end(), [&](int a, int b) { return x[3 * a + k] < x[3 * b + k]; });
    cache.sorted_ref_m[k].resize(n);
    for (int i = 0; i < n; ++i) cache.sorted_ref_m[k][i] = x[3 * o[i] + k];
  }
  ++cache.rebuilds;
  refresh_near(cache.near, cache.candidates, F_, E_, x, reach, lanes);
  cache.x_last_m = x;
}

bool SelfContactBarrier::admissible(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const SelfContactCandidates& c) const {
  check_size(x);
  if (!x.allFinite()) return false;
  return for_each_active(x, c, false, false, false,
                         [](const SelfContactPair&, double, const Vector12d&, const Matrix12d&) {});
}

void SelfContactBarrier::candidates(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    SelfContactCandidates& out, double extra_margin_m,
                                    TaskPair* lanes) const {
  check_size(x);
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw InvalidInput("SelfContactBarrier::candidates",
                         {{"x[" + std::to_string(i) + "]", num(x[i]), "must be finite (m)"}});
  if (!(extra_margin_m >= 0) || !std::isfinite(extra_margin_m))
    throw InvalidInput("SelfContactBarrier::candidates",
                       {{"extra_margin_m", num(extra_margin_m), "must be finite and >= 0 (m)"}});
  out.point_triangle.clear();
  out.edge_edge.clear();
  // Two primitives within distance r of each other have boxes, each inflated by r/2, that
  // overlap (the box gap is at most the Euclidean distance).
  const double r = 0.5 * (params_.thickness_m + params_.dhat_m) + 0.5 * extra_margin_m;
  const int nv = num_nodes(), nf = static_cast<int>(F_.rows()), ne = static_cast<int>(E_.rows());
  std::vector<Aabb> vb(nv), fb(nf), eb(ne);
  for (int i = 0; i < nv; ++i) {
    vb[i].extend(x.segment<3>(3 * i));
    vb[i].inflate(r);
  }
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) fb[f].extend(x.segment<3>(3 * F_(f, k)));
    fb[f].inflate(r);
  }
  for (int e = 0; e < ne; ++e) {
    eb[e].extend(x.segment<3>(3 * E_(e, 0)));
    eb[e].extend(x.segment<3>(3 * E_(e, 1)));
    eb[e].inflate(r);
  }
  overlapping_primitive_pairs(F_, E_, owners_, vb, eb, fb, out.point_triangle, out.edge_edge,
                              lanes);
}

template <class Fn>
bool SelfContactBarrier::for_each_active(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const SelfContactCandidates& c, bool want_grad,
                                         bool want_hess, bool throw_on_bad, Fn&& f,
                                         size_t first, size_t last) const {
  const double dhat = params_.dhat_m, th = params_.thickness_m;
  const double reach = th + dhat, reach2 = reach * reach;
  const auto bad = [&](const SelfContactPair& p) {
    if (!throw_on_bad) return false;
    throw SimulationError(
        std::string("SelfContactBarrier: inadmissible state, ") +
        (p.edge_edge ? "edges (" : "node ") + std::to_string(p.nodes[0]) +
        (p.edge_edge ? "-" + std::to_string(p.nodes[1]) + ") and (" : " and triangle (") +
        std::to_string(p.edge_edge ? p.nodes[2] : p.nodes[1]) + "-" +
        std::to_string(p.edge_edge ? p.nodes[3] : p.nodes[2]) +
        (p.edge_edge ? "" : "-" + std::to_string(p.nodes[3])) + ") have gap " + num(p.gap_m) +
        " m (distance " + num(p.distance_m) + " m, thickness " + num(th) +
        " m; must be > 0); check admissible() before evaluating");
  };
  Vector12d gd2, gB;
  Matrix12d Hd2, HB;
  SelfContactPair p;
  // Barrier of the squared distance B(d2) = b(sqrt(d2) - th) (distance2_barrier.hpp).
  const auto barrier_of_d2 = [&](double d2, double& B, double& B1, double& B2) {
    const Distance2Barrier r = ipc_barrier_of_distance2(d2, th, dhat);
    B = r.value_m2;
    B1 = r.d1;
    B2 = r.d2_1_m2;
  };
  const size_t npt = c.point_triangle.size();
  const size_t pt_end = std::min(last, npt);
  for (size_t q = first; q < pt_end; ++q) {  // none when first >= npt
    const auto& pt = c.point_triangle[q];
    const int v = pt[0], tri = pt[1];
    p.edge_edge = false;
    p.nodes = {v, F_(tri, 0), F_(tri, 1), F_(tri, 2)};
    const Eigen::Vector3d P = x.segment<3>(3 * p.nodes[0]), A = x.segment<3>(3 * p.nodes[1]),
                          B = x.segment<3>(3 * p.nodes[2]), C = x.segment<3>(3 * p.nodes[3]);
    // A pair clearly beyond reach is skipped before the exact distance (distance_bound.hpp).
    if (point_triangle_distance_bound(P, A, B, C, reach) > reach) continue;
    const PointTriangleDistanceType type = point_triangle_distance_type(P, A, B, C);
    const double d2 = point_triangle_distance2(P, A, B, C, type);
    if (!(d2 < reach2)) {
      if (std::isnan(d2)) {
        p.distance_m = p.gap_m = d2;
        if (!bad(p)) return false;
      }
      continue;
    }
    p.type = static_cast<int>(type);
    p.distance_m = std::sqrt(d2);
    p.gap_m = p.distance_m - th;
    if (!(p.gap_m > 0)) {
      if (!bad(p)) return false;
      continue;
    }
    p.weight_kg = mass_[v];
    p.mollifier = 1.0;
    if (want_grad || want_hess)
      point_triangle_distance2(P, A, B, C, type, &gd2, want_hess ? &Hd2 : nullptr);
    double Bv, B1, B2;
    barrier_of_d2(d2, Bv, B1, B2);
    const double s = kappa_ * p.weight_kg;
    if (want_grad) gB = s * B1 * gd2;
    if (want_hess) HB = s * (B2 * gd2 * gd2.transpose() + B1 * Hd2);
    f(p, s * Bv, gB, HB);
  }
  Vector12d gc;
  Matrix12d Hc;
  // Edge-edge pair q has the index npt + q in [first, last).
  const size_t ee_begin = std::max(first, npt) - npt;
  const size_t ee_end = std::min(std::max(last, npt) - npt, c.edge_edge.size());
  for (size_t q = ee_begin; q < ee_end; ++q) {
    const auto& ee = c.edge_edge[q];
    const int ea = ee[0], eb = ee[1];
    p.edge_edge = true;
    p.nodes = {E_(ea, 0), E_(ea, 1), E_(eb, 0), E_(eb, 1)};
    const Eigen::Vector3d A0 = x.segment<3>(3 * p.nodes[0]), A1 = x.segment<3>(3 * p.nodes[1]),
                          B0 = x.segment<3>(3 * p.nodes[2]), B1p = x.segment<3>(3 * p.nodes[3]);
    if (edge_edge_distance_bound(A0, A1, B0, B1p, reach) > reach) continue;  // as above
    const EdgeEdgeDistanceType type = edge_edge_distance_type(A0, A1, B0, B1p);
    const double d2 = edge_edge_distance2(A0, A1, B0, B1p, type);
    if (!(d2 < reach2)) {
      if (std::isnan(d2)) {
        p.distance_m = p.gap_m = d2;
        if (!bad(p)) return false;
      }
      continue;
    }
    p.type = static_cast<int>(type);
    p.distance_m = std::sqrt(d2);
    p.gap_m = p.distance_m - th;
    if (!(p.gap_m > 0)) {
      if (!bad(p)) return false;
      continue;
    }
    p.weight_kg = 0.25 * (mass_[p.nodes[0]] + mass_[p.nodes[1]] + mass_[p.nodes[2]] +
                          mass_[p.nodes[3]]);
    const double la = rest_edge_length_m_[ea], lb = rest_edge_length_m_[eb];
    const double eps = edge_edge_mollifier_threshold(la, lb);
    const double cval = edge_edge_cross_squarednorm(A0, A1, B0, B1p, (want_grad || want_hess)
                                                                         ? &gc : nullptr,
                                                    want_hess ? &Hc : nullptr);
    const EdgeMollifier mo = edge_edge_mollifier(cval, eps);
    const double m = mo.value, m1 = mo.d1, m2 = mo.d2;
    p.mollifier = m;
    if (want_grad || want_hess)
      edge_edge_distance2(A0, A1, B0, B1p, type, &gd2, want_hess ? &Hd2 : nullptr);
    double Bv, B1, B2;
    barrier_of_d2(d2, Bv, B1, B2);
    const double s = kappa_ * p.weight_kg;
    // E = s m(c) B(d2):  grad = s (m B' grad d2 + B m' grad c),
    // Hess = s (m (B'' gd gd^T + B' Hd) + m' B' (gc gd^T + gd gc^T) + B (m'' gc gc^T + m' Hc)).
    if (want_grad || want_hess) {
      const Vector12d gdB = B1 * gd2;
      if (want_grad) gB = s * (m * gdB + (Bv * m1) * gc);
      if (want_hess) {
        HB = s * (m * (B2 * gd2 * gd2.transpose() + B1 * Hd2));
        if (m1 != 0.0 || m2 != 0.0) {
          const Vector12d gm = m1 * gc;
          HB += s * (gm * gdB.transpose() + gdB * gm.transpose() +
                     Bv * (m2 * gc * gc.transpose() + m1 * Hc));
        }
      }
    }
    f(p, s * m * Bv, gB, HB);
  }
  return true;
}

double SelfContactBarrier::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return kInf;
  SelfContactCandidates c;
  candidates(x, c);
  return value(x, c);
}

double SelfContactBarrier::value(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const SelfContactCandidates& c) const {
  check_size(x);
  if (!x.allFinite()) return kInf;
  double E = 0.0;
  const bool ok = for_each_active(x, c, false, false, false,
                                  [&](const SelfContactPair&, double e, const Vector12d&,
                                      const Matrix12d&) { E += e; });
  return ok ? E : kInf;
}

void SelfContactBarrier::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      Eigen::Ref<Eigen::VectorXd> grad) const {
  SelfContactCandidates c;
  candidates(x, c);
  add_gradient(x, c, grad);
}

void SelfContactBarrier::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const SelfContactCandidates& c,
                                      Eigen::Ref<Eigen::VectorXd> grad,
                                      std::vector<SelfContactKinematics>* kinematics) const {
  check_size(x);
  if (kinematics) kinematics->clear();
  SelfContactKinematics k;
  for_each_active(x, c, true, false, true,
                  [&](const SelfContactPair& p, double, const Vector12d& g, const Matrix12d&) {
                    for (int i = 0; i < 4; ++i) grad.segment<3>(3 * p.nodes[i]) += g.segment<3>(3 * i);
                    if (kinematics && pair_kinematics(x, p, k)) kinematics->push_back(k);
                  });
}

void SelfContactBarrier::append_pair_hessian(const SelfContactPair& p, const Matrix12d& H,
                                             bool project_psd, Triplets& hess) {
  const int nodes[4] = {p.nodes[0], p.nodes[1], p.nodes[2], p.nodes[3]};
  append_node_blocks<4>(project_psd ? fabricdrape::project_psd<12>(H) : H, nodes, hess);
}

bool SelfContactBarrier::pair_values(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const SelfContactCandidates& c, size_t first, size_t last,
                                     std::vector<double>& out) const {
  check_size(x);
  return for_each_active(
      x, c, false, false, false,
      [&](const SelfContactPair&, double e, const Vector12d&, const Matrix12d&) {
        out.push_back(e);
      },
      first, last);
}

void SelfContactBarrier::pair_gradients(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        const SelfContactCandidates& c, size_t first,
                                        size_t last,
                                        std::vector<SelfContactPairGradient>& out) const {
  check_size(x);
  for_each_active(
      x, c, true, false, true,
      [&](const SelfContactPair& p, double, const Vector12d& g, const Matrix12d&) {
        out.push_back({p.nodes, g});
      },
      first, last);
}

void SelfContactBarrier::pair_hessians(const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const SelfContactCandidates& c, size_t first,
                                       size_t last, bool project_psd, Triplets& hess) const {
  check_size(x);
  for_each_active(
      x, c, false, true, true,
      [&](const SelfContactPair& p, double, const Vector12d&, const Matrix12d& H0) {
        append_pair_hessian(p, H0, project_psd, hess);
      },
      first, last);
}

void SelfContactBarrier::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                     bool project_psd) const {
  SelfContactCandidates c;
  candidates(x, c);
  add_hessian(x, c, hess, project_psd);
}

void SelfContactBarrier::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const SelfContactCandidates& c, Triplets& hess,
                                     bool project_psd,
                                     std::vector<SelfContactKinematics>* kinematics) const {
  check_size(x);
  if (kinematics) kinematics->clear();
  SelfContactKinematics k;
  for_each_active(
      x, c, false, true, true,
      [&](const SelfContactPair& p, double, const Vector12d&, const Matrix12d& H0) {
        append_pair_hessian(p, H0, project_psd, hess);
        if (kinematics && pair_kinematics(x, p, k)) kinematics->push_back(k);
      });
}

void SelfContactBarrier::active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      std::vector<SelfContactPair>& out) const {
  out.clear();
  SelfContactCandidates c;
  candidates(x, c);
  for_each_active(x, c, false, false, true,
                  [&](const SelfContactPair& p, double, const Vector12d&, const Matrix12d&) {
                    out.push_back(p);
                  });
}


bool SelfContactBarrier::pair_kinematics(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const SelfContactPair& p,
                                         SelfContactKinematics& k) const {
  const double th = params_.thickness_m, dhat = params_.dhat_m;
  k.nodes = p.nodes;
  const auto X = [&](int i) -> Eigen::Vector3d { return x.segment<3>(3 * p.nodes[i]); };
  if (!p.edge_edge) {
    const PointTriangleClosest cl = closest_point_on_triangle(X(0), X(1), X(2), X(3));
    k.alpha = {1.0, -cl.barycentric[0], -cl.barycentric[1], -cl.barycentric[2]};
  } else {
    const auto [s, t] = segment_closest_parameters(X(0), X(1), X(2), X(3));
    k.alpha = {1.0 - s, s, -(1.0 - t), -t};
  }
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) r += k.alpha[i] * X(i);
  const double d = r.norm();
  if (!(d > 0.0)) return false;  // not for an active pair (gap > 0, thickness >= 0)
  k.normal = r / d;
  // The gap from the closest points found here (equal to the pair's distance up to
  // round-off; the segment formula and the typed distance agree).
  k.gap_m = std::clamp(d - th, std::numeric_limits<double>::min(), dhat);
  k.weight_kg = p.weight_kg * p.mollifier;
  k.normal_force_N = kappa_ * k.weight_kg * std::abs(ipc_barrier_d1(p.gap_m, dhat));
  return true;
}

void SelfContactBarrier::kinematics(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const SelfContactCandidates& c,
                                    std::vector<SelfContactKinematics>& out) const {
  check_size(x);
  out.clear();
  for_each_active(x, c, false, false, true,
                  [&](const SelfContactPair& p, double, const Vector12d&, const Matrix12d&) {
                    SelfContactKinematics k;
                    if (pair_kinematics(x, p, k)) out.push_back(k);
                  });
}

bool SelfContactBarrier::admissible(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return false;
  SelfContactCandidates c;
  candidates(x, c);
  return admissible(x, c);
}

double SelfContactBarrier::min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  SelfContactCandidates c;
  candidates(x, c);
  const double th = params_.thickness_m, reach = th + params_.dhat_m;
  double g = kInf;
  for (const auto& pt : c.point_triangle) {
    const int v = pt[0], f = pt[1];
    const double d = std::sqrt(point_triangle_distance2(
        x.segment<3>(3 * v), x.segment<3>(3 * F_(f, 0)), x.segment<3>(3 * F_(f, 1)),
        x.segment<3>(3 * F_(f, 2))));
    if (d < reach) g = std::min(g, d - th);
  }
  for (const auto& ee : c.edge_edge) {
    const double d = std::sqrt(edge_edge_distance2(
        x.segment<3>(3 * E_(ee[0], 0)), x.segment<3>(3 * E_(ee[0], 1)),
        x.segment<3>(3 * E_(ee[1], 0)), x.segment<3>(3 * E_(ee[1], 1))));
    if (d < reach) g = std::min(g, d - th);
  }
  return g;
}

}  // namespace fabricdrape
