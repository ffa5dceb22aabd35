// A drape scene: a Simbody MultibodySystem holding the obstacle bodies and the cloth as a
// force subsystem. A CAD program can build the same thing itself from ClothSubsystem and its
// own MobilizedBodies; Scene is the convenient form for fixed and steadily moving obstacles.
#pragma once

#include <Simbody.h>

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "fabricdrape/sim/cloth_subsystem.hpp"

namespace fabricdrape {

/// The Simbody transform of a Pose (same rotation and origin, m).
SimTK::Transform to_simtk_transform(const Pose& X);

class Scene {
 public:
  /// The cloth starts at positions x0 (3 #V, m) with velocities v0 (3 #V, m/s; zero if empty).
  Scene(std::shared_ptr<const ClothModel> model, const Eigen::VectorXd& x0_m,
        const Eigen::VectorXd& v0_m_s = Eigen::VectorXd());
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  /// An obstacle welded to the ground at pose X_WS. Returns its index.
  int add_fixed_obstacle(const ShapeGeometry& shape, const Pose& X_WS);
  /// An obstacle translating at constant `velocity_m_s` from pose X_WS at t = 0 (prescribed
  /// motion of a Translation mobilizer). Returns its index.
  int add_moving_obstacle(const ShapeGeometry& shape, const Pose& X_WS,
                          const Eigen::Vector3d& velocity_m_s);
  /// An obstacle carried by a mobilized body the caller added to matter() (e.g. a segment
  /// of an articulated body, articulated_body.hpp), at pose X_BS in that body's frame.
  /// Returns its index. Throws InvalidInput after initial_state() or for a bad shape/pose.
  int attach_obstacle(const ShapeGeometry& shape, SimTK::MobilizedBodyIndex body, const Pose& X_BS);

  SimTK::MultibodySystem& system() { return *system_; }
  const SimTK::MultibodySystem& system() const { return *system_; }
  SimTK::SimbodyMatterSubsystem& matter() { return *matter_; }
  const ClothSubsystem& cloth() const { return *cloth_; }
  /// ClothSubsystem::set_threads (1 or 2).
  void set_threads(int threads) { cloth_->set_threads(threads); }
  const ClothModel& model() const { return cloth_->model(); }
  /// True once initial_state() was called: no obstacle may be added any more.
  bool finalised() const { return finalised_; }
  int num_obstacles() const { return static_cast<int>(cloth_->obstacles().size()); }

  /// Finalises the system (no obstacle may be added afterwards) and returns the initial
  /// State at t = 0, with prescribed motions applied and realized to Velocity.
  SimTK::State initial_state();

 private:
  std::unique_ptr<SimTK::MultibodySystem> system_;
  std::unique_ptr<SimTK::SimbodyMatterSubsystem> matter_;
  std::unique_ptr<ClothSubsystem> cloth_;
  bool finalised_ = false;
};

}  // namespace fabricdrape
