#include "fabricdrape/contact/body_vertex_contact.hpp"

#include "fabricdrape/collision/ccd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fabricdrape/collision/primitive_distance.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/small_matrix.hpp"
#include "fabricdrape/contact/distance2_barrier.hpp"

namespace fabricdrape {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x) { return format_number(x); }

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

}  // namespace

BodyVertexContact::BodyVertexContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg,
                                     Points points_W_m, BodyVertexContactParameters params)
    : F_(mesh.triangles()),
      mass_(std::move(node_mass_kg)),
      points_(std::move(points_W_m)),
      params_(params) {
  ViolationList vl("BodyVertexContact");
  if (mass_.size() != mesh.num_nodes())
    vl.add("node_mass_kg", "size " + std::to_string(mass_.size()),
           "must have one mass per node (" + std::to_string(mesh.num_nodes()) + ")");
  // The rest-gap fraction and gravity only derive the default kappa; the defaults are valid.
  check_barrier_inputs(vl, mass_, params_.dhat_m, params_.thickness_m, kDefaultRestGapFraction,
                       kStandardGravity_m_s2, params_.kappa_1_s2);
  int bad = 0;
  for (Eigen::Index i = 0; i < points_.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(points_(i, k)) && bad++ < 10)
        vl.add("points_W_m(" + std::to_string(i) + ", " + std::to_string(k) + ")",
               num(points_(i, k)) + " m", "must be finite (m)");
  if (bad > 10)  // keep the message readable: the first ten, then a count
    vl.add("points_W_m", std::to_string(bad - 10) + " more bad entries",
           "every coordinate must be finite (m)");
  vl.throw_if_any();
  kappa_ = params_.kappa_1_s2 ? *params_.kappa_1_s2
                              : kappa_for_rest_gap(params_.dhat_m, kDefaultRestGapFraction,
                                                   kStandardGravity_m_s2);
  weight_.resize(F_.rows());
  for (Eigen::Index f = 0; f < F_.rows(); ++f)
    weight_[f] = (mass_[F_(f, 0)] + mass_[F_(f, 1)] + mass_[F_(f, 2)]) / 3.0;
  grid_ = std::make_shared<const PointGrid>(points_, params_.thickness_m + params_.dhat_m);
}

BodyVertexContact::BodyVertexContact(const ClothMesh& mesh, Eigen::VectorXd node_mass_kg,
                                     Points points_W_m, std::shared_ptr<const PointGrid> grid_S,
                                     const Pose& pose_WS, BodyVertexContactParameters params)
    : BodyVertexContact(mesh, std::move(node_mass_kg), Points(0, 3), params) {
  if (!grid_S || grid_S->num_points() != points_W_m.rows())
    throw InvalidInput("BodyVertexContact",
                       {{"grid_S", grid_S ? std::to_string(grid_S->num_points()) + " points" : "null",
                         "must hold the " + std::to_string(points_W_m.rows()) +
                             " points of points_W_m, in the body's frame"}});
  ViolationList vl("BodyVertexContact");
  for (const Violation& v : check_pose(pose_WS, "pose_WS")) vl.add(v.field, v.value, v.rule);
  if (!points_W_m.allFinite()) vl.add("points_W_m", "non-finite coordinates", "must be finite (m)");
  vl.throw_if_any();
  points_ = std::move(points_W_m);
  grid_ = std::move(grid_S);
  pose_WG_ = pose_WS;
  grid_is_world_ = false;
}

void BodyVertexContact::check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * mass_.size())
    throw InvalidInput("BodyVertexContact",
                       {{"x", "size " + std::to_string(x.size()),
                         "must have size 3 * #V = " + std::to_string(3 * mass_.size())}});
}

void BodyVertexContact::candidates(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   BodyVertexCandidates& out) const {
  swept_candidates(x, x, out);
}

