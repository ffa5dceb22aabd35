// An articulated obstacle body (a posable mannequin, a robot arm): a tree of rigid segments
// in a Scene, the root welded to the ground at a pose, every other segment on a 3-angle
// Gimbal joint at its joint centre whose angles follow a prescribed keyframe table
// (joint_motion.hpp). Each segment carries one obstacle shape, bound to its Simbody body,
// so contact and friction follow the moving segments (ClothSubsystem::posed_obstacles poses
// each obstacle from its body, position and rigid velocity) and the cloth's reactions act on
// the segments.
//
// Frames. The body's reference frame R is the frame the segments are described in at the
// rest pose (all angles 0): for a generated mannequin the mannequin's own frame (m, +Y up,
// feet at y = 0, facing +Z, its left on +x). X_WR places R in the world. Segment k's frame
// S_k has its origin at the segment's joint centre joint_m (given in R) and, at the rest
// pose, the axes of R. Its shape is given in S_k (at pose X_SG in S_k, identity by default).
//
// Angle convention (radians; degrees only at the Python boundary). The joint of segment c
// with parent p rotates S_c relative to the parent-fixed frame F_c (origin at c's joint
// centre, axes of S_p) by Simbody's Gimbal, a body-fixed X-Y-Z Euler sequence:
//   R_FS(q) = Rx(q0) Ry(q1) Rz(q2),
// i.e. first about F's x axis, then about the once-rotated y, then the twice-rotated z
// (Simbody, MobilizedBody::Gimbal). So, composed down the tree,
//   X_W,S_c = X_W,S_p * Translation(joint_c - joint_p) * Rotation(R_FS(q_c)).
// For a mannequin (x = its left, y = up, z = forward) a positive q2 turns a segment about
// the forward axis, counter-clockwise seen from the front: it raises the LEFT arm sideways
// and lowers the right one. Gimbal's angle rates are singular at q1 = +-90 deg only for
// recovering rates from an angular velocity; a prescribed motion never does that, so any
// finite angle is accepted.
#pragma once

#include <Simbody.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fabricdrape/sim/joint_motion.hpp"
#include "fabricdrape/sim/scene.hpp"

namespace fabricdrape {

/// One rigid segment of an articulated body.
struct ArticulatedSegment {
  std::string name;              ///< unique, non-empty
  std::string parent;            ///< name of an EARLIER segment; "" for the (single) root
  Eigen::Vector3d joint_m = Eigen::Vector3d::Zero();  ///< joint centre = frame origin, in R, m
  ShapeGeometry shape = Sphere{0.0};  ///< contact shape, in the segment frame (m)
  Pose X_SG;                     ///< shape frame in the segment frame (default identity)
  /// Prescribed joint angles over time (JointMotionTable); empty = held at 0 (rest pose);
  /// one keyframe = held at that pose. Must be empty for the root (it is welded: use X_WR).
  std::vector<JointKeyframe> motion;
};

/// An articulated body: the pose of its reference frame and its segments (root first is
/// not required, but every parent must come before its children).
struct ArticulatedBodySpec {
  std::string name = "articulated body";   ///< for messages
  Pose X_WR;                               ///< reference frame R in the world
  std::vector<ArticulatedSegment> segments;
};

/// What add_articulated_body added, index k = spec.segments[k].
struct ArticulatedBody {
  std::vector<std::string> segment_names;
  std::vector<int> obstacle_indices;                 ///< into Scene obstacles / Drape::obstacles()
  std::vector<SimTK::MobilizedBodyIndex> bodies;     ///< the segments' Simbody bodies
};

/// Checks a spec: at least one segment; names non-empty and unique; exactly one root;
/// every other parent names an earlier segment ("unknown parent" / "must come before");
/// joint centres finite; shapes (check_shape) and poses (check_pose) valid; no motion on the
/// root; keyframe tables valid (check_keyframes). Empty when valid; fields are named
/// "segments[k].<field>" (with the segment's name in the value where it helps).
std::vector<Violation> check_articulated_body(const ArticulatedBodySpec& spec);

/// Adds the body's segments to `scene` (before Scene::initial_state()): root Weld, a Gimbal
/// with a KeyframedJointMotion per other segment, one obstacle per segment. Throws
/// InvalidInput listing every violation of check_articulated_body, or if the scene is
/// already finalised.
ArticulatedBody add_articulated_body(Scene& scene, const ArticulatedBodySpec& spec);

/// World poses of the body's segment shapes at time `t_s` (index as body.segment_names), read
/// from a Simbody State of `scene` with the prescribed joint angles of t_s applied (so what
/// the cloth's contact sees, without integrating anything). Calls scene.initial_state(): the
/// scene is finalised afterwards. Throws InvalidInput for a non-finite t_s.
std::vector<Pose> articulated_shape_poses(Scene& scene, const ArticulatedBody& body, double t_s);

}  // namespace fabricdrape
