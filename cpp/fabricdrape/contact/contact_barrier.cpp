#include "fabricdrape/contact/contact_barrier.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "fabricdrape/common/small_matrix.hpp"

namespace fabricdrape {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x) { return format_number(x); }

}  // namespace

double ipc_barrier(double d, double dhat) {
  if (!(d > 0)) return kInf;
  if (d >= dhat) return 0.0;
  const double e = d - dhat;
  return -e * e * std::log(d / dhat);
}

double ipc_barrier_d1(double d, double dhat) {
  if (!(d > 0)) return -kInf;
  if (d >= dhat) return 0.0;
  const double e = d - dhat;
  return -2.0 * e * std::log(d / dhat) - e * e / d;
}

double ipc_barrier_d2(double d, double dhat) {
  if (!(d > 0)) return kInf;
  if (d >= dhat) return 0.0;
  const double e = d - dhat;
  return -2.0 * std::log(d / dhat) - 4.0 * e / d + e * e / (d * d);
}

double kappa_for_rest_gap(double dhat, double s, double g) {
  // b'(s dhat) = -dhat G(s) with G(s) = 2 (1 - s)(-ln s) + (1 - s)^2 / s (header comment).
  const double G = 2.0 * (1.0 - s) * (-std::log(s)) + (1.0 - s) * (1.0 - s) / s;
  return g / (dhat * G);
}

ContactParameters contact_parameters_for(const Fabric& fabric) {
  ContactParameters p;
  if (fabric.moduli().thickness_m) p.thickness_m = 0.5 * *fabric.moduli().thickness_m;
  return p;
}

void check_barrier_inputs(ViolationList& vl, const Eigen::VectorXd& node_mass_kg, double dhat_m,
                          double thickness_m, double rest_gap_fraction, double gravity_m_s2,
                          const std::optional<double>& kappa_1_s2) {
  int bad = 0;
  for (Eigen::Index i = 0; i < node_mass_kg.size(); ++i)
    if (!(std::isfinite(node_mass_kg[i]) && node_mass_kg[i] > 0) && bad++ < 10)
      vl.require_positive("node_mass_kg[" + std::to_string(i) + "]", node_mass_kg[i], "kg");
  if (bad > 10)  // keep the message readable: the first ten, then a count
    vl.add("node_mass_kg", std::to_string(bad - 10) + " more bad entries",
           "every mass must be a finite number > 0 kg");
  vl.require_positive("params.dhat_m", dhat_m, "m");
  vl.require_non_negative("params.thickness_m", thickness_m, "m");
  vl.require_positive("params.gravity_m_s2", gravity_m_s2, "m/s^2");
  if (!(rest_gap_fraction > 0 && rest_gap_fraction < 1))
    vl.add("params.rest_gap_fraction", num(rest_gap_fraction), "must be in (0, 1)");
  if (kappa_1_s2) vl.require_positive("params.kappa_1_s2", *kappa_1_s2, "1/s^2");
}

ContactBarrier::ContactBarrier(Eigen::VectorXd node_mass_kg,
                               std::vector<PosedObstacle> obstacles, ContactParameters params)
    : mass_(std::move(node_mass_kg)), obstacles_(std::move(obstacles)), params_(params) {
  ViolationList vl("ContactBarrier");
  if (mass_.size() == 0) vl.add("node_mass_kg", "size 0", "must have one mass per node (>= 1)");
  check_barrier_inputs(vl, mass_, params_.dhat_m, params_.thickness_m,
                       params_.rest_gap_fraction, params_.gravity_m_s2, params_.kappa_1_s2);
  vl.throw_if_any();
  kappa_ = params_.kappa_1_s2 ? *params_.kappa_1_s2
                              : kappa_for_rest_gap(params_.dhat_m, params_.rest_gap_fraction,
                                                   params_.gravity_m_s2);
}

ContactBarrier ContactBarrier::with_obstacles(std::vector<PosedObstacle> obstacles) const {
  return ContactBarrier(mass_, std::move(obstacles), params_);
}

void ContactBarrier::check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * mass_.size())
    throw InvalidInput("ContactBarrier",
                       {{"x", "size " + std::to_string(x.size()),
                         "must have size 3 * #V = " + std::to_string(3 * mass_.size())}});
}

void ContactBarrier::throw_inadmissible(int node, int obstacle, double gap) const {
  throw SimulationError("ContactBarrier: inadmissible state, node " + std::to_string(node) +
                        " against obstacle " + std::to_string(obstacle) + " (" +
                        obstacles_[obstacle].shape().kind() + ") has gap " + num(gap) +
                        " m (must be > 0); check admissible() before evaluating");
}

double ContactBarrier::value(const Eigen::Ref<const Eigen::VectorXd>& x, TaskPair* lanes) const {
  check_size(x);
  const double dhat = params_.dhat_m, t = params_.thickness_m;
  double E[2] = {0.0, 0.0};
  run_halves(lanes, num_nodes(), [&](int lo, int hi, int half) {
    double e = 0.0;
    for (int i = lo; i < hi && e != kInf; ++i) {
      const Eigen::Vector3d p = x.segment<3>(3 * i);
      for (const PosedObstacle& ob : obstacles_) {
        const double d = ob.distance_m(p) - t;
        if (!(d > 0)) {  // also catches NaN
          e = kInf;
          break;
        }
        if (d < dhat) e += mass_[i] * kappa_ * ipc_barrier(d, dhat);
      }
    }
    E[half] = e;
  });
  return E[0] + E[1];
}

