#include "fabricdrape/sim/cloth_subsystem.hpp"

#include <simbody/internal/ForceSubsystemGuts.h>

#include <Eigen/Geometry>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/self_contact_work.hpp"

namespace fabricdrape {
namespace {

using ConstMap = Eigen::Map<const Eigen::VectorXd>;

// Eigen view of a SimTK vector (Z is contiguous: one subsystem's slice of the State's Z).
ConstMap view(const SimTK::Vector& z, int offset, int n) {
  SimTK_ASSERT_ALWAYS(z.hasContiguousData(), "ClothSubsystem: Z must be contiguous");
  return ConstMap(&z[0] + offset, n);
}

Eigen::Vector3d to_eigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }
SimTK::Vec3 to_simtk(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

class ClothGuts : public SimTK::ForceSubsystem::Guts {
 public:
  ClothGuts(std::shared_ptr<const ClothModel> model, Eigen::VectorXd x0, Eigen::VectorXd v0)
      : SimTK::ForceSubsystem::Guts("fabricdrape cloth", "0.1"),
        model_(std::move(model)),
        x0_(std::move(x0)),
        v0_(std::move(v0)) {}

  ClothGuts* cloneImpl() const override { return new ClothGuts(*this); }

  int n() const { return static_cast<int>(x0_.size()); }
  const ClothModel& model() const { return *model_; }
  std::vector<ObstacleBinding>& upd_obstacles() {
    invalidateSubsystemTopologyCache();
    return obstacles_;
  }
  const std::vector<ObstacleBinding>& obstacles() const { return obstacles_; }

  int realizeSubsystemTopologyImpl(SimTK::State& s) const override {
    SimTK::Vector z(2 * n());
    for (int i = 0; i < n(); ++i) {
      z[i] = x0_(i);
      z[n() + i] = v0_(i);
    }
    z_ = allocateZ(s, z);
    forces_ = allocateCacheEntry(s, SimTK::Stage::Dynamics,
                                 new SimTK::Value<Eigen::VectorXd>(Eigen::VectorXd::Zero(n())));
    // The self-contact Verlet list lives with each State (mutable per-State storage that no
    // stage change invalidates): the broad phase then runs only when the list stops being
    // valid (covers(), self_contact.hpp), not on every evaluation.
    self_cache_ = allocateLazyCacheEntry(s, SimTK::Stage::Topology,
                                         new SimTK::Value<SelfContactCandidateCache>());
    return 0;
  }

  // The candidate cache of `s`, valid at its positions, or null without self-collision.
  const SelfContactCandidateCache* self_cache(const SimTK::State& s) const {
    const SelfContactBarrier* self = model_->self_contact();
    if (!self) return nullptr;
    const auto xs = x(s);
    if (!xs.allFinite()) return nullptr;  // the model then runs (and reports) its own checks
    SelfContactCandidateCache& c =
        SimTK::Value<SelfContactCandidateCache>::updDowncast(updCacheEntry(s, self_cache_)).upd();
    self->update_candidates(xs, c, lanes_.get());
    return &c;
  }
  SelfContactUpkeep upkeep(const SimTK::State& s) const {
    if (!model_->self_contact()) return {};
    const SelfContactCandidateCache& c =
        SimTK::Value<SelfContactCandidateCache>::downcast(updCacheEntry(s, self_cache_)).get();
    return {c.rebuilds, c.swaps, c.near.refreshes};
  }
  // Self-contact candidates valid at the positions of `s` (the near ones,
  // near_candidates.hpp), or null without self-collision.
  const SelfContactCandidates* self_candidates(const SimTK::State& s) const {
    const SelfContactCandidateCache* c = self_cache(s);
    return c ? &c->near.pairs : nullptr;
  }

  Eigen::Map<const Eigen::VectorXd> x(const SimTK::State& s) const { return view(getZ(s), 0, n()); }
  Eigen::Map<const Eigen::VectorXd> v(const SimTK::State& s) const {
    return view(getZ(s), n(), n());
  }

  std::vector<PosedObstacle> posed(const SimTK::State& s) const {
    const SimTK::SimbodyMatterSubsystem& matter = getMultibodySystem().getMatterSubsystem();
    std::vector<PosedObstacle> out;
    out.reserve(obstacles_.size());
    for (const ObstacleBinding& o : obstacles_) {
      const SimTK::MobilizedBody& body = matter.getMobilizedBody(o.body);
      const SimTK::Transform& X_GB = body.getBodyTransform(s);
      const SimTK::SpatialVec& V_GB = body.getBodyVelocity(s);
      Eigen::Matrix3d R_GB;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R_GB(r, c) = X_GB.R()[r][c];
      Pose X_GS;
      X_GS.R_WS = R_GB * o.X_BS.R_WS;
      X_GS.p_WS = R_GB * o.X_BS.p_WS + to_eigen(X_GB.p());
      const Eigen::Vector3d w = to_eigen(V_GB[0]);
      const Eigen::Vector3d v_origin = to_eigen(V_GB[1]);
      const Eigen::Vector3d v_shape = v_origin + w.cross(X_GS.p_WS - to_eigen(X_GB.p()));
      out.emplace_back(o.shape, X_GS, v_shape, w);
    }
    return out;
  }

  // `by_obstacle`: each obstacle's contact force on the nodes at s (3 #V each, N), if the
  // caller has it (the force evaluation makes it as part of the cloth's force); else
  // computed here from the node contacts (ClothModel::contact_forces_by_obstacle).
  std::vector<SimTK::SpatialVec> reactions(
      const SimTK::State& s, const std::vector<Eigen::VectorXd>* by_obstacle = nullptr) const {
    const std::vector<PosedObstacle> all = posed(s);
    const SimTK::SimbodyMatterSubsystem& matter = getMultibodySystem().getMatterSubsystem();
    std::vector<SimTK::SpatialVec> out(all.size(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
    if (all.empty()) return out;
    const auto xs = x(s);
    std::vector<Eigen::VectorXd> own;
    if (!by_obstacle) {
      std::vector<NodeContact> contacts;
      model_->barrier(all).contacts(xs, contacts, lanes_.get());
      own = model_->contact_forces_by_obstacle(xs, v(s), all, contacts);
      by_obstacle = &own;
    }
    const std::vector<Eigen::VectorXd>& fc = *by_obstacle;
    for (size_t k = 0; k < all.size(); ++k) {
      const Eigen::Vector3d p_GB =
          to_eigen(matter.getMobilizedBody(obstacles_[k].body).getBodyTransform(s).p());
      Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
      for (int i = 0; i < n() / 3; ++i) {
        const Eigen::Vector3d f = -fc[k].segment<3>(3 * i);  // reaction: opposite to the cloth's
        if (f.squaredNorm() == 0.0) continue;
        force += f;
        moment += (Eigen::Vector3d(xs.segment<3>(3 * i)) - p_GB).cross(f);
      }
      out[k] = SimTK::SpatialVec(to_simtk(moment), to_simtk(force));
    }
    return out;
  }

  int realizeSubsystemDynamicsImpl(const SimTK::State& s) const override {
    Eigen::VectorXd& F = SimTK::Value<Eigen::VectorXd>::updDowncast(updCacheEntry(s, forces_)).upd();
    F.resize(n());
    const std::vector<PosedObstacle> obst = posed(s);
    // Each obstacle's contact force once, for the cloth's force and the obstacle's reaction.
    std::vector<Eigen::VectorXd> by_obstacle;
    model_->forces(x(s), v(s), obst, F, nullptr, self_candidates(s), lanes_.get(), &by_obstacle);
    if (!obstacles_.empty()) {
      SimTK::Vector_<SimTK::SpatialVec>& body_forces =
          getMultibodySystem().updRigidBodyForces(s, SimTK::Stage::Dynamics);
      const std::vector<SimTK::SpatialVec> r = reactions(s, &by_obstacle);
      for (size_t k = 0; k < r.size(); ++k) body_forces[obstacles_[k].body] += r[k];
    }
    return 0;
  }

  int realizeSubsystemAccelerationImpl(const SimTK::State& s) const override {
    const Eigen::VectorXd& F = forces(s);
    SimTK::Vector& zdot = updZDot(s);
    const auto vs = v(s);
    const Eigen::VectorXd& m = model_->masses_kg();
    for (int i = 0; i < n(); ++i) {
      zdot[i] = vs(i);
      zdot[n() + i] = F(i) / m(i / 3);
    }
    return 0;
  }

  const Eigen::VectorXd& forces(const SimTK::State& s) const {
    return SimTK::Value<Eigen::VectorXd>::downcast(getCacheEntry(s, forces_)).get();
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& s) const override {
    return model_->energies(x(s), posed(s), nullptr, lanes_.get()).total_J();
  }

  // The lanes of this subsystem's evaluations (null: serial). Shared by clones, which is
  // safe: TaskPair runs a call serially while another is in progress.
  TaskPair* lanes() const { return lanes_.get(); }
  void set_threads(int threads) {
    lanes_ = threads == 1 ? nullptr : std::make_shared<TaskPair>(threads);
  }

 private:
  std::shared_ptr<const ClothModel> model_;
  std::shared_ptr<TaskPair> lanes_;
  Eigen::VectorXd x0_, v0_;
  std::vector<ObstacleBinding> obstacles_;
  mutable SimTK::ZIndex z_;  // topology-stage indices (Simbody's idiom for subsystems)
  mutable SimTK::CacheEntryIndex forces_;
  mutable SimTK::CacheEntryIndex self_cache_;
};

const ClothGuts& cloth_guts(const ClothSubsystem& c) {
  return static_cast<const ClothGuts&>(c.getSubsystemGuts());
}

}  // namespace

ClothSubsystem::ClothSubsystem(SimTK::MultibodySystem& system,
                               std::shared_ptr<const ClothModel> model,
                               const Eigen::VectorXd& x0, const Eigen::VectorXd& v0) {
  ViolationList v("cloth subsystem");
  if (!model) v.add("model", "null", "must be a ClothModel");
  const Eigen::Index n = model ? 3 * model->num_nodes() : 0;
  if (x0.size() != n) v.add("x0_m", std::to_string(x0.size()) + " values", "must have 3 #V = " + std::to_string(n));
  if (v0.size() != n) v.add("v0_m_s", std::to_string(v0.size()) + " values", "must have 3 #V = " + std::to_string(n));
  if (x0.size() == n && !x0.allFinite()) v.add("x0_m", "non-finite", "must be finite");
  if (v0.size() == n && !v0.allFinite()) v.add("v0_m_s", "non-finite", "must be finite");
  v.throw_if_any();
  adoptSubsystemGuts(new ClothGuts(std::move(model), x0, v0));
  system.addForceSubsystem(*this);
}

int ClothSubsystem::add_obstacle(const ObstacleBinding& o) {
  PosedObstacle check(o.shape, o.X_BS);  // validates shape and pose, throws InvalidInput
  auto& g = static_cast<ClothGuts&>(updSubsystemGuts());
  g.upd_obstacles().push_back(o);
  return static_cast<int>(g.obstacles().size()) - 1;
}

const ClothModel& ClothSubsystem::model() const { return cloth_guts(*this).model(); }
const std::vector<ObstacleBinding>& ClothSubsystem::obstacles() const { return cloth_guts(*this).obstacles(); }

Eigen::VectorXd ClothSubsystem::positions(const SimTK::State& s) const { return cloth_guts(*this).x(s); }
Eigen::VectorXd ClothSubsystem::velocities(const SimTK::State& s) const { return cloth_guts(*this).v(s); }

void ClothSubsystem::set_state(SimTK::State& s, const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const ClothGuts& g = cloth_guts(*this);
  const int n = g.n();
  if (x.size() != n || v.size() != n)
    throw InvalidInput("cloth state", {{"x, v", std::to_string(x.size()) + ", " + std::to_string(v.size()) + " values",
                                        "must have 3 #V = " + std::to_string(n) + " values each"}});
  SimTK::Vector& z = s.updZ(getMySubsystemIndex());
  double* zp = &z[0];
  for (int i = 0; i < n; ++i) {
    zp[i] = x(i);
    zp[n + i] = v(i);
  }
}

std::vector<PosedObstacle> ClothSubsystem::posed_obstacles(const SimTK::State& s) const {
  return cloth_guts(*this).posed(s);
}

bool ClothSubsystem::admissible(const SimTK::State& s, bool check_self) const {
  const ClothGuts& g = cloth_guts(*this);
  if (!check_self) return model().obstacles_admissible(g.x(s), posed_obstacles(s), g.lanes());
  return model().admissible(g.x(s), posed_obstacles(s), g.self_candidates(s), g.lanes());
}

const SelfContactCandidateCache* ClothSubsystem::self_candidate_cache(const SimTK::State& s) const {
  return cloth_guts(*this).self_cache(s);
}

SelfContactUpkeep ClothSubsystem::self_contact_upkeep(const SimTK::State& s) const {
  return cloth_guts(*this).upkeep(s);
}

const Eigen::VectorXd& ClothSubsystem::forces(const SimTK::State& s) const {
  return cloth_guts(*this).forces(s);
}

void ClothSubsystem::calc_jacobians(const SimTK::State& s, Triplets& K, Triplets& C,
                                    JacobianKind kind, SelfContactWork* self_hessian) const {
  const ClothGuts& g = cloth_guts(*this);
  // With `self_hessian`, its candidates (made valid at s by the caller, and read by the
  // helper thread meanwhile): the list is neither checked nor touched again here.
  const SelfContactCandidates* sc =
      self_hessian ? &self_hessian->candidates() : g.self_candidates(s);
  model().jacobians(g.x(s), g.v(s), posed_obstacles(s), K, C, kind, sc, g.lanes(),
                    self_hessian);
}

void ClothSubsystem::set_threads(int threads) {
  if (threads != 1 && threads != 2)
    throw InvalidInput("cloth subsystem", {{"threads", std::to_string(threads), "must be 1 or 2"}});
  static_cast<ClothGuts&>(updSubsystemGuts()).set_threads(threads);
}

TaskPair* ClothSubsystem::lanes() const { return cloth_guts(*this).lanes(); }

std::vector<SimTK::SpatialVec> ClothSubsystem::obstacle_reactions(const SimTK::State& s) const {
  return cloth_guts(*this).reactions(s);
}

}  // namespace fabricdrape
