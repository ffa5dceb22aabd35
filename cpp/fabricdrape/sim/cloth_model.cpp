#include "fabricdrape/sim/cloth_model.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <variant>

#include "fabricdrape/collision/ccd.hpp"
#include "fabricdrape/contact/contact_points.hpp"
#include "fabricdrape/contact/self_contact_work.hpp"
#include "fabricdrape/energy/bending_shared.hpp"
#include "fabricdrape/collision/obstacle_ccd.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/small_matrix.hpp"

namespace fabricdrape {
namespace {

// Smallest altitude of the rest triangles, m (2 area / longest edge), and its triangle.
// In a flat rest sheet a node lies this far from the triangle across its opposite edge,
// the closest non-adjacent pair there is.
std::pair<double, int> min_rest_altitude_m(const ClothMesh& mesh) {
  const auto& R = mesh.rest_material_m();
  double best = std::numeric_limits<double>::infinity();
  int at = -1;
  for (int f = 0; f < mesh.num_triangles(); ++f) {
    const Eigen::Vector2d a(R(f, 0), R(f, 1)), b(R(f, 2), R(f, 3)), c(R(f, 4), R(f, 5));
    const Eigen::Vector2d e1 = b - a, e2 = c - a;
    const double area2 = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
    const double longest = std::max({e1.norm(), e2.norm(), (c - b).norm()});
    const double h = longest > 0 ? area2 / longest : 0.0;
    if (h < best) best = h, at = f;
  }
  return {best, at};
}

// Barrier stiffness kappa, 1/s^2: the larger of the rest-gap value (a node resting at
// s* dhat under its weight, shared among `pairs_per_node` active pairs) and the value that
// stops a node arriving at `impact_speed_m_s` within 0.1 dhat, v^2 / (2 b(0.1 dhat)).
double barrier_kappa_1_s2(double dhat_m, double rest_gap_fraction, double gravity_m_s2,
                          double pairs_per_node, double impact_speed_m_s) {
  const double rest = kappa_for_rest_gap(dhat_m, rest_gap_fraction, gravity_m_s2) / pairs_per_node;
  const double impact =
      impact_speed_m_s * impact_speed_m_s / (2.0 * ipc_barrier(0.1 * dhat_m, dhat_m));
  return std::max(rest, impact);
}

// The obstacle's material velocity at each of `pts` (P x 3, world, m), m/s.
Eigen::Matrix<double, Eigen::Dynamic, 3> point_velocities(
    const PosedObstacle& obstacle, const Eigen::Matrix<double, Eigen::Dynamic, 3>& pts) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> vel(pts.rows(), 3);
  for (Eigen::Index j = 0; j < pts.rows(); ++j)
    vel.row(j) = obstacle.velocity_at(pts.row(j).transpose()).transpose();
  return vel;
}

}  // namespace

