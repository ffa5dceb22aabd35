#include "fabricdrape/sim/drape.hpp"

#include <cmath>
#include <thread>

#include "fabricdrape/collision/body_cloth_intersection.hpp"
#include "fabricdrape/collision/self_intersection.hpp"
#include "fabricdrape/contact/contact_points.hpp"
#include "fabricdrape/contact/mesh_shape.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

// The nodes of packed positions x (3 #V, m) as rows (#V x 3, m).
Eigen::MatrixX3d node_rows(const Eigen::VectorXd& x) {
  return Eigen::Map<const Eigen::Matrix<double, -1, 3, Eigen::RowMajor>>(x.data(), x.size() / 3, 3);
}

// "(x, y, z) m" of the centroid of triangle f of F over V, for messages.
std::string centroid_text(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, int f) {
  const Eigen::Vector3d c = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  return "(" + format_number(c.x(), 4) + ", " + format_number(c.y(), 4) + ", " +
         format_number(c.z(), 4) + ") m";
}

}  // namespace

void Drape::check_self_start(const SelfContactBarrier& self, const Eigen::VectorXd& x0) const {
  // A start that crosses itself (exact triangle-triangle test) or brings non-adjacent parts
  // within the self-contact thickness is refused before any time is spent, saying where.
  const ClothMesh& mesh = scene_.model().mesh();
  const Eigen::MatrixX3d V = node_rows(x0);
  const auto pairs = self_intersecting_triangle_pairs(V, mesh.triangles());
  ViolationList v("drape start: the cloth intersects itself");
  if (!pairs.empty()) {
    const auto [f, g] = pairs.front();
    v.add("triangles " + std::to_string(f) + " and " + std::to_string(g),
          "intersect near " + centroid_text(V, mesh.triangles(), f) + " (" +
              std::to_string(pairs.size()) + " intersecting pairs)",
          "the cloth must start free of self-intersections");
  } else if (!self.admissible(x0)) {
    v.add("self-contact gap", format_number(self.min_gap_m(x0), 4) + " m",
          "non-adjacent parts of the cloth must start farther apart than the self-contact "
          "thickness " + format_number(self.thickness_m(), 3) + " m");
  }
  v.throw_if_any();
}

void Drape::check_body_start(const std::vector<PosedObstacle>& obstacles,
                             const Eigen::VectorXd& x0) const {
  // A mesh body already through a cloth triangle with every node outside it (a feature
  // narrower than the triangle) is refused, saying where (body_cloth_intersection.hpp).
  const ClothMesh& mesh = scene_.model().mesh();
  const Eigen::MatrixX3d V = node_rows(x0);
  ViolationList v("drape start: the cloth intersects a body");
  for (size_t k = 0; k < obstacles.size(); ++k) {
    const auto* body = std::get_if<MeshShape>(&obstacles[k].shape().geometry());
    if (!body) continue;
    const Eigen::MatrixX3d body_W = to_world(body->tree().V(), obstacles[k].pose());
    const auto pairs = body_cloth_intersections(body_W, body->tree().F(), V, mesh.triangles());
    if (pairs.empty()) continue;
    const auto [b, f] = pairs.front();
    v.add("cloth triangle " + std::to_string(f) + " (centroid " +
              centroid_text(V, mesh.triangles(), f) + ")",
          "crosses triangle " + std::to_string(b) + " of obstacle " + std::to_string(k) +
              " (mesh; " + std::to_string(pairs.size()) + " intersecting triangle pairs)",
          "the cloth must start clear of every body (a body through a cloth triangle stays "
          "through it)");
  }
  // Sharp edges of analytic obstacles (a table rim between nodes): their chords, as the
  // body-edge barrier sees them.
  for (const ClothModel::BodyVertexBarrier& bv : scene_.model().body_vertex_barriers(obstacles)) {
    const size_t k = static_cast<size_t>(bv.obstacle);
    // Within the offset without crossing: the pair barriers are infinite there.
    if (!bv.barrier.admissible(x0) || !bv.edges.admissible(x0))
      v.add("obstacle " + std::to_string(k) + " (" + obstacles[k].shape().kind() + ")",
            "body vertex gap " + format_number(bv.barrier.min_gap_m(x0), 4) + " m, body edge gap " +
                format_number(bv.edges.min_gap_m(x0), 4) + " m",
            "every body vertex and edge must start farther from the cloth than the contact "
            "offset " + format_number(bv.barrier.thickness_m(), 3) + " m");
    if (std::holds_alternative<MeshShape>(obstacles[k].shape().geometry())) continue;
    const auto pairs = segment_cloth_intersections(bv.edges.points_W_m(), bv.edges.body_edges(),
                                                   V, mesh.triangles());
    if (pairs.empty()) continue;
    const auto [q, f] = pairs.front();
    v.add("cloth triangle " + std::to_string(f) + " (centroid " +
              centroid_text(V, mesh.triangles(), f) + ")",
          "is crossed by a sharp edge of obstacle " + std::to_string(k) + " (" +
              obstacles[k].shape().kind() + "; chord " + std::to_string(q) + ", " +
              std::to_string(pairs.size()) + " crossing chord-triangle pairs)",
          "the cloth must start clear of every body (an edge through a cloth triangle stays "
          "through it)");
  }
  v.throw_if_any();
}

