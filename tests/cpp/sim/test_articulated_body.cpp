// Tests of the articulated obstacle body: forward kinematics of the prescribed joints
// against an independent composition of Eigen rotations (1e-9), the joint motion as seen
// through Simbody's State is C1 (q' = u against finite differences of q over time), a small
// cloth patch resting on a forearm is carried up with it when the elbow turns, and bad specs
// are refused with every violation named.
#include "fabricdrape/sim/articulated_body.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <limits>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/sim/drape.hpp"
#include "support/seed_fabrics.hpp"

using namespace fabricdrape;

namespace {

constexpr double kDeg = M_PI / 180.0;

std::shared_ptr<ClothModel> small_cloth(int n, double size) {
  return std::make_shared<ClothModel>(make_rectangle(size, size, n, n),
                                      std::vector<Fabric>{Fabric(test::seed_table1())});
}

Eigen::VectorXd flat(const ClothModel& model, const Eigen::Vector3d& centre) {
  const Eigen::MatrixX3d X = horizontal_sheet(model.mesh().pattern_uv_m(), centre.y());
  Eigen::VectorXd x(3 * X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    x.segment<3>(3 * i) = X.row(i).transpose() + Eigen::Vector3d(centre.x(), 0, centre.z());
  return x;
}

Pose pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Pose X;
  X.R_WS = R;
  X.p_WS = p;
  return X;
}

Pose compose(const Pose& a, const Pose& b) { return pose(a.R_WS * b.R_WS, a.R_WS * b.p_WS + a.p_WS); }

// The test's own forward kinematics: body-fixed X-Y-Z, R = Rx(q0) Ry(q1) Rz(q2).
Eigen::Matrix3d xyz(const Eigen::Vector3d& q) {
  return (Eigen::AngleAxisd(q(0), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(q(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(q(2), Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

// The test's own smoothstep interpolation of a keyframe table.
Eigen::Vector3d smooth(const std::vector<JointKeyframe>& k, double t) {
  if (t <= k.front().t_s) return k.front().angles_rad;
  if (t >= k.back().t_s) return k.back().angles_rad;
  size_t i = 0;
  while (k[i + 1].t_s <= t) ++i;
  const double u = (t - k[i].t_s) / (k[i + 1].t_s - k[i].t_s);
  return k[i].angles_rad + (k[i + 1].angles_rad - k[i].angles_rad) * (u * u * (3 - 2 * u));
}

ArticulatedBodySpec arm_chain() {
  ArticulatedBodySpec spec;
  spec.name = "test arm";
  spec.X_WR = pose(Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                   Eigen::Vector3d(0.1, 0.2, -0.3));
  ArticulatedSegment root{"pelvis", "", Eigen::Vector3d(0, 0.9, 0), Sphere{0.1}, Pose{}, {}};
  ArticulatedSegment upper{"upper_arm", "pelvis", Eigen::Vector3d(0.2, 1.4, 0), Capsule{0.04, 0.12},
                           pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                Eigen::Vector3d(0.05, -0.12, 0)),
                           {{0.0, Eigen::Vector3d(0, 0, 0)},
                            {0.5, Eigen::Vector3d(0.3, -0.2, 0.9)},
                            {1.0, Eigen::Vector3d(0.1, 0.4, 1.2)}}};
  ArticulatedSegment fore{"forearm", "upper_arm", Eigen::Vector3d(0.35, 1.15, 0.02), Box{Eigen::Vector3d(0.1, 0.03, 0.03)},
                          pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0, 0)),
                          {{0.2, Eigen::Vector3d(0, 0, 0)}, {0.8, Eigen::Vector3d(0.5, 0.1, -0.7)}}};
  spec.segments = {root, upper, fore};
  return spec;
}

// World poses of the segment frames at time t, by the test's own kinematics.
std::vector<Pose> expected_frames(const ArticulatedBodySpec& spec, double t) {
  std::vector<Pose> X(spec.segments.size());
  X[0] = compose(spec.X_WR, pose(Eigen::Matrix3d::Identity(), spec.segments[0].joint_m));
  for (size_t k = 1; k < spec.segments.size(); ++k) {
    const ArticulatedSegment& s = spec.segments[k];
    const size_t p = k - 1;  // a chain in this test
    X[k] = compose(X[p], pose(xyz(smooth(s.motion, t)), s.joint_m - spec.segments[p].joint_m));
  }
  return X;
}

}  // namespace

TEST(ArticulatedBody, PrescribedAnglesPutEachShapeWhereForwardKinematicsSays) {
  auto model = small_cloth(3, 0.1);
  Scene scene(model, flat(*model, Eigen::Vector3d(0, 3.0, 0)));  // far from the body
  const ArticulatedBodySpec spec = arm_chain();
  const ArticulatedBody body = add_articulated_body(scene, spec);
  ASSERT_EQ(body.obstacle_indices.size(), 3u);
  SimTK::State s = scene.initial_state();
  double worst_p = 0, worst_R = 0, worst_v = 0, worst_w = 0;
  for (double t : {0.0, 0.13, 0.37, 0.5, 0.71, 0.95, 1.6}) {
    auto posed_at = [&](double tt) {
      s.setTime(tt);
      scene.system().prescribe(s);
      scene.system().realize(s, SimTK::Stage::Velocity);
      return scene.cloth().posed_obstacles(s);
    };
    const std::vector<PosedObstacle> posed = posed_at(t);
    const std::vector<Pose> frames = expected_frames(spec, t);
    const double h = 1e-6;
    const std::vector<PosedObstacle> plus = posed_at(t + h), minus = posed_at(t - h);
    for (size_t k = 0; k < 3; ++k) {
      const Pose want = compose(frames[k], spec.segments[k].X_SG);
      const Pose& got = posed[body.obstacle_indices[k]].pose();
      worst_p = std::max(worst_p, (got.p_WS - want.p_WS).cwiseAbs().maxCoeff());
      worst_R = std::max(worst_R, (got.R_WS - want.R_WS).cwiseAbs().maxCoeff());
      // Rigid velocity of the shape (what friction and contact damping use) against finite
      // differences of the pose over time: v = dp/dt, [w]x = dR/dt R^T.
      const int i = body.obstacle_indices[k];
      const Eigen::Vector3d v_fd = (plus[i].pose().p_WS - minus[i].pose().p_WS) / (2 * h);
      const Eigen::Matrix3d W = (plus[i].pose().R_WS - minus[i].pose().R_WS) / (2 * h) * got.R_WS.transpose();
      const Eigen::Vector3d w_fd(W(2, 1), W(0, 2), W(1, 0));
      worst_v = std::max(worst_v, (posed[i].linear_velocity_m_s() - v_fd).cwiseAbs().maxCoeff());
      worst_w = std::max(worst_w, (posed[i].angular_velocity_rad_s() - w_fd).cwiseAbs().maxCoeff());
    }
  }
  std::printf("FK: max |dp| %.3g m, max |dR| %.3g; velocity vs FD: %.3g m/s, %.3g rad/s\n", worst_p,
              worst_R, worst_v, worst_w);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_R, 1e-9);
  // Speeds are O(1) m/s and rad/s; central differences with h = 1e-6 s are good to ~1e-6.
  EXPECT_LT(worst_v, 1e-5);
  EXPECT_LT(worst_w, 1e-5);
}

TEST(ArticulatedBody, JointMotionInTheStateIsC1) {
  auto model = small_cloth(3, 0.1);
  Scene scene(model, flat(*model, Eigen::Vector3d(0, 3.0, 0)));
  const ArticulatedBodySpec spec = arm_chain();
  const ArticulatedBody body = add_articulated_body(scene, spec);
  SimTK::State s = scene.initial_state();
  const SimTK::MobilizedBody& upper = scene.matter().getMobilizedBody(body.bodies[1]);
  auto qu = [&](double t, SimTK::Vector& q, SimTK::Vector& u) {
    s.setTime(t);
    scene.system().prescribe(s);
    scene.system().realize(s, SimTK::Stage::Velocity);
    q = upper.getQAsVector(s);
    u = upper.getUAsVector(s);
  };
  SimTK::Vector q, u, qp, up, qm, um;
  const double h = 1e-6;
  double worst = 0, jump = 0;
  for (double t = 0.003; t < 1.2; t += 0.0111) {
    qu(t, q, u);
    qu(t + h, qp, up);
    qu(t - h, qm, um);
    for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs((qp[i] - qm[i]) / (2 * h) - u[i]));
  }
  for (double tk : {0.0, 0.5, 1.0}) {  // u on both sides of each keyframe
    qu(tk - 1e-9, qm, um);
    qu(tk + 1e-9, qp, up);
    for (int i = 0; i < 3; ++i) jump = std::max(jump, std::abs(up[i] - um[i]));
  }
  std::printf("C1: max |FD(q) - u| %.3g rad/s, max |u+ - u-| at keyframes %.3g rad/s\n", worst, jump);
  EXPECT_LT(worst, 1e-6);  // rates up to ~3.6 rad/s
  EXPECT_LT(jump, 1e-6);
}

TEST(ArticulatedBody, ClothPatchOnARaisedForearmFollowsIt) {
  // A 5 x 5 node, 4 cm patch rests on a flat forearm (a box 0.5 m long whose top is at
  // y = 0.02 m, the elbow at the origin). It settles for 0.3 s; then the elbow raises the
  // forearm by 10 deg about z (smoothstep over 0.5 s: the patch's point rises ~6.9 cm with
  // a peak acceleration ~1.6 m/s^2) and holds until 1.0 s. The patch must stay on the
  // forearm's top (every node 0 < phi < 2 mm: the contact offset is 0.5 mm plus the
  // barrier's 1 mm support) and be carried as a rigid passenger: its nodes at the end
  // where the forearm's motion takes their settled positions, within 3 mm (friction of
  // the smoothed Coulomb kind creeps a little on a 10 deg slope).
  auto model = small_cloth(5, 0.04);
  const double top = 0.02;
  const Eigen::Vector3d at(0.40, top + 1.2e-3, 0.0);
  Scene scene(model, flat(*model, at));
  ArticulatedBodySpec spec;
  spec.name = "forearm rig";
  const std::vector<JointKeyframe> raise{{0.3, Eigen::Vector3d::Zero()},
                                         {0.8, Eigen::Vector3d(0, 0, 10 * kDeg)}};
  spec.segments = {
      {"upper_arm", "", Eigen::Vector3d(0, 0, 0), Sphere{0.03}, pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.1, 0, 0)), {}},
      {"forearm", "upper_arm", Eigen::Vector3d(0, 0, 0), Box{Eigen::Vector3d(0.25, top, 0.06)},
       pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0)), raise}};
  const ArticulatedBody body = add_articulated_body(scene, spec);
  Drape drape(scene);
  const auto wall0 = std::chrono::steady_clock::now();
  drape.advance_to(0.3);
  const Eigen::VectorXd settled = drape.x();
  double worst_gap_hi = 0, worst_gap_lo = 1;
  for (int k = 1; k <= 14; ++k) {
    drape.advance_to(0.3 + 0.05 * k);
    const PosedObstacle& fa = drape.obstacles()[body.obstacle_indices[1]];
    for (int i = 0; i < model->num_nodes(); ++i) {
      const double phi = fa.distance_m(drape.x().segment<3>(3 * i));
      worst_gap_hi = std::max(worst_gap_hi, phi);
      worst_gap_lo = std::min(worst_gap_lo, phi);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // Rigid carry: the elbow is at the origin, so the forearm's motion is the rotation Rz(10).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  double worst_carry = 0, rise = 0;
  for (int i = 0; i < model->num_nodes(); ++i) {
    const Eigen::Vector3d want = R * settled.segment<3>(3 * i);
    worst_carry = std::max(worst_carry, (drape.x().segment<3>(3 * i) - want).norm());
    rise += (drape.x()(3 * i + 1) - settled(3 * i + 1)) / model->num_nodes();
  }
  const IntegratorStats st = drape.stats();
  std::printf("patch on forearm: mean rise %.4f m, max carry error %.3g m, gap %.3g..%.3g m; "
              "%ld steps, %.2f s wall\n", rise, worst_carry, worst_gap_lo, worst_gap_hi, st.steps, wall);
  EXPECT_GT(rise, 0.06);  // 0.4 m * sin(10 deg) = 0.069 m
  EXPECT_GT(worst_gap_lo, 0.0);
  EXPECT_LT(worst_gap_hi, 2e-3);
  EXPECT_LT(worst_carry, 3e-3);
}

TEST(ArticulatedBody, BadSpecsAreRefusedWithEveryViolation) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ArticulatedBodySpec spec = arm_chain();
  spec.segments[0].motion = {{0.0, Eigen::Vector3d::Zero()}};      // motion on the root
  spec.segments[1].parent = "torso";                                // unknown parent
  spec.segments[2].motion = {{0.5, Eigen::Vector3d(0, nan, 0)}, {0.4, Eigen::Vector3d::Zero()}};
  spec.segments[2].joint_m(0) = nan;
  spec.segments.push_back(spec.segments[2]);                        // duplicate name
  spec.segments.back().motion.clear();
  spec.segments.back().joint_m.setZero();
  spec.segments.back().shape = Sphere{-1.0};
  const std::vector<Violation> v = check_articulated_body(spec);
  std::string all;
  for (const Violation& x : v) all += x.message() + "\n";
  EXPECT_NE(all.find("segments[0].motion"), std::string::npos) << all;
  EXPECT_NE(all.find("unknown parent"), std::string::npos) << all;
  EXPECT_NE(all.find("\"torso\""), std::string::npos) << all;
  EXPECT_NE(all.find("segments[2].motion[0].angles_rad[1]"), std::string::npos) << all;
  EXPECT_NE(all.find("segments[2].motion[1].t_s"), std::string::npos) << all;
  EXPECT_NE(all.find("segments[2].joint_m[0]"), std::string::npos) << all;
  EXPECT_NE(all.find("segments[3].name"), std::string::npos) << all;
  EXPECT_NE(all.find("segments[3].shape.radius_m"), std::string::npos) << all;
  EXPECT_EQ(v.size(), 7u) << all;

  auto model = small_cloth(3, 0.1);
  Scene scene(model, flat(*model, Eigen::Vector3d(0, 3.0, 0)));
  EXPECT_THROW(add_articulated_body(scene, spec), InvalidInput);
  ArticulatedBodySpec order = arm_chain();
  std::swap(order.segments[1], order.segments[2]);  // child before its parent
  const std::vector<Violation> o = check_articulated_body(order);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_NE(o[0].rule.find("must come before"), std::string::npos) << o[0].message();
  scene.initial_state();
  try {
    add_articulated_body(scene, arm_chain());
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("before initial_state"), std::string::npos) << e.what();
  }
}