void ContactBarrier::contacts(const Eigen::Ref<const Eigen::VectorXd>& x,
                              std::vector<NodeContact>& out, TaskPair* lanes) const {
  check_size(x);
  out.clear();
  const double dhat = params_.dhat_m, t = params_.thickness_m;
  std::vector<NodeContact> second;
  run_halves(lanes, num_nodes(), [&](int lo, int hi, int half) {
    std::vector<NodeContact>& dst = half == 0 ? out : second;
    for (int i = lo; i < hi; ++i) {
      const Eigen::Vector3d p = x.segment<3>(3 * i);
      for (int k = 0; k < static_cast<int>(obstacles_.size()); ++k) {
        const PosedObstacle& ob = obstacles_[k];
        const double d0 = ob.distance_m(p) - t;
        if (!(d0 > 0)) throw_inadmissible(i, k, d0);
        if (d0 >= dhat) continue;
        const SdfSample s = ob.evaluate_world(p);
        NodeContact c;
        c.node = i;
        c.obstacle = k;
        c.gap_m = s.phi_m - t;
        c.normal_force_N = -mass_[i] * kappa_ * ipc_barrier_d1(c.gap_m, dhat);
        c.dN_dgap_N_m = -mass_[i] * kappa_ * ipc_barrier_d2(c.gap_m, dhat);
        c.normal = s.normal;
        c.sdf_hessian_1_m = s.hessian_1_m;
        dst.push_back(c);
      }
    }
  });
  out.insert(out.end(), second.begin(), second.end());
}

void ContactBarrier::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  Eigen::Ref<Eigen::VectorXd> grad) const {
  std::vector<NodeContact> cs;
  contacts(x, cs);
  add_gradient(cs, grad);
}

void ContactBarrier::add_gradient(const std::vector<NodeContact>& cs,
                                  Eigen::Ref<Eigen::VectorXd> grad) const {
  // dE/dx_i = m kappa b'(d) grad phi = -N n.
  for (const NodeContact& c : cs) grad.segment<3>(3 * c.node) -= c.normal_force_N * c.normal;
}

void ContactBarrier::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                 bool project_psd) const {
  std::vector<NodeContact> cs;
  contacts(x, cs);
  add_hessian(cs, hess, project_psd);
}

void ContactBarrier::add_hessian(const std::vector<NodeContact>& cs, Triplets& hess,
                                 bool project_psd) const {
  for (const NodeContact& c : cs) {
    // d/dx (-N n) = -dN/dd n n^T - N Hess phi  (dN/dd = -m kappa b'', N = -m kappa b').
    Eigen::Matrix3d H = -c.dN_dgap_N_m * c.normal * c.normal.transpose() -
                        c.normal_force_N * c.sdf_hessian_1_m;
    if (project_psd) H = fabricdrape::project_psd<3>(H);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) hess.emplace_back(3 * c.node + a, 3 * c.node + b, H(a, b));
  }
}

Eigen::VectorXd ContactBarrier::normal_force_N(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  std::vector<NodeContact> cs;
  contacts(x, cs);
  Eigen::VectorXd N = Eigen::VectorXd::Zero(num_nodes());
  for (const NodeContact& c : cs) N[c.node] += c.normal_force_N;
  return N;
}

double ContactBarrier::min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  double g = kInf;
  for (int i = 0; i < num_nodes(); ++i)
    for (const PosedObstacle& ob : obstacles_) {
      const double d = ob.distance_m(x.segment<3>(3 * i)) - params_.thickness_m;
      if (std::isnan(d)) return std::numeric_limits<double>::quiet_NaN();
      g = std::min(g, d);
    }
  return g;
}

double ContactBarrier::max_penetration_m(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_size(x);
  double pen = 0.0;
  for (int i = 0; i < num_nodes(); ++i)
    for (const PosedObstacle& ob : obstacles_) {
      const double phi = ob.distance_m(x.segment<3>(3 * i));
      if (std::isnan(phi)) return std::numeric_limits<double>::quiet_NaN();
      pen = std::max(pen, -phi);
    }
  return pen;
}

bool ContactBarrier::admissible(const Eigen::Ref<const Eigen::VectorXd>& x, TaskPair* lanes) const {
  check_size(x);
  if (!x.allFinite()) return false;
  bool ok[2] = {true, true};
  run_halves(lanes, num_nodes(), [&](int lo, int hi, int half) {
    for (int i = lo; i < hi && ok[half]; ++i)
      for (const PosedObstacle& ob : obstacles_)
        if (!(ob.distance_m(x.segment<3>(3 * i)) - params_.thickness_m > 0)) ok[half] = false;
  });
  return ok[0] && ok[1];
}

}  // namespace fabricdrape