Drape::Drape(Scene& scene, DrapeOptions options) : scene_(scene), options_(std::move(options)) {
  if (options_.threads < 0 || options_.threads > 2)
    throw InvalidInput("drape options", {{"threads", std::to_string(options_.threads),
                                          "must be 0 (automatic), 1 or 2"}});
  scene_.set_threads(options_.threads != 0 ? options_.threads
                                           : (std::thread::hardware_concurrency() >= 2 ? 2 : 1));
  SimTK::State s0 = scene_.initial_state();
  const ClothSubsystem& cloth = scene_.cloth();
  const Eigen::VectorXd x0 = cloth.positions(s0), v0 = cloth.velocities(s0);
  // Refuse an intersecting start before any time is spent, saying where.
  const std::vector<PosedObstacle> obst = cloth.posed_obstacles(s0);
  const ContactBarrier barrier = cloth.model().barrier(obst);
  if (!x0.allFinite()) throw InvalidInput("drape start", {{"x0", "non-finite", "positions must be finite"}});
  if (!barrier.admissible(x0)) {
    ViolationList v("drape start: the cloth intersects an obstacle");
    const double offset = barrier.thickness_m();
    int reported = 0, count = 0;
    for (int i = 0; i < cloth.model().num_nodes(); ++i)
      for (size_t k = 0; k < obst.size(); ++k) {
        const Eigen::Vector3d p = x0.segment<3>(3 * i);
        const double gap = obst[k].distance_m(p) - offset;
        if (gap <= 0) {
          ++count;
          if (reported++ < 5)
            v.add("node " + std::to_string(i) + " at (" + format_number(p.x(), 4) + ", " +
                      format_number(p.y(), 4) + ", " + format_number(p.z(), 4) + ") m",
                  "gap " + format_number(gap, 4) + " m to obstacle " + std::to_string(k) + " (" +
                      obst[k].shape().kind() + ")",
                  "every node must start outside the contact offset " + format_number(offset, 3) + " m");
        }
      }
    if (count > 5) v.add("nodes", std::to_string(count) + " inside", "only the first 5 are listed");
    v.throw_if_any();
  }
  if (options_.check_body_start) check_body_start(obst, x0);
  if (const SelfContactBarrier* self = cloth.model().self_contact()) check_self_start(*self, x0);
  problem_ = std::make_unique<ClothProblem>(
      scene_, s0,
      options_.integrator == IntegratorKind::cvode ? options_.energy_growth_limit : 0.0);
  if (options_.integrator == IntegratorKind::cvode)
    cvode_ = std::make_unique<CvodeIntegrator>(*problem_, 0.0, x0, v0, options_.cvode);
  else
    euler_ = std::make_unique<ImplicitEuler>(*problem_, 0.0, x0, v0, options_.implicit_euler);
}

Drape::~Drape() = default;

void Drape::check_target(double t) const {
  if (!std::isfinite(t) || t < time_s())
    throw InvalidInput("drape", {{"t_s", format_number(t), "must be finite and >= the current time " + format_number(time_s())}});
}

void Drape::advance_to(double t) {
  check_target(t);
  if (cvode_)
    cvode_->advance_to(t);
  else
    euler_->advance_to(t);
}

