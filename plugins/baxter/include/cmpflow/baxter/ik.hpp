// Inverse kinematics of one 7-DOF arm: damped least squares (Levenberg-Marquardt with the
// error-dependent damping of Sugihara 2011, lambda = e'We + lambda_bar), joint limits by clamping
// every iteration, a null-space pull toward a rest pose (Liegeois 1977), and random restarts when
// an attempt stalls (the "KDL-RR" remedy of Beeson & Ames 2015). Targets are either a full pose or
// a position plus the tool's approach axis (z of the tool frame; "gripper pointing down"), the
// latter leaving the rotation about that axis free. Fixed-size Eigen throughout: no allocation per
// solve. Solving is const and deterministic (restart samples come from options().seed), so one
// solver may serve many threads.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "cmpflow/baxter/kinematics.hpp"

namespace cmpflow::baxter {

struct IkOptions {
  double position_tolerance = 1e-5;     // m, on the norm of the position error
  double orientation_tolerance = 1e-5;  // rad, on the rotation angle (or the axis angle)
  double orientation_weight = 0.3;      // m per rad when weighting the error in the step
  double damping = 1e-6;                // lambda_bar, keeps the step bounded at singularities
  double max_step = 0.5;              // rad: a step whose largest joint change exceeds it is scaled
  double null_space_gain = 0.05;      // fraction of (rest - q) pulled per iteration, in null space
  double null_space_fade = 0.01;      // m: the pull scales with min(1, |weighted error| / this)
  int max_iterations = 40;            // per attempt before the attempt counts as stalled
  int max_attempts = 200;             // the seed, then random restarts uniform within limits
  JointVector rest = neutral_pose();  // rest pose for the null-space term
  std::uint64_t seed = 0x5eedULL;     // restart sample sequence
};

struct IkResult {
  bool ok = false;
  JointVector q = JointVector::Zero();  // the best configuration found, always within limits
  double position_error = 0.0;          // m
  double orientation_error = 0.0;       // rad
  int iterations = 0;                   // over all attempts
  int attempts = 0;
};

// The tool orientation with its z axis pointing straight down (-z of the base) and its x axis at
// `yaw` about the base's z (x = (cos yaw, sin yaw, 0)).
Eigen::Matrix3d top_down_rotation(double yaw);

class IkSolver {
 public:
  explicit IkSolver(ArmChain chain, IkOptions options = {});

  // Position and full orientation of the tool frame.
  IkResult solve(const Eigen::Isometry3d& target, const JointVector& seed) const;
  // Position of the tool frame, with its z axis along `approach` (unit); rotation about it free.
  IkResult solve_axis(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                      const JointVector& seed) const;

  // Position + approach-axis targets along a path, each seeded with the previous solution (the
  // first with `seed`). Stops at the first waypoint without a solution; the results so far are
  // returned, the last one with ok == false.
  std::vector<IkResult> solve_path(const std::vector<Eigen::Vector3d>& positions,
                                   const Eigen::Vector3d& approach, const JointVector& seed) const;

  const ArmChain& chain() const { return chain_; }
  const IkOptions& options() const { return options_; }

 private:
  template <int Rows>
  IkResult run(const Eigen::Isometry3d& target, const JointVector& seed) const;

  ArmChain chain_;
  IkOptions options_;
};

}  // namespace cmpflow::baxter
