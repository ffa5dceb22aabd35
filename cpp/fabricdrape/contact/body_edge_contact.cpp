#include "fabricdrape/contact/body_edge_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fabricdrape/collision/ccd.hpp"
#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/small_matrix.hpp"
#include "fabricdrape/contact/distance2_barrier.hpp"
#include "fabricdrape/contact/edge_mollifier.hpp"

namespace fabricdrape {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x) { return format_number(x); }

using Matrix6d = Eigen::Matrix<double, 6, 6>;

}  // namespace

BodyEdgeContact::BodyEdgeContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg,
                                 Points points_W_m, Eigen::MatrixX2i body_edges,
                                 BodyVertexContactParameters params)
    : E_(mesh.edges()),
      rest_length_m_(mesh.rest_edge_lengths_m()),
      mass_(std::move(node_mass_kg)),
      points_(std::move(points_W_m)),
      body_edges_(std::move(body_edges)),
      params_(params) {
  ViolationList vl("BodyEdgeContact");
  if (mass_.size() != mesh.num_nodes())
    vl.add("node_mass_kg", "size " + std::to_string(mass_.size()),
           "must have one mass per node (" + std::to_string(mesh.num_nodes()) + ")");
  check_barrier_inputs(vl, mass_, params_.dhat_m, params_.thickness_m, kDefaultRestGapFraction,
                       kStandardGravity_m_s2, params_.kappa_1_s2);
  int bad = 0;
  for (Eigen::Index i = 0; i < points_.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(points_(i, k)) && bad++ < 10)
        vl.add("points_W_m(" + std::to_string(i) + ", " + std::to_string(k) + ")",
               num(points_(i, k)) + " m", "must be finite (m)");
  if (bad > 10)
    vl.add("points_W_m", std::to_string(bad - 10) + " more bad entries",
           "every coordinate must be finite (m)");
  int bad_edges = 0;
  for (Eigen::Index i = 0; i < body_edges_.rows(); ++i)
    for (int k = 0; k < 2; ++k)
      if ((body_edges_(i, k) < 0 || body_edges_(i, k) >= points_.rows()) && bad_edges++ < 10)
        vl.add("body_edges(" + std::to_string(i) + ", " + std::to_string(k) + ")",
               std::to_string(body_edges_(i, k)),
               "must index a row of points_W_m (0 .. " + std::to_string(points_.rows() - 1) + ")");
  vl.throw_if_any();
  kappa_ = params_.kappa_1_s2 ? *params_.kappa_1_s2
                              : kappa_for_rest_gap(params_.dhat_m, kDefaultRestGapFraction,
                                                   kStandardGravity_m_s2);
  grid_ = std::make_shared<const SegmentGrid>(points_, body_edges_, params_.thickness_m + params_.dhat_m);
}

BodyEdgeContact::BodyEdgeContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg,
                                 Points points_W_m, Eigen::MatrixX2i body_edges,
                                 std::shared_ptr<const SegmentGrid> grid_S, const Pose& pose_WS,
                                 BodyVertexContactParameters params)
    : BodyEdgeContact(mesh, std::move(node_mass_kg), Points(0, 3), Eigen::MatrixX2i(0, 2), params) {
  ViolationList vl("BodyEdgeContact");
  if (!grid_S || grid_S->num_segments() != body_edges.rows())
    vl.add("grid_S", grid_S ? std::to_string(grid_S->num_segments()) + " segments" : "null",
           "must hold the " + std::to_string(body_edges.rows()) +
               " body edges, in the body's frame");
  for (const Violation& v : check_pose(pose_WS, "pose_WS")) vl.add(v.field, v.value, v.rule);
  if (!points_W_m.allFinite()) vl.add("points_W_m", "non-finite coordinates", "must be finite (m)");
  if (body_edges.size() && (body_edges.minCoeff() < 0 || body_edges.maxCoeff() >= points_W_m.rows()))
    vl.add("body_edges", "indices out of range",
           "must index rows of points_W_m (0 .. " + std::to_string(points_W_m.rows() - 1) + ")");
  vl.throw_if_any();
  points_ = std::move(points_W_m);
  body_edges_ = std::move(body_edges);
  grid_ = std::move(grid_S);
  pose_WG_ = pose_WS;
  grid_is_world_ = false;
}

