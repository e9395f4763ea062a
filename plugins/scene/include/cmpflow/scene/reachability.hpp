// Can the executing (LEFT) arm put its gripper at p pointing straight down? A simple kinematic
// check, kept behind this one function so that the Baxter plugin's IK can replace it: pointing
// down puts the w1 joint 0.36 m straight above the grasp point (gripper 0.13 m + the last link
// 0.2295 m); s1 sits 0.069 m from the s0 axis at the height of 0.40 m, turned by s0 within its
// limits; the point is reachable when the w1 joint is between `min_reach` and `max_fraction` of
// the s1-w1 chain length (0.745 m) from s1. Numbers from baxter-arm.md (DH table, mount pose).
#pragma once

#include <Eigen/Core>

#include "cmpflow/types/reach_map.hpp"

namespace cmpflow::scene {

struct ReachModel {
  Eigen::Vector2d s0_axis{0.0640, 0.2590};     // s0 joint, base frame (left arm)
  double s1_height = 0.4000;                   // s1 joint height
  double shoulder_offset = 0.069;              // s0 axis -> s1 joint
  double mount_yaw = 0.7854;                   // left mount yaw (rad)
  double s0_limit = 1.70167993878;             // |s0| (rad)
  double chain = 0.3709 + 0.3744;              // s1 -> e1 -> w1, offsets included (m)
  double wrist_above_grasp = 0.13 + 0.229525;  // w1 above the grasp point when pointing down
  double max_fraction = 0.97;                  // stay off the stretched-arm singularity
  double min_reach = 0.25;                     // elbow folding limit (m)
};

// True when p (a grasp point in the base frame) is reachable top-down by the left arm.
bool reachable_top_down(const Eigen::Vector3d& p, const ReachModel& model = ReachModel());
// The same question asked of the executing robot's own reach map when one is given (e.g.
// baxter.ReachMap, by IK), else of the kinematic model: what the sampler and the planner ask.
bool reachable_top_down(const Eigen::Vector3d& p, const ReachModel& model,
                        const common::ReachMap* map);

}  // namespace cmpflow::scene