ClothModel::ClothModel(ClothMesh mesh, std::vector<Fabric> fabric_per_panel,
                       ClothModelOptions options)
    : mesh_(std::move(mesh)), fabrics_(std::move(fabric_per_panel)), options_(options) {
  ViolationList v("cloth model");
  if (fabrics_.size() != mesh_.panels().size())
    v.add("fabric_per_panel", std::to_string(fabrics_.size()) + " fabrics",
          "must have one fabric per panel (" + std::to_string(mesh_.panels().size()) + ")");
  if (!options_.gravity_m_s2.allFinite())
    v.add("gravity_m_s2", "non-finite", "must be a finite 3-vector");
  v.require_non_negative("damping.alpha_1_s", options_.damping.alpha_1_s, "1/s");
  v.require_non_negative("damping.membrane_beta_s", options_.damping.membrane_beta_s, "s");
  v.require_non_negative("damping.air_drag.air_density_kg_m3",
                         options_.damping.air_drag.air_density_kg_m3, "kg/m^3");
  v.require_non_negative("damping.air_drag.drag_coefficient",
                         options_.damping.air_drag.drag_coefficient, "");
  v.throw_if_any();

  std::vector<double> rho;
  std::vector<Eigen::Matrix3d> CG, CB;
  for (const Fabric& f : fabrics_) {
    rho.push_back(f.moduli().rho);
    CG.push_back(f.C_membrane());
    CB.push_back(f.C_bending());
  }
  masses_ = mesh_.lumped_masses_kg(rho);
  masses3_.resize(3 * masses_.size());
  for (Eigen::Index i = 0; i < masses_.size(); ++i) masses3_.segment<3>(3 * i).setConstant(masses_(i));
  v.require_non_negative("contact_impact_speed_m_s", options_.contact_impact_speed_m_s, "m/s");
  v.require_non_negative("contact_damping_1_s", options_.contact_damping_1_s, "1/s");
  v.require_non_negative("friction_secant_speed_m_s", options_.friction_secant_speed_m_s, "m/s");
  v.throw_if_any();
  contact_ = options_.contact ? *options_.contact : contact_parameters_for(fabrics_.front());
  if (!contact_.kappa_1_s2) {
    contact_.kappa_1_s2 = barrier_kappa_1_s2(contact_.dhat_m, contact_.rest_gap_fraction,
                                             contact_.gravity_m_s2, 1.0,
                                             options_.contact_impact_speed_m_s);
  }
  if (options_.friction) {
    friction_ = *options_.friction;
  } else {
    friction_ = friction_parameters_for(fabrics_.front());
    friction_.eps_v_m_s = options_.friction_eps_v_m_s;
  }
  // Sharp edges of analytic obstacles are sampled at a quarter of the smallest rest altitude
  // (contact_points.hpp).
  contact_point_spacing_m_ = 0.25 * min_rest_altitude_m(mesh_).first;
  membrane_ = std::make_unique<MembraneEnergy>(mesh_, CG);
  bending_ = std::make_unique<BendingEnergy>(mesh_, CB);
  gravity_ = std::make_unique<GravityEnergy>(masses_, options_.gravity_m_s2);
  air_drag_ = std::make_unique<AirDrag>(mesh_, options_.damping.air_drag);
  // Validate the contact and friction parameters once, with no obstacle.
  CoulombFriction(ContactBarrier(masses_, {}, contact_), friction_);
  if (options_.self_collision) {
    SelfContactParameters sp;
    if (options_.self_contact) {
      sp = *options_.self_contact;
    } else {
      sp.dhat_m = contact_.dhat_m;
      sp.thickness_m = 2.0 * contact_.thickness_m;
      sp.gravity_m_s2 = contact_.gravity_m_s2;
      // Stiffness as for obstacles: at least what stops a node arriving at the impact speed
      // within 0.1 dhat. The rest-gap value alone (self_contact.hpp, 913 1/s^2) is 1000x
      // softer and stopped a fold arriving at 0.5 m/s only at a gap of ~e^-140 dhat: a 25 x 25
      // Example 1 then took 815 steps for 0.3 s, 545 of them refused (measured).
      sp.kappa_1_s2 = barrier_kappa_1_s2(sp.dhat_m, sp.rest_gap_fraction, sp.gravity_m_s2,
                                         kSelfContactReferencePairWeight,
                                         options_.contact_impact_speed_m_s);
    }
    self_contact_ = std::make_unique<SelfContactBarrier>(mesh_, masses_, sp);
    FrictionParameters sf = friction_;
    if (options_.self_friction_mu) sf.mu = *options_.self_friction_mu;
    self_damping_ = std::make_unique<SelfContactDamping>(sp.dhat_m, options_.self_contact_damping_1_s, sf);
    // A flat rest sheet must not feel itself (self_contact.hpp, "Limits").
    const auto [h, f] = min_rest_altitude_m(mesh_);
    const double reach = sp.thickness_m + sp.dhat_m;
    if (!(h > reach))
      throw InvalidInput(
          "cloth model",
          {{"mesh triangle " + std::to_string(f), "rest altitude " + format_number(h, 4) + " m",
            "with self_collision every rest triangle must be taller than the self-contact "
            "thickness + dhat = " + format_number(reach, 4) +
                " m (else a flat cloth already feels itself): use a coarser mesh or "
                "self_collision = false"}});
  }
}

ContactBarrier ClothModel::barrier(std::vector<PosedObstacle> obstacles) const {
  return ContactBarrier(masses_, std::move(obstacles), contact_);
}

bool ClothModel::admissible(const Eigen::Ref<const Eigen::VectorXd>& x,
                            const std::vector<PosedObstacle>& obstacles,
                            const SelfContactCandidates* sc, TaskPair* lanes) const {
  if (!obstacles_admissible(x, obstacles, lanes)) return false;
  if (!self_contact_) return true;
  return sc ? self_contact_->admissible(x, *sc) : self_contact_->admissible(x);
}

bool ClothModel::obstacles_admissible(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const std::vector<PosedObstacle>& obstacles,
                                      TaskPair* lanes) const {
  if (!x.allFinite()) return false;
  if (!barrier(obstacles).admissible(x, lanes)) return false;
  for (const BodyVertexBarrier& bv : body_vertex_barriers(obstacles))
    if (!bv.barrier.admissible(x) || !bv.edges.admissible(x)) return false;
  return true;
}