void BodyEdgeContact::check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * mass_.size())
    throw InvalidInput("BodyEdgeContact",
                       {{"x", "size " + std::to_string(x.size()),
                         "must have size 3 * #V = " + std::to_string(3 * mass_.size())}});
}

void BodyEdgeContact::candidates(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 BodyEdgeCandidates& out) const {
  swept_candidates(x, x, out);
}

void BodyEdgeContact::swept_candidates(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                       const Eigen::Ref<const Eigen::VectorXd>& x1,
                                       BodyEdgeCandidates& out, double extra_m) const {
  check_size(x0);
  check_size(x1);
  for (const auto* x : {&x0, &x1})
    for (Eigen::Index i = 0; i < x->size(); ++i)
      if (!std::isfinite((*x)[i]))
        throw InvalidInput("BodyEdgeContact::candidates",
                           {{"x[" + std::to_string(i) + "]", num((*x)[i]), "must be finite (m)"}});
  out.clear();
  if (grid_->num_segments() == 0) return;
  const auto in_grid = [&](const Eigen::Ref<const Eigen::VectorXd>& x, int node) -> Eigen::Vector3d {
    const Eigen::Vector3d p = x.segment<3>(3 * node);
    return grid_is_world_ ? p : Eigen::Vector3d(pose_WG_.R_WS.transpose() * (p - pose_WG_.p_WS));
  };
  // Two segments within distance r have boxes within r of each other along every axis of
  // any orthonormal frame.
  const double r = params_.thickness_m + params_.dhat_m + extra_m;
  std::vector<int> seen(static_cast<size_t>(body_edges_.rows()), -1);
  const int ne = static_cast<int>(E_.rows());
  for (int e = 0; e < ne; ++e) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
    for (const auto* x : {&x0, &x1})
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d p = in_grid(*x, E_(e, k));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    lo.array() -= r;
    hi.array() += r;
    grid_->for_each_in_box(lo, hi, seen, e, [&](int q) { out.push_back({q, e}); });
  }
}

double BodyEdgeContact::max_safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                          const Eigen::Ref<const Eigen::VectorXd>& x1,
                                          const Points* start,
                                          std::array<int, 2>* limiting) const {
  if (limiting) *limiting = {-1, -1};
  if (start && start->rows() != points_.rows())
    throw InvalidInput("BodyEdgeContact::max_safe_fraction",
                       {{"points_at_start_W_m", std::to_string(start->rows()) + " rows",
                         "must have one row per point (" + std::to_string(points_.rows()) + ")"}});
  // The grid holds the end pose; a moving point is found by boxes grown by the largest
  // point displacement.
  const double grow =
      start && points_.rows() ? (points_ - *start).rowwise().norm().maxCoeff() : 0.0;
  BodyEdgeCandidates c;
  swept_candidates(x0, x1, c, grow);
  double t = 1.0;
  Eigen::Matrix<double, 12, 1> y, dy;
  for (const auto& [q, e] : c) {
    for (int k = 0; k < 2; ++k) {
      const int node = E_(e, k), pt = body_edges_(q, k);
      y.segment<3>(3 * k) = x0.segment<3>(3 * node);
      dy.segment<3>(3 * k) = x1.segment<3>(3 * node) - x0.segment<3>(3 * node);
      const Eigen::Vector3d p1 = points_.row(pt).transpose();
      const Eigen::Vector3d p0 = start ? Eigen::Vector3d(start->row(pt).transpose()) : p1;
      y.segment<3>(6 + 3 * k) = p0;
      dy.segment<3>(6 + 3 * k) = p1 - p0;
    }
    const double tp = edge_edge_safe_fraction(y, dy, params_.thickness_m);
    if (tp < t) {
      t = tp;
      if (limiting) *limiting = {q, e};
    }
  }
  return t;
}