void BodyVertexContact::swept_candidates(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                         const Eigen::Ref<const Eigen::VectorXd>& x1,
                                         BodyVertexCandidates& out, double extra_m) const {
  check_size(x0);
  check_size(x1);
  for (const auto* x : {&x0, &x1})
    for (Eigen::Index i = 0; i < x->size(); ++i)
      if (!std::isfinite((*x)[i]))
        throw InvalidInput("BodyVertexContact::candidates",
                           {{"x[" + std::to_string(i) + "]", num((*x)[i]), "must be finite (m)"}});
  out.clear();
  if (num_points() == 0) return;
  // Node positions in the grid's frame G (p_G = R^T (p_W - o)); the world itself when G = W.
  const auto in_grid = [&](const Eigen::Ref<const Eigen::VectorXd>& x, int node) -> Eigen::Vector3d {
    const Eigen::Vector3d p = x.segment<3>(3 * node);
    return grid_is_world_ ? p : Eigen::Vector3d(pose_WG_.R_WS.transpose() * (p - pose_WG_.p_WS));
  };
  // A point within distance r of a triangle lies in the triangle's box inflated by r (the
  // box gap is at most the Euclidean distance, in any orthonormal frame); over a straight
  // step, in the hull of its boxes at both ends.
  const double r = params_.thickness_m + params_.dhat_m + extra_m;
  const int nf = static_cast<int>(F_.rows());
  for (int f = 0; f < nf; ++f) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto* x : {&x0, &x1})
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d p = in_grid(*x, F_(f, k));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    lo.array() -= r;
    hi.array() += r;
    grid_->for_each_in_box(lo, hi, [&](int point) { out.push_back({point, f}); });
  }
}

double BodyVertexContact::max_safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                          const Eigen::Ref<const Eigen::VectorXd>& x1,
                                          const Points* start,
                                          std::array<int, 2>* limiting) const {
  if (limiting) *limiting = {-1, -1};
  if (start && start->rows() != points_.rows())
    throw InvalidInput("BodyVertexContact::max_safe_fraction",
                       {{"points_at_start_W_m", std::to_string(start->rows()) + " rows",
                         "must have one row per point (" + std::to_string(points_.rows()) + ")"}});
  // The grid holds the end pose; a moving point is found by boxes grown by the largest
  // point displacement.
  const double grow =
      start && points_.rows() ? (points_ - *start).rowwise().norm().maxCoeff() : 0.0;
  BodyVertexCandidates c;
  swept_candidates(x0, x1, c, grow);
  double t = 1.0;
  Eigen::Matrix<double, 12, 1> y, dy;
  for (const auto& [pt, f] : c) {
    const Eigen::Vector3d p1 = points_.row(pt).transpose();
    const Eigen::Vector3d p0 = start ? Eigen::Vector3d(start->row(pt).transpose()) : p1;
    y.segment<3>(0) = p0;
    dy.segment<3>(0) = p1 - p0;
    for (int k = 0; k < 3; ++k) {
      y.segment<3>(3 + 3 * k) = x0.segment<3>(3 * F_(f, k));
      dy.segment<3>(3 + 3 * k) = x1.segment<3>(3 * F_(f, k)) - x0.segment<3>(3 * F_(f, k));
    }
    const double tp = point_triangle_safe_fraction(y, dy, params_.thickness_m);
    if (tp < t) {
      t = tp;
      if (limiting) *limiting = {pt, f};
    }
  }
  return t;
}

template <class Fn>
bool BodyVertexContact::for_each_active(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        const BodyVertexCandidates& c, bool want_grad,
                                        bool want_hess, bool throw_on_bad, Fn&& f) const {
  const double dhat = params_.dhat_m, th = params_.thickness_m;
  const double reach2 = (th + dhat) * (th + dhat);
  const auto bad = [&](const BodyVertexPair& p) {
    if (!throw_on_bad) return false;
    throw SimulationError(
        "BodyVertexContact: inadmissible state, body point " + std::to_string(p.point) +
        " and cloth triangle " + std::to_string(p.triangle) + " (" +
        std::to_string(F_(p.triangle, 0)) + "-" + std::to_string(F_(p.triangle, 1)) + "-" +
        std::to_string(F_(p.triangle, 2)) + ") have gap " + num(p.gap_m) + " m (distance " +
        num(p.distance_m) + " m, thickness " + num(th) +
        " m; must be > 0); check admissible() before evaluating");
  };
  Vector12d gd2, gB = Vector12d::Zero();
  Matrix12d Hd2, HB = Matrix12d::Zero();
  BodyVertexPair p;
  for (const auto& pt : c) {
    p.point = pt[0];
    p.triangle = pt[1];
    const Eigen::Vector3d P = points_.row(p.point).transpose();
    const Eigen::Vector3d A = x.segment<3>(3 * F_(p.triangle, 0)),
                          B = x.segment<3>(3 * F_(p.triangle, 1)),
                          C = x.segment<3>(3 * F_(p.triangle, 2));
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
    p.weight_kg = weight_[p.triangle];
    const double s = kappa_ * p.weight_kg;
    p.normal_force_N = -s * ipc_barrier_d1(p.gap_m, dhat);
    if (want_grad || want_hess)
      point_triangle_distance2(P, A, B, C, type, &gd2, want_hess ? &Hd2 : nullptr);
    const Distance2Barrier Bd = ipc_barrier_of_distance2(d2, th, dhat);
    if (want_grad) gB = s * Bd.d1 * gd2;
    if (want_hess) HB = s * (Bd.d2_1_m2 * gd2 * gd2.transpose() + Bd.d1 * Hd2);
    f(p, s * Bd.value_m2, gB, HB);
  }
  return true;
}