bool ClothModel::path_admissible(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                 const Eigen::Ref<const Eigen::VectorXd>& x1,
                                 const std::vector<PosedObstacle>& at_start,
                                 const std::vector<PosedObstacle>& at_end,
                                 const SelfContactCandidateCache* cache, TaskPair* lanes) const {
  if (!at_end.empty() &&
      first_unsafe_obstacle_path(x0, x1, at_start, at_end, contact_.thickness_m, {}, lanes) >= 0)
    return false;
  // Body vertices against cloth triangles: a vertex may pass through a triangle within one
  // step (the barrier only sees the end state).
  for (const BodyVertexBarrier& bv : body_vertex_barriers(at_end)) {
    const size_t o = static_cast<size_t>(bv.obstacle);
    const PosedObstacle& s0 = o < at_start.size() ? at_start[o] : at_end[o];
    const BodyVertexContact::Points start = to_world(
        contact_points_S(at_end[o].shape().geometry(), contact_point_spacing_m_), s0.pose());
    try {
      if (bv.barrier.max_safe_fraction(x0, x1, &start) < 1.0 ||
          bv.edges.max_safe_fraction(x0, x1, &start) < 1.0)
        return false;
    } catch (const SimulationError&) {
      return false;  // x0 itself has a vertex (edge) within the thickness of a triangle (edge)
    }
  }
  return self_safe_fraction(x0, x1, cache, nullptr, lanes) >= 1.0;
}

double ClothModel::self_safe_fraction(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                      const Eigen::Ref<const Eigen::VectorXd>& x1,
                                      const SelfContactCandidateCache* cache,
                                      CcdPair* limiting, TaskPair* lanes) const {
  if (!self_contact_) return 1.0;
  // Verlet candidates valid along the segment (covers_path(), self_contact.hpp) hold every
  // pair within thickness + dhat there: the CCD needs no broad phase. The
  // swept-box broad phase was measured at ~40 % of a 25 x 25 self-collision run.
  // Of those, the near ones (near_candidates.hpp) hold every pair within reach along the
  // segment while its nodes stay close enough to where they were refreshed; a pair beyond
  // reach all along cannot come within the thickness.
  if (cache && covers_path(*cache, x0, x1)) {
    const SelfContactCandidates& c = near_covers_path(cache->near, cache->reach_m, x0, x1)
                                         ? cache->near.pairs
                                         : cache->candidates;
    return max_safe_fraction(mesh_, x0, x1, self_contact_->thickness_m(), c.point_triangle,
                             c.edge_edge, {}, limiting, lanes);
  }
  return max_safe_fraction(mesh_, x0, x1, self_contact_->thickness_m(), {}, limiting, lanes);
}

std::string ClothModel::path_refusal(const Eigen::Ref<const Eigen::VectorXd>& x0,
                                     const Eigen::Ref<const Eigen::VectorXd>& x1,
                                     const std::vector<PosedObstacle>& at_start,
                                     const std::vector<PosedObstacle>& at_end,
                                     const SelfContactCandidateCache* cache) const {
  const auto num = [](double t) { return format_number(t, 3); };
  const auto nodes = [&](std::initializer_list<int> n) {
    std::string s;
    for (int i : n) s += (s.empty() ? "" : "-") + std::to_string(i);
    return s;
  };
  try {
    for (size_t k = 0; k < at_end.size(); ++k) {
      const PosedObstacle& s0 = k < at_start.size() ? at_start[k] : at_end[k];
      const int i = first_unsafe_obstacle_path(x0, x1, {s0}, {at_end[k]}, contact_.thickness_m);
      if (i >= 0)
        return "the path of node " + std::to_string(i) + " enters obstacle " + std::to_string(k) +
               " (" + at_end[k].shape().kind() + ")";
    }
    for (const BodyVertexBarrier& bv : body_vertex_barriers(at_end)) {
      const size_t o = static_cast<size_t>(bv.obstacle);
      const PosedObstacle& s0 = o < at_start.size() ? at_start[o] : at_end[o];
      const BodyVertexContact::Points start = to_world(
          contact_points_S(at_end[o].shape().geometry(), contact_point_spacing_m_), s0.pose());
      std::array<int, 2> p;
      double t = bv.barrier.max_safe_fraction(x0, x1, &start, &p);
      if (t < 1.0) {
        const auto& F = mesh_.triangles();
        return "body vertex " + std::to_string(p[0]) + " of obstacle " + std::to_string(o) +
               " closes on cloth triangle " + std::to_string(p[1]) + " (" +
               nodes({F(p[1], 0), F(p[1], 1), F(p[1], 2)}) + ") within " + num(t) + " of the step";
      }
      t = bv.edges.max_safe_fraction(x0, x1, &start, &p);
      if (t < 1.0) {
        const auto& Q = bv.edges.body_edges();
        return "body edge " + std::to_string(p[0]) + " (" + nodes({Q(p[0], 0), Q(p[0], 1)}) +
               ") of obstacle " + std::to_string(o) + " closes on cloth edge " +
               std::to_string(p[1]) + " (" + nodes({mesh_.edges()(p[1], 0), mesh_.edges()(p[1], 1)}) +
               ") within " + num(t) + " of the step";
      }
    }
    CcdPair pair;
    const double t = self_safe_fraction(x0, x1, cache, &pair);
    if (t < 1.0 && pair.nodes[0] >= 0) {
      const auto& n = pair.nodes;
      return pair.edge_edge
                 ? "cloth edges (" + nodes({n[0], n[1]}) + ") and (" + nodes({n[2], n[3]}) +
                       ") close within " + num(t) + " of the step"
                 : "cloth node " + std::to_string(n[0]) + " closes on cloth triangle (" +
                       nodes({n[1], n[2], n[3]}) + ") within " + num(t) + " of the step";
    }
  } catch (const SimulationError& e) {
    return e.what();
  }
  return "";
}

