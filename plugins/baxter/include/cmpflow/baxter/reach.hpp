// Top-down reachability of the left arm, for scene sampling: can the gripper's tool frame
// (left_gripper, between the fingertips) reach a point with the gripper pointing straight down,
// at any rotation about the vertical? Decided by the plugin's IK, so a scene the sampler accepts is
// a scene the executor can reach. Self-collision and collisions with the table are not checked.
#pragma once

#include <Eigen/Core>

#include "cmpflow/baxter/ik.hpp"

namespace cmpflow::baxter {

class TopDownReach {
 public:
  // IK options for reachability: the executor's tolerances, fewer restarts (an unreachable point
  // costs max_attempts * max_iterations iterations, about 1 us each).
  static IkOptions default_options();

  explicit TopDownReach(ArmChain chain, IkOptions options = default_options());

  // The IK solution reaching p top-down, seeded at `seed` (Rethink's neutral pose by default).
  IkResult solve(const Eigen::Vector3d& p, const JointVector& seed = neutral_pose()) const;
  // p is reachable top-down and, when lift > 0, so is p + lift * z (the grasp's lift).
  bool reachable(const Eigen::Vector3d& p, double lift = 0.0) const;

  const IkSolver& ik() const { return ik_; }

 private:
  IkSolver ik_;
};

// The same question on the plugin's shipped URDF (default_urdf_path()); p is in Baxter's base frame
// (x forward, y left, z up, metres). Thread-safe; the model is loaded on first use (throws
// cmpflow::Error if the URDF cannot be read).
bool reachable_top_down(const Eigen::Vector3d& p, double lift = 0.0);

}  // namespace cmpflow::baxter
