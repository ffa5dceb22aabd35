#include "fabricdrape/sim/articulated_body.hpp"

#include <cmath>
#include <map>

namespace fabricdrape {
namespace {

// Obstacle segments are prescribed, so their inertia never matters (as in scene.cpp).
SimTK::Body::Rigid segment_body() {
  return SimTK::Body::Rigid(SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::Inertia(1.0)));
}

SimTK::Transform translation(const Eigen::Vector3d& p) {
  return SimTK::Transform(SimTK::Vec3(p[0], p[1], p[2]));
}

}  // namespace

std::vector<Violation> check_articulated_body(const ArticulatedBodySpec& spec) {
  ViolationList vl("articulated body '" + spec.name + "'");
  auto add_all = [&](const std::vector<Violation>& v) {
    for (const Violation& x : v) vl.add(x.field, x.value, x.rule);
  };
  add_all(check_pose(spec.X_WR, "X_WR"));
  if (spec.segments.empty()) vl.add("segments", "0 segments", "must have at least one (the root)");
  std::map<std::string, size_t> index;  // name -> position, of the segments seen so far
  int roots = 0;
  for (size_t k = 0; k < spec.segments.size(); ++k) {
    const ArticulatedSegment& s = spec.segments[k];
    const std::string f = "segments[" + std::to_string(k) + "]";
    if (s.name.empty()) vl.add(f + ".name", "\"\"", "must be a non-empty name");
    else if (index.count(s.name))
      vl.add(f + ".name", "\"" + s.name + "\"",
             "must be unique (also segments[" + std::to_string(index[s.name]) + "])");
    if (s.parent.empty()) {
      if (++roots > 1) vl.add(f + ".parent", "\"\" (segment \"" + s.name + "\")", "only one segment may be the root");
      if (!s.motion.empty())
        vl.add(f + ".motion", std::to_string(s.motion.size()) + " keyframes (root \"" + s.name + "\")",
               "must be empty: the root is welded to the ground, place it with X_WR");
    } else if (!index.count(s.parent)) {
      bool later = false;
      for (size_t j = k + 1; j < spec.segments.size(); ++j) later |= spec.segments[j].name == s.parent;
      vl.add(f + ".parent", "\"" + s.parent + "\" (segment \"" + s.name + "\")",
             later ? "a parent must come before its children in segments"
                   : "unknown parent: must name another segment");
    } else if (s.parent == s.name) {
      vl.add(f + ".parent", "\"" + s.parent + "\"", "a segment cannot be its own parent");
    }
    for (int i = 0; i < 3; ++i)
      if (!std::isfinite(s.joint_m(i)))
        vl.add(f + ".joint_m[" + std::to_string(i) + "]", format_number(s.joint_m(i)) + " m",
               "must be a finite number");
    add_all(check_shape(s.shape, f + ".shape"));
    add_all(check_pose(s.X_SG, f + ".X_SG"));
    if (!s.motion.empty()) add_all(check_keyframes(s.motion, f + ".motion"));
    if (!s.name.empty() && !index.count(s.name)) index[s.name] = k;
  }
  if (!spec.segments.empty() && roots == 0)
    vl.add("segments", "no segment with parent \"\"", "exactly one segment must be the root");
  return vl.violations();
}

ArticulatedBody add_articulated_body(Scene& scene, const ArticulatedBodySpec& spec) {
  const std::vector<Violation> v = check_articulated_body(spec);
  if (!v.empty()) throw InvalidInput("articulated body '" + spec.name + "'", v);
  if (scene.finalised())
    throw InvalidInput("scene", {{"articulated body '" + spec.name + "'", "added late",
                                  "add obstacles before initial_state()"}});
  SimTK::SimbodyMatterSubsystem& matter = scene.matter();
  ArticulatedBody out;
  std::map<std::string, size_t> index;
  for (size_t k = 0; k < spec.segments.size(); ++k) {
    const ArticulatedSegment& s = spec.segments[k];
    SimTK::MobilizedBodyIndex b;
    if (s.parent.empty()) {
      // X_G,S_root = X_WR * Translation(joint_root).
      SimTK::MobilizedBody::Weld weld(matter.Ground(), to_simtk_transform(spec.X_WR) * translation(s.joint_m),
                                      segment_body(), SimTK::Transform());
      b = weld.getMobilizedBodyIndex();
    } else {
      const size_t p = index.at(s.parent);
      SimTK::MobilizedBody& parent = matter.updMobilizedBody(out.bodies[p]);
      // F: at the child's joint centre, axes of the parent segment frame; M = child frame.
      SimTK::MobilizedBody::Gimbal joint(parent, translation(s.joint_m - spec.segments[p].joint_m),
                                         segment_body(), SimTK::Transform());
      // Always prescribed (a held pose is a one-keyframe table): a free Gimbal would be
      // pushed around by the cloth's reactions.
      std::vector<JointKeyframe> keys = s.motion.empty() ? std::vector<JointKeyframe>{JointKeyframe{}} : s.motion;
      SimTK::Motion::Custom(joint, new KeyframedJointMotion(JointMotionTable(
                                       std::move(keys), "articulated body '" + spec.name + "', segment " + s.name)));
      b = joint.getMobilizedBodyIndex();
    }
    index[s.name] = k;
    out.segment_names.push_back(s.name);
    out.bodies.push_back(b);
    out.obstacle_indices.push_back(scene.attach_obstacle(s.shape, b, s.X_SG));
  }
  return out;
}

std::vector<Pose> articulated_shape_poses(Scene& scene, const ArticulatedBody& body, double t_s) {
  if (!std::isfinite(t_s))
    throw InvalidInput("articulated_shape_poses", {{"t_s", format_number(t_s) + " s", "must be a finite number"}});
  SimTK::State s = scene.initial_state();
  s.setTime(t_s);
  scene.system().prescribe(s);
  scene.system().realize(s, SimTK::Stage::Velocity);
  const std::vector<PosedObstacle> posed = scene.cloth().posed_obstacles(s);
  std::vector<Pose> out;
  out.reserve(body.obstacle_indices.size());
  for (int i : body.obstacle_indices) out.push_back(posed.at(static_cast<size_t>(i)).pose());
  return out;
}

}  // namespace fabricdrape