void ClothModel::forces(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v,
                        const std::vector<PosedObstacle>& obstacles,
                        Eigen::Ref<Eigen::VectorXd> F, Eigen::VectorXd* contact_force,
                        const SelfContactCandidates* sc, TaskPair* lanes,
                        std::vector<Eigen::VectorXd>* contact_force_by_obstacle) const {
  // Bending (a hinge angle per edge: the costliest elastic term) into its own gradient, on
  // the helper lane when there is one; subtracted last either way, so the sum is the same.
  Eigen::VectorXd grad_bending = Eigen::VectorXd::Zero(x.size());
  SelfContactCandidates own;
  if (self_contact_ && !sc) {
    self_contact_->candidates(x, own);
    sc = &own;
  }
  // Without self-contact damping, the pairs' gradient is shared by both threads once each is
  // done with its own terms (self_contact_work.hpp) and added in candidate order; the
  // damping and contact forces are then summed apart and added after it. With damping, the
  // pairs' kinematics come from the gradient's pass, on the calling thread.
  const bool damped = self_contact_ && self_damping_->active();
  std::optional<SelfContactWork> shared;
  if (self_contact_ && !damped)
    shared.emplace(*self_contact_, x, *sc, SelfContactWork::What::gradient);
  // With a helper thread, the hinge angles are shared too (bending_shared.hpp): the helper
  // starts on them, the caller joins when done with its own terms.
  std::optional<BendingEnergy::Shared> hinges;
  if (lanes) hinges.emplace(*bending_, x, true);
  const auto bending = [&] {
    if (hinges)
      hinges->finish_gradient(grad_bending);
    else
      bending_->add_gradient(x, grad_bending);
    if (shared) shared->work();
  };
  // The node contacts first, their distance queries in two halves side by side: against a
  // mesh body (an AABB tree query per node) they are most of a force evaluation.
  std::vector<NodeContact> cs;
  if (!obstacles.empty()) barrier(obstacles).contacts(x, cs, lanes);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(x.size());
  Eigen::VectorXd F_rest;  // with `shared`: the damping and contact forces, N
  const auto rest = [&] {
    // F = -dE/dx for the conservative terms
    membrane_->add_gradient(x, grad);
    gravity_->add_gradient(x, grad);
    // The hinge angles next, so that the damping and contact forces below overlap the
    // helper's element passes of bending.
    if (hinges) hinges->work();
    std::vector<SelfContactKinematics> pairs;
    if (shared) {
      F_rest.setZero(x.size());
    } else {
      if (self_contact_) self_contact_->add_gradient(x, *sc, grad, damped ? &pairs : nullptr);
      F = -grad;
    }
    Eigen::Ref<Eigen::VectorXd> Fd = shared ? Eigen::Ref<Eigen::VectorXd>(F_rest) : F;
    if (damped) self_damping_->add_force(v, pairs, Fd);
    // damping: -alpha M v and the membrane strain-rate term
    Fd.noalias() -= options_.damping.alpha_1_s * masses3_.cwiseProduct(v);
    air_drag_->add_force(x, v, Fd);
    if (options_.damping.membrane_beta_s > 0)
      membrane_->add_strain_rate_damping(x, v, options_.damping.membrane_beta_s, Fd);
    if (!obstacles.empty()) {
      // The contact force is the sum of the obstacles' own forces, in obstacle order, so
      // the parts handed out for the reactions add up to it exactly.
      std::vector<Eigen::VectorXd> own_parts;
      std::vector<Eigen::VectorXd>& parts =
          contact_force_by_obstacle ? *contact_force_by_obstacle : own_parts;
      parts = contact_forces_by_obstacle(x, v, obstacles, cs);
      Eigen::VectorXd fc = parts[0];
      for (size_t k = 1; k < parts.size(); ++k) fc += parts[k];
      Fd += fc;
      if (contact_force) *contact_force = std::move(fc);
    } else {
      if (contact_force) contact_force->setZero(x.size());
      if (contact_force_by_obstacle) contact_force_by_obstacle->clear();
    }
    if (shared) shared->work();
  };
  run_pair(lanes, rest, bending);
  if (shared) {
    shared->add_gradient(grad);
    F = -grad;
    F += F_rest;
  }
  F -= grad_bending;
}