double BodyVertexContact::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return kInf;
  BodyVertexCandidates c;
  candidates(x, c);
  return value(x, c);
}

double BodyVertexContact::value(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const BodyVertexCandidates& c) const {
  check_size(x);
  if (!x.allFinite()) return kInf;
  double E = 0.0;
  const bool ok = for_each_active(
      x, c, false, false, false,
      [&](const BodyVertexPair&, double e, const Vector12d&, const Matrix12d&) { E += e; });
  return ok ? E : kInf;
}

void BodyVertexContact::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> grad) const {
  BodyVertexCandidates c;
  candidates(x, c);
  add_gradient(x, c, grad);
}

void BodyVertexContact::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const BodyVertexCandidates& c,
                                     Eigen::Ref<Eigen::VectorXd> grad) const {
  check_size(x);
  if (grad.size() != x.size())
    throw InvalidInput("BodyVertexContact::add_gradient",
                       {{"grad", "size " + std::to_string(grad.size()),
                         "must have the size of x (" + std::to_string(x.size()) + ")"}});
  for_each_active(x, c, true, false, true,
                  [&](const BodyVertexPair& p, double, const Vector12d& g, const Matrix12d&) {
                    for (int k = 0; k < 3; ++k)
                      grad.segment<3>(3 * F_(p.triangle, k)) += g.segment<3>(3 + 3 * k);
                  });
}

void BodyVertexContact::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                    bool project_psd) const {
  BodyVertexCandidates c;
  candidates(x, c);
  add_hessian(x, c, hess, project_psd);
}

void BodyVertexContact::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const BodyVertexCandidates& c, Triplets& hess,
                                    bool project_psd) const {
  check_size(x);
  for_each_active(
      x, c, false, true, true,
      [&](const BodyVertexPair& p, double, const Vector12d&, const Matrix12d& H12) {
        // The point is fixed: only the triangle-node block is a Hessian of E(x).
        const Matrix9d H0 = H12.bottomRightCorner<9, 9>();
        const int nodes[3] = {F_(p.triangle, 0), F_(p.triangle, 1), F_(p.triangle, 2)};
        append_node_blocks<3>(project_psd ? fabricdrape::project_psd<9>(H0) : H0, nodes, hess);
      });
}

void BodyVertexContact::active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     std::vector<BodyVertexPair>& out) const {
  BodyVertexCandidates c;
  candidates(x, c);
  active_pairs(x, c, out);
}

void BodyVertexContact::active_pairs(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     const BodyVertexCandidates& c,
                                     std::vector<BodyVertexPair>& out) const {
  check_size(x);
  out.clear();
  for_each_active(x, c, false, false, true,
                  [&](const BodyVertexPair& p, double, const Vector12d&, const Matrix12d&) {
                    out.push_back(p);
                  });
}

bool BodyVertexContact::admissible(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return false;
  BodyVertexCandidates c;
  candidates(x, c);
  return for_each_active(x, c, false, false, false,
                         [](const BodyVertexPair&, double, const Vector12d&, const Matrix12d&) {});
}

double BodyVertexContact::min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  if (!x.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  BodyVertexCandidates c;
  candidates(x, c);
  const double th = params_.thickness_m, reach = th + params_.dhat_m;
  double g = kInf;
  for (const auto& pt : c) {
    const int f = pt[1];
    const double d = std::sqrt(point_triangle_distance2(
        points_.row(pt[0]).transpose(), x.segment<3>(3 * F_(f, 0)), x.segment<3>(3 * F_(f, 1)),
        x.segment<3>(3 * F_(f, 2))));
    if (d < reach) g = std::min(g, d - th);
  }
  return g;
}

BodyVertexContact::Points BodyVertexContact::point_forces_N(
    const Eigen::Ref<const Eigen::VectorXd>& x) const {
  BodyVertexCandidates c;
  candidates(x, c);
  Points F = Points::Zero(points_.rows(), 3);
  for_each_active(x, c, true, false, true,
                  [&](const BodyVertexPair& p, double, const Vector12d& g, const Matrix12d&) {
                    F.row(p.point) -= g.head<3>().transpose();
                  });
  return F;
}

}  // namespace fabricdrape
