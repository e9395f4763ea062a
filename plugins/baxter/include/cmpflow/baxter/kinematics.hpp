// A serial chain of exactly seven revolute joints (one Baxter arm) read from a RobotModel, with
// forward kinematics and the geometric Jacobian, written for the IK inner loop: fixed-size Eigen,
// no allocation, fixed joints folded into the constant transforms between joints.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

#include "cmpflow/baxter/model.hpp"

namespace cmpflow::baxter {

inline constexpr int kArmDof = 7;
using JointVector = Eigen::Matrix<double, kArmDof, 1>;
using Jacobian = Eigen::Matrix<double, 6, kArmDof>;  // rows: linear velocity, angular velocity

// Rethink's `move_to_neutral()` pose [s0 s1 e0 e1 w0 w1 w2].
JointVector neutral_pose();

// Names of the tool frames the plugin uses (the left arm of plugins/baxter/urdf/baxter.urdf).
inline constexpr const char* kBaseLink = "base";
inline constexpr const char* kHandLink = "left_hand";
inline constexpr const char* kGripperLink =
    "left_gripper";  // between the fingertips, hand + 0.1577

class ArmChain {
 public:
  // The joints on the path base_link -> tip_link must be exactly seven revolute joints plus any
  // number of fixed ones; anything else throws cmpflow::Error naming what was found.
  static ArmChain from_model(const RobotModel& model, const std::string& base_link = kBaseLink,
                             const std::string& tip_link = kGripperLink);

  // The tip frame in the base frame.
  Eigen::Isometry3d fk(const JointVector& q) const;
  // The tip frame and the geometric Jacobian of the tip origin, both in the base frame.
  void fk_jacobian(const JointVector& q, Eigen::Isometry3d& tip, Jacobian& jacobian) const;
  // Frame i (0..6) = child link of joint i; frame 7 = the tip. For drawing and collision checks.
  std::array<Eigen::Isometry3d, kArmDof + 1> frames(const JointVector& q) const;

  const std::string& base_link() const { return base_link_; }
  const std::string& tip_link() const { return tip_link_; }
  const std::array<std::string, kArmDof>& joint_names() const { return joint_names_; }
  const JointVector& lower() const { return lower_; }
  const JointVector& upper() const { return upper_; }
  const JointVector& velocity_limit() const { return velocity_; }
  const JointVector& effort_limit() const { return effort_; }
  const JointVector& damping() const { return damping_; }
  JointVector mid_range() const { return 0.5 * (lower_ + upper_); }
  JointVector clamp(const JointVector& q) const { return q.cwiseMax(lower_).cwiseMin(upper_); }
  bool within_limits(const JointVector& q, double tol = 0.0) const;

  // Constant transforms: before_[i] takes the (axis-aligned) frame of joint i-1 to that of joint i
  // (before_[0] from the base); after_ takes joint 6's aligned frame to the tip. Aligned frames
  // have the joint axis on z; unalign_[i] turns joint i's aligned frame back into its child link
  // frame.
  const std::array<Eigen::Isometry3d, kArmDof>& before() const { return before_; }
  const Eigen::Isometry3d& after() const { return after_; }
  const std::array<Eigen::Matrix3d, kArmDof>& unalign() const { return unalign_; }

 private:
  std::string base_link_, tip_link_;
  std::array<std::string, kArmDof> joint_names_;
  std::array<Eigen::Isometry3d, kArmDof> before_;
  Eigen::Isometry3d after_ = Eigen::Isometry3d::Identity();
  std::array<Eigen::Matrix3d, kArmDof> unalign_;
  JointVector lower_, upper_, velocity_, effort_, damping_;
};

}  // namespace cmpflow::baxter