void ClothModel::contact_forces(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                const std::vector<PosedObstacle>& obstacles,
                                Eigen::VectorXd& out, bool body_vertex_pairs) const {
  out.setZero(x.size());
  if (obstacles.empty()) return;
  const ContactBarrier b = barrier(obstacles);
  std::vector<NodeContact> cs;
  b.contacts(x, cs);  // once for the barrier, friction and damping
  contact_forces(x, v, obstacles, b, cs, out, body_vertex_pairs);
}

std::vector<Eigen::VectorXd> ClothModel::contact_forces_by_obstacle(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
    const std::vector<PosedObstacle>& obstacles, const std::vector<NodeContact>& cs) const {
  std::vector<Eigen::VectorXd> out(obstacles.size());
  std::vector<NodeContact> mine;
  for (size_t k = 0; k < obstacles.size(); ++k) {
    mine.clear();  // obstacle k's contacts, renumbered for a barrier of it alone
    for (const NodeContact& c : cs)
      if (c.obstacle == static_cast<int>(k)) {
        mine.push_back(c);
        mine.back().obstacle = 0;
      }
    contact_forces(x, v, {obstacles[k]}, barrier({obstacles[k]}), mine, out[k]);
  }
  return out;
}

void ClothModel::contact_forces(const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& v,
                                const std::vector<PosedObstacle>& obstacles,
                                const ContactBarrier& b, const std::vector<NodeContact>& cs,
                                Eigen::VectorXd& out, bool body_vertex_pairs) const {
  out.setZero(x.size());
  if (obstacles.empty()) return;
  b.add_gradient(cs, out);
  out = -out;
  CoulombFriction(b, friction_).add_force(x, v, cs, out);
  ContactDamping(b, options_.contact_damping_1_s).add_force(x, v, cs, out);
  if (!body_vertex_pairs) return;
  // Body vertices on cloth triangles: the barrier, its normal damping and friction on the
  // triangle's nodes (their reaction, per obstacle, is then taken at the nodes: the same
  // force, a moment arm off by at most a triangle's size).
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  BodyVertexCandidates cand;
  BodyEdgeCandidates edge_cand;
  std::vector<BodyVertexPair> pairs;
  std::vector<BodyEdgePair> edge_pairs;
  for (BodyVertexBarrier& bv : body_vertex_barriers(obstacles)) {
    // Body edges on cloth edges: the barrier, its normal damping and friction.
    bv.edges.candidates(x, edge_cand);
    bv.edges.add_gradient(x, edge_cand, g);
    bv.edges.active_pairs(x, edge_cand, edge_pairs);
    body_edge_damping(bv).add_force(x, v, edge_pairs, out);
    bv.barrier.candidates(x, cand);  // one broad phase for the barrier and its dissipation
    bv.barrier.add_gradient(x, cand, g);
    bv.barrier.active_pairs(x, cand, pairs);
    body_vertex_damping(std::move(bv)).add_force(x, v, pairs, out);
  }
  out -= g;
}