template <class Fn>
bool BodyEdgeContact::for_each_active(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const BodyEdgeCandidates& c, bool want_grad,
                                      bool want_hess, bool throw_on_bad, Fn&& f) const {
  const double dhat = params_.dhat_m, th = params_.thickness_m;
  const double reach2 = (th + dhat) * (th + dhat);
  const auto bad = [&](const BodyEdgePair& p) {
    if (!throw_on_bad) return false;
    throw SimulationError(
        "BodyEdgeContact: inadmissible state, body edge " + std::to_string(p.body_edge) + " (" +
        std::to_string(body_edges_(p.body_edge, 0)) + "-" +
        std::to_string(body_edges_(p.body_edge, 1)) + ") and cloth edge " +
        std::to_string(p.cloth_edge) + " (" + std::to_string(E_(p.cloth_edge, 0)) + "-" +
        std::to_string(E_(p.cloth_edge, 1)) + ") have gap " + num(p.gap_m) + " m (distance " +
        num(p.distance_m) + " m, thickness " + num(th) +
        " m; must be > 0); check admissible() before evaluating");
  };
  Vector12d gd2 = Vector12d::Zero(), gc = Vector12d::Zero(), gB = Vector12d::Zero();
  Matrix12d Hd2 = Matrix12d::Zero(), Hc = Matrix12d::Zero(), HB = Matrix12d::Zero();
  BodyEdgePair p;
  for (const auto& qe : c) {
    p.body_edge = qe[0];
    p.cloth_edge = qe[1];
    const Eigen::Vector3d A0 = x.segment<3>(3 * E_(p.cloth_edge, 0)),
                          A1 = x.segment<3>(3 * E_(p.cloth_edge, 1));
    const Eigen::Vector3d B0 = points_.row(body_edges_(p.body_edge, 0)).transpose(),
                          B1 = points_.row(body_edges_(p.body_edge, 1)).transpose();
    const double lb = (B1 - B0).norm();
    if (!(lb > 0)) continue;  // a point: BodyVertexContact's pair
    const EdgeEdgeDistanceType type = edge_edge_distance_type(A0, A1, B0, B1);
    const double d2 = edge_edge_distance2(A0, A1, B0, B1, type);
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
    p.weight_kg = 0.5 * (mass_[E_(p.cloth_edge, 0)] + mass_[E_(p.cloth_edge, 1)]);
    const bool derivs = want_grad || want_hess;
    const double cval = edge_edge_cross_squarednorm(A0, A1, B0, B1, derivs ? &gc : nullptr,
                                                    want_hess ? &Hc : nullptr);
    const EdgeMollifier mo =
        edge_edge_mollifier(cval, edge_edge_mollifier_threshold(rest_length_m_[p.cloth_edge], lb));
    p.mollifier = mo.value;
    const double s = kappa_ * p.weight_kg;
    p.normal_force_N = -s * mo.value * ipc_barrier_d1(p.gap_m, dhat);
    const Distance2Barrier Bd = ipc_barrier_of_distance2(d2, th, dhat);
    if (derivs) edge_edge_distance2(A0, A1, B0, B1, type, &gd2, want_hess ? &Hd2 : nullptr);
    // E = s m(c) B(d2): grad = s (m B' gd + B m' gc), Hess = s (m (B'' gd gd^T + B' Hd)
    // + m' B' (gc gd^T + gd gc^T) + B (m'' gc gc^T + m' Hc)), as in self_contact.cpp.
    if (want_grad) gB = s * (mo.value * Bd.d1 * gd2 + (Bd.value_m2 * mo.d1) * gc);
    if (want_hess) {
      HB = s * mo.value * (Bd.d2_1_m2 * gd2 * gd2.transpose() + Bd.d1 * Hd2);
      if (mo.d1 != 0.0 || mo.d2 != 0.0) {
        const Vector12d gm = mo.d1 * gc, gdB = Bd.d1 * gd2;
        HB += s * (gm * gdB.transpose() + gdB * gm.transpose() +
                   Bd.value_m2 * (mo.d2 * gc * gc.transpose() + mo.d1 * Hc));
      }
    }
    f(p, s * mo.value * Bd.value_m2, gB, HB);
  }
  return true;
}

double BodyEdgeContact::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return kInf;
  BodyEdgeCandidates c;
  candidates(x, c);
  return value(x, c);
}

