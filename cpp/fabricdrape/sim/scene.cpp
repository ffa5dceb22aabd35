#include "fabricdrape/sim/scene.hpp"

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/sim/linear_motion.hpp"

namespace fabricdrape {

SimTK::Transform to_simtk_transform(const Pose& X) {
  SimTK::Mat33 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R[r][c] = X.R_WS(r, c);
  return SimTK::Transform(SimTK::Rotation(R, true), SimTK::Vec3(X.p_WS[0], X.p_WS[1], X.p_WS[2]));
}

namespace {

// Obstacles are prescribed, so their inertia never matters; a unit body keeps Simbody happy.
SimTK::Body::Rigid obstacle_body() {
  return SimTK::Body::Rigid(SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::Inertia(1.0)));
}

}  // namespace

Scene::Scene(std::shared_ptr<const ClothModel> model, const Eigen::VectorXd& x0,
             const Eigen::VectorXd& v0)
    : system_(std::make_unique<SimTK::MultibodySystem>()),
      matter_(std::make_unique<SimTK::SimbodyMatterSubsystem>(*system_)) {
  const Eigen::VectorXd v = v0.size() == 0 ? Eigen::VectorXd::Zero(x0.size()) : v0;
  cloth_ = std::make_unique<ClothSubsystem>(*system_, std::move(model), x0, v);
}

int Scene::add_fixed_obstacle(const ShapeGeometry& shape, const Pose& X_WS) {
  if (finalised_) throw InvalidInput("scene", {{"obstacle", "added late", "add obstacles before initial_state()"}});
  PosedObstacle check(shape, X_WS);
  SimTK::MobilizedBody::Weld body(matter_->Ground(), to_simtk_transform(X_WS), obstacle_body(),
                                  SimTK::Transform());
  return cloth_->add_obstacle({shape, body.getMobilizedBodyIndex(), Pose{}});
}

int Scene::add_moving_obstacle(const ShapeGeometry& shape, const Pose& X_WS,
                               const Eigen::Vector3d& velocity) {
  if (finalised_) throw InvalidInput("scene", {{"obstacle", "added late", "add obstacles before initial_state()"}});
  PosedObstacle check(shape, X_WS, velocity);
  // Inboard frame: the orientation at the start; q is the translation of the body origin.
  Pose R_only = X_WS;
  R_only.p_WS.setZero();
  SimTK::MobilizedBody::Translation body(matter_->Ground(), to_simtk_transform(R_only), obstacle_body(),
                                         SimTK::Transform());
  // q is expressed in the inboard frame F (= rotated by R_WS): q(t) = R^T (p0 + v t).
  SimTK::Motion::Custom(body, new LinearMotion(X_WS.R_WS.transpose() * X_WS.p_WS,
                                               X_WS.R_WS.transpose() * velocity));
  return cloth_->add_obstacle({shape, body.getMobilizedBodyIndex(), Pose{}});
}

int Scene::attach_obstacle(const ShapeGeometry& shape, SimTK::MobilizedBodyIndex body,
                           const Pose& X_BS) {
  if (finalised_) throw InvalidInput("scene", {{"obstacle", "added late", "add obstacles before initial_state()"}});
  return cloth_->add_obstacle({shape, body, X_BS});
}

SimTK::State Scene::initial_state() {
  finalised_ = true;
  SimTK::State s = system_->realizeTopology();
  system_->realizeModel(s);
  s.setTime(0.0);
  system_->prescribe(s);
  system_->realize(s, SimTK::Stage::Velocity);
  return s;
}

}  // namespace fabricdrape