std::vector<BodyVertexContact::Points> ClothModel::body_vertex_reactions_N(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
    const std::vector<PosedObstacle>& obstacles) const {
  std::vector<BodyVertexContact::Points> out(obstacles.size(), BodyVertexContact::Points(0, 3));
  for (BodyVertexBarrier& bv : body_vertex_barriers(obstacles)) {
    std::vector<BodyEdgePair> edge_pairs;
    bv.edges.active_pairs(x, edge_pairs);
    BodyVertexContact::Points f = bv.barrier.point_forces_N(x) + bv.edges.point_forces_N(x) +
                                  body_edge_damping(bv).point_forces_N(x, v, edge_pairs);
    const size_t o = static_cast<size_t>(bv.obstacle);
    f += body_vertex_damping(std::move(bv)).point_forces_N(x, v);
    out[o] = std::move(f);
  }
  return out;
}

BodyEdgeDamping ClothModel::body_edge_damping(const BodyVertexBarrier& bv) const {
  return BodyEdgeDamping(bv.edges, bv.point_velocity_W_m_s, options_.contact_damping_1_s, friction_);
}

BodyVertexDamping ClothModel::body_vertex_damping(BodyVertexBarrier bv) const {
  return BodyVertexDamping(std::move(bv.barrier), std::move(bv.point_velocity_W_m_s),
                           options_.contact_damping_1_s, friction_);
}

std::vector<ClothModel::BodyVertexBarrier> ClothModel::body_vertex_barriers(
    const std::vector<PosedObstacle>& obstacles) const {
  std::vector<BodyVertexBarrier> out;
  if (!options_.body_vertex_contact) return out;
  // A backstop: half the node barrier's support, so that where the nodes rest on a smooth
  // body (at ~0.8 dhat with the impact stiffness) the vertices under their triangles stay
  // out of reach, and the vertex pairs act only where a body feature would otherwise come
  // through between nodes. With the full support (and before the pairs had friction) they
  // carried the cloth on a mesh sphere, lifted the nodes out of their frictional barrier,
  // and the cloth slid off. Its kappa follows the obstacle rule for its own support.
  BodyVertexContactParameters p;
  p.dhat_m = kBodyVertexSupportFraction * contact_.dhat_m;
  p.thickness_m = contact_.thickness_m;
  p.kappa_1_s2 = barrier_kappa_1_s2(p.dhat_m, contact_.rest_gap_fraction, contact_.gravity_m_s2,
                                    1.0, options_.contact_impact_speed_m_s);
  for (size_t o = 0; o < obstacles.size(); ++o) {
    const ShapeGeometry& g = obstacles[o].shape().geometry();
    const Pose& pose = obstacles[o].pose();
    if (const auto* body = std::get_if<MeshShape>(&g)) {
      // The grids were built once with the shape (feature_grid.hpp): no per-call build.
      const TriangleMeshTree& tree = body->tree();
      BodyVertexContact::Points pts = to_world(tree.V(), pose);
      BodyEdgeContact edges =
          options_.body_edge_contact
              ? BodyEdgeContact(mesh_, masses_, pts, tree.edges(), body->edge_grid(), pose, p)
              : BodyEdgeContact(mesh_, masses_, pts, Eigen::MatrixX2i(0, 2), p);
      BodyVertexContact::Points vel = point_velocities(obstacles[o], pts);
      out.push_back({static_cast<int>(o),
                     BodyVertexContact(mesh_, masses_, std::move(pts), body->vertex_grid(), pose, p),
                     std::move(edges), std::move(vel)});
      continue;
    }
    ContactFeatures f_S = contact_features_S(g, contact_point_spacing_m_);
    if (f_S.points.rows() == 0) continue;  // a smooth analytic shape
    BodyVertexContact::Points pts = to_world(f_S.points, pose);
    BodyVertexContact::Points vel = point_velocities(obstacles[o], pts);
    if (!options_.body_edge_contact) f_S.edges.resize(0, 2);
    BodyEdgeContact edges(mesh_, masses_, pts, std::move(f_S.edges), p);
    out.push_back({static_cast<int>(o), BodyVertexContact(mesh_, masses_, std::move(pts), p),
                   std::move(edges), std::move(vel)});
  }
  return out;
}

namespace {

// Sums node-diagonal triplets (row and column in the same node) into 3x3 blocks, symmetrises
// each and clamps its eigenvalues at <= 0 (the nearest symmetric negative semi-definite
// block, Higham 1988), and appends them to K. Off-diagonal triplets are not expected here.
void append_nsd_node_blocks(const Triplets& in, int num_nodes, Triplets& K) {
  std::vector<Eigen::Matrix3d> blocks(static_cast<size_t>(num_nodes), Eigen::Matrix3d::Zero());
  std::vector<char> used(static_cast<size_t>(num_nodes), 0);
  for (const auto& t : in) {
    const int node = t.row() / 3;
    if (t.col() / 3 != node)
      throw SimulationError("ClothModel::jacobians: a per-node Jacobian couples nodes " +
                            std::to_string(node) + " and " + std::to_string(t.col() / 3));
    blocks[node](t.row() % 3, t.col() % 3) += t.value();
    used[node] = 1;
  }
  for (int i = 0; i < num_nodes; ++i) {
    if (!used[i]) continue;
    const Eigen::Matrix3d B = project_nsd<3>(0.5 * (blocks[i] + blocks[i].transpose()));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) K.emplace_back(3 * i + r, 3 * i + c, B(r, c));
  }
}

}  // namespace