double BodyEdgeContact::value(const Eigen::Ref<const Eigen::VectorXd>& x,
                              const BodyEdgeCandidates& c) const {
  check_size(x);
  if (!x.allFinite()) return kInf;
  double E = 0.0;
  const bool ok = for_each_active(
      x, c, false, false, false,
      [&](const BodyEdgePair&, double e, const Vector12d&, const Matrix12d&) { E += e; });
  return ok ? E : kInf;
}

void BodyEdgeContact::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   Eigen::Ref<Eigen::VectorXd> grad) const {
  BodyEdgeCandidates c;
  candidates(x, c);
  add_gradient(x, c, grad);
}

void BodyEdgeContact::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const BodyEdgeCandidates& c,
                                   Eigen::Ref<Eigen::VectorXd> grad) const {
  check_size(x);
  if (grad.size() != x.size())
    throw InvalidInput("BodyEdgeContact::add_gradient",
                       {{"grad", "size " + std::to_string(grad.size()),
                         "must have the size of x (" + std::to_string(x.size()) + ")"}});
  for_each_active(x, c, true, false, true,
                  [&](const BodyEdgePair& p, double, const Vector12d& g, const Matrix12d&) {
                    for (int k = 0; k < 2; ++k)
                      grad.segment<3>(3 * E_(p.cloth_edge, k)) += g.segment<3>(3 * k);
                  });
}

void BodyEdgeContact::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                  bool project_psd) const {
  BodyEdgeCandidates c;
  candidates(x, c);
  add_hessian(x, c, hess, project_psd);
}

void BodyEdgeContact::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const BodyEdgeCandidates& c, Triplets& hess,
                                  bool project_psd) const {
  check_size(x);
  for_each_active(x, c, false, true, true,
                  [&](const BodyEdgePair& p, double, const Vector12d&, const Matrix12d& H12) {
                    // The body edge is fixed: only the cloth edge's block is a Hessian of E(x).
                    const Matrix6d H0 = H12.topLeftCorner<6, 6>();
                    const int nodes[2] = {E_(p.cloth_edge, 0), E_(p.cloth_edge, 1)};
                    append_node_blocks<2>(project_psd ? fabricdrape::project_psd<6>(H0) : H0,
                                          nodes, hess);
                  });
}

void BodyEdgeContact::active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   std::vector<BodyEdgePair>& out) const {
  BodyEdgeCandidates c;
  candidates(x, c);
  active_pairs(x, c, out);
}

void BodyEdgeContact::active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const BodyEdgeCandidates& c,
                                   std::vector<BodyEdgePair>& out) const {
  check_size(x);
  out.clear();
  for_each_active(x, c, false, false, true,
                  [&](const BodyEdgePair& p, double, const Vector12d&, const Matrix12d&) {
                    out.push_back(p);
                  });
}

bool BodyEdgeContact::admissible(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return false;
  BodyEdgeCandidates c;
  candidates(x, c);
  return for_each_active(x, c, false, false, false,
                         [](const BodyEdgePair&, double, const Vector12d&, const Matrix12d&) {});
}

double BodyEdgeContact::min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  BodyEdgeCandidates c;
  candidates(x, c);
  const double th = params_.thickness_m, reach = th + params_.dhat_m;
  double g = kInf;
  for (const auto& [q, e] : c) {
    const double d = std::sqrt(edge_edge_distance2(
        x.segment<3>(3 * E_(e, 0)), x.segment<3>(3 * E_(e, 1)),
        points_.row(body_edges_(q, 0)).transpose(), points_.row(body_edges_(q, 1)).transpose()));
    if (d < reach) g = std::min(g, d - th);
  }
  return g;
}

BodyEdgeContact::Points BodyEdgeContact::point_forces_N(
    const Eigen::Ref<const Eigen::VectorXd>& x) const {
  BodyEdgeCandidates c;
  candidates(x, c);
  Points F = Points::Zero(points_.rows(), 3);
  for_each_active(x, c, true, false, true,
                  [&](const BodyEdgePair& p, double, const Vector12d& g, const Matrix12d&) {
                    for (int k = 0; k < 2; ++k)
                      F.row(body_edges_(p.body_edge, k)) -= g.segment<3>(6 + 3 * k).transpose();
                  });
  return F;
}

}  // namespace fabricdrape