void Drape::advance_past(double t, double t_stop) {
  check_target(t);
  if (!(t_stop >= t))
    throw InvalidInput("drape", {{"t_stop_s", format_number(t_stop), "must be >= t_s = " + format_number(t)}});
  if (cvode_)
    cvode_->advance_past(t, t_stop);
  else
    euler_->advance_to(t);
}

double Drape::time_s() const { return cvode_ ? cvode_->t() : euler_->t(); }
const Eigen::VectorXd& Drape::x() const { return cvode_ ? cvode_->x() : euler_->x(); }
const Eigen::VectorXd& Drape::v() const { return cvode_ ? cvode_->v() : euler_->v(); }
IntegratorStats Drape::stats() const { return cvode_ ? cvode_->stats() : euler_->stats(); }

double Drape::kinetic_energy_J() const {
  const Eigen::VectorXd& m = scene_.model().masses_kg();
  const Eigen::VectorXd& vel = v();
  double ke = 0;
  for (Eigen::Index i = 0; i < m.size(); ++i) ke += 0.5 * m(i) * vel.segment<3>(3 * i).squaredNorm();
  return ke;
}

double Drape::rms_speed_m_s() const {
  return std::sqrt(2.0 * kinetic_energy_J() / scene_.model().masses_kg().sum());
}

double Drape::max_relative_force() const {
  // Relative to the node's load, as a nonlinear solver's residual is relative to the forces
  // it balances: a node bearing n times its weight on the stiff barrier (the top of a
  // sphere under a hanging skirt: n ~ 100 was measured) would otherwise need its gap to
  // within 0.02 g / (kappa b'') ~ 3e-8 m, far below any sensible position tolerance.
  // The load includes the self-contact force a node bears (a node pressed between the two
  // layers of a crease, or carrying an upper layer), for the same reason as the obstacle
  // contact force: the barrier's force at rest is balanced to within the gap's tolerance,
  // not to within a fraction of the node's weight.
  const ClothModel& model = scene_.model();
  const Eigen::VectorXd& m = model.masses_kg();
  Eigen::VectorXd F(3 * m.size()), Fc;
  model.forces(x(), v(), obstacles(), F, &Fc);
  Eigen::VectorXd Fs = Eigen::VectorXd::Zero(F.size());
  if (model.self_contact()) model.self_contact()->add_gradient(x(), Fs);
  const double g = model.options().gravity_m_s2.norm();
  double worst = 0;
  for (Eigen::Index i = 0; i < m.size(); ++i)
    worst = std::max(worst, F.segment<3>(3 * i).norm() /
                                (m(i) * (g > 0 ? g : 1.0) + Fc.segment<3>(3 * i).norm() +
                                 Fs.segment<3>(3 * i).norm()));
  return worst;
}

bool Drape::at_rest(const RestTolerances& tol) const {
  return rms_speed_m_s() <= tol.rms_speed_m_s && max_relative_force() <= tol.max_relative_force;
}

}  // namespace fabricdrape

namespace fabricdrape {

std::vector<Eigen::Index> Drape::step_limiting_components(int count) const {
  return cvode_ ? cvode_->step_limiting_components(count) : std::vector<Eigen::Index>{};
}

}  // namespace fabricdrape

namespace fabricdrape {

namespace {
SimTK::State realized_copy(const Scene& scene, const SimTK::State& accepted) {
  SimTK::State s = accepted;
  scene.system().prescribe(s);
  scene.system().realize(s, SimTK::Stage::Velocity);
  return s;
}
}  // namespace

std::vector<PosedObstacle> Drape::obstacles() const {
  return scene_.cloth().posed_obstacles(realized_copy(scene_, problem_->accepted_state()));
}

Eigen::MatrixXd Drape::obstacle_reactions_N() const {
  const SimTK::State s = realized_copy(scene_, problem_->accepted_state());
  const std::vector<SimTK::SpatialVec> r = scene_.cloth().obstacle_reactions(s);
  Eigen::MatrixXd out(r.size(), 6);
  for (size_t k = 0; k < r.size(); ++k)
    for (int i = 0; i < 3; ++i) {
      out(k, i) = r[k][1][i];
      out(k, 3 + i) = r[k][0][i];
    }
  return out;
}

}  // namespace fabricdrape