void ClothModel::jacobians(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& v,
                           const std::vector<PosedObstacle>& obstacles, Triplets& K,
                           Triplets& C, JacobianKind kind,
                           const SelfContactCandidates* sc, TaskPair* lanes,
                           SelfContactWork* self_hessian) const {
  const bool newton = kind != JacobianKind::exact;
  const bool membrane_terms = kind != JacobianKind::newton_without_membrane;
  const bool psd = newton || options_.project_psd;
  // Hessians of the conservative terms; K = -H. Bending's (its node blocks alone in the
  // Newton form) go into their own list, on the helper lane when there is one, and are
  // appended after the membrane's either way, so K is the same list with or without lanes.
  Triplets H, H_bending;
  const auto bending = [&] {
    if (newton) {
      H_bending.reserve(9 * masses_.size());
      bending_->add_hessian_node_blocks(x, H_bending);
    } else {
      H_bending.reserve(static_cast<size_t>(mesh_.num_triangles()) * 324);
      bending_->add_hessian(x, H_bending, psd);
    }
  };
  std::vector<NodeContact> cs;
  std::vector<BodyVertexBarrier> bvs;
  std::vector<std::vector<BodyVertexPair>> bv_pairs;
  std::vector<std::vector<BodyEdgePair>> be_pairs;
  Triplets H_contact;
  const ContactBarrier b = barrier(obstacles);
  const auto rest = [&] {
    H.reserve(static_cast<size_t>(mesh_.num_triangles()) * 81);
    if (membrane_terms) {
      if (newton)
        membrane_->add_newton_hessian(x, H);  // PSD by construction (membrane.hpp)
      else
        membrane_->add_hessian(x, H, psd);
    }
    if (obstacles.empty()) return;
    b.contacts(x, cs);  // once for the barrier, friction and damping
    b.add_hessian(cs, H_contact, psd);
    // inside the 1-ring pattern: a pair couples only the nodes of one triangle
    bvs = body_vertex_barriers(obstacles);
    bv_pairs.resize(bvs.size());
    be_pairs.resize(bvs.size());
    BodyVertexCandidates cand;
    BodyEdgeCandidates edge_cand;
    for (size_t i = 0; i < bvs.size(); ++i) {
      bvs[i].barrier.candidates(x, cand);
      bvs[i].barrier.add_hessian(x, cand, H_contact, psd);
      bvs[i].edges.candidates(x, edge_cand);
      bvs[i].edges.add_hessian(x, edge_cand, H_contact, psd);  // an edge's nodes share a triangle
      bvs[i].edges.active_pairs(x, edge_cand, be_pairs[i]);
      bvs[i].barrier.active_pairs(x, cand, bv_pairs[i]);
    }
  };
  run_pair(lanes, rest, bending);
  K.clear();
  K.reserve(H.size() + H_bending.size() + H_contact.size() + 18 * masses_.size());
  for (const Triplets* part : {&H, &H_bending, &H_contact})
    for (const auto& t : *part) K.emplace_back(t.row(), t.col(), -t.value());
  C.clear();
  for (int i = 0; i < num_nodes(); ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {  // fixed pattern: every node's diagonal block
        K.emplace_back(3 * i + r, 3 * i + c, 0.0);
        C.emplace_back(3 * i + r, 3 * i + c, r == c ? -options_.damping.alpha_1_s * masses_(i) : 0.0);
      }
  // The air drag's dF/dv with the other triangle terms (MembraneAssembly adds it when the
  // membrane's are left out); its dF/dx only outside the Newton form, as for the membrane's
  // strain-rate damping.
  if (membrane_terms) air_drag_->add_jacobian_v(x, v, C);
  if (!newton) air_drag_->add_jacobian_x(x, v, K);
  if (options_.damping.membrane_beta_s > 0 && membrane_terms) {
    membrane_->add_strain_rate_damping_jacobian(x, options_.damping.membrane_beta_s, C);
    // The Newton form leaves out the damping's position Jacobian (ClothProblem::force_jacobians).
    if (!newton)
      membrane_->add_strain_rate_damping_jacobian_x(x, v, options_.damping.membrane_beta_s, K);
  }
  if (!obstacles.empty()) {
    const CoulombFriction fr(b, friction_);
    const ContactDamping cd(b, options_.contact_damping_1_s);
    if (newton && options_.friction_secant_speed_m_s > 0)
      fr.add_secant_jacobian_v(x, v, cs, options_.friction_secant_speed_m_s, C);
    else
      fr.add_jacobian_v(x, v, cs, C);
    cd.add_jacobian_v(cs, C);
    if (newton) {
      Triplets per_node;
      fr.add_jacobian_x(x, v, cs, per_node);
      cd.add_jacobian_x(x, v, cs, per_node);
      append_nsd_node_blocks(per_node, num_nodes(), K);
    } else {
      fr.add_jacobian_x(x, v, cs, K);
      cd.add_jacobian_x(x, v, cs, K);
    }
    // Body-vertex pairs: dF/dv only (n, beta, N, w lagged in x, body_vertex_damping.hpp),
    // 9 x 9 blocks inside the 1-ring pattern.
    for (size_t i = 0; i < bvs.size(); ++i) {
      body_edge_damping(bvs[i]).add_jacobian_v(x, v, be_pairs[i], C);  // 6 x 6, 1-ring
      body_vertex_damping(std::move(bvs[i])).add_jacobian_v(x, v, bv_pairs[i], C);
    }
  }
  // Self-contact pairs couple nodes of distant triangles: their 12 x 12 blocks lie outside
  // the mesh's 1-ring pattern and come last, so BlockPattern's cached positions of the
  // element terms before them stay valid.
  // Their dissipation's dF/dv (12 x 12 blocks, self_contact_damping.hpp) comes last in C
  // for the same reason.
  if (self_contact_) {
    SelfContactCandidates own;
    if (!sc) {
      self_contact_->candidates(x, own);
      sc = &own;
    }
    const bool damped = self_damping_->active();
    if (self_hessian && !damped) {
      self_hessian->append_hessian(K, -1.0);
    } else {
      Triplets Hs;
      std::vector<SelfContactKinematics> pairs;  // from the Hessian's pass, for the dissipation
      self_contact_->add_hessian(x, *sc, Hs, psd, damped ? &pairs : nullptr);
      for (const auto& t : Hs) K.emplace_back(t.row(), t.col(), -t.value());
      if (damped) self_damping_->add_jacobian_v(v, pairs, C);
    }
  }
}

bool ClothModel::self_contact_dissipation() const {
  return self_damping_ && self_damping_->active();
}

ClothEnergies ClothModel::energies(const Eigen::Ref<const Eigen::VectorXd>& x,
                                   const std::vector<PosedObstacle>& obstacles,
                                   const SelfContactCandidates* sc, TaskPair* lanes) const {
  ClothEnergies e;
  // The node barrier first, its distance queries in two halves side by side (forces()).
  e.contact_J = obstacles.empty() ? 0.0 : barrier(obstacles).value(x, lanes);
  // The self-contact pairs shared by both threads once each is done with its own terms
  // (self_contact_work.hpp: the same sum as one pass).
  // Without candidates given, a broad phase here (none at a non-finite x, whose barrier
  // energy is +inf, as SelfContactBarrier::value(x) has it).
  SelfContactCandidates own;
  if (self_contact_ && !sc && x.allFinite()) {
    self_contact_->candidates(x, own);
    sc = &own;
  }
  std::optional<SelfContactWork> pairs;
  if (self_contact_ && sc) pairs.emplace(*self_contact_, x, *sc, SelfContactWork::What::value);
  std::optional<BendingEnergy::Shared> hinges;  // as in forces()
  if (lanes) hinges.emplace(*bending_, x, false);
  const auto bending = [&] {
    e.bending_J = hinges ? hinges->finish_value() : bending_->value(x);
    if (pairs) pairs->work();
  };
  const auto rest = [&] {
    e.membrane_J = membrane_->value(x);
    e.gravity_J = gravity_->value(x);
    for (const BodyVertexBarrier& bv : body_vertex_barriers(obstacles))
      e.contact_J += bv.barrier.value(x) + bv.edges.value(x);
    if (hinges) hinges->work();
    if (pairs) pairs->work();
  };
  run_pair(lanes, rest, bending);
  if (self_contact_)
    e.self_contact_J = pairs ? pairs->value() : std::numeric_limits<double>::infinity();
  return e;
}

}  // namespace fabricdrape
