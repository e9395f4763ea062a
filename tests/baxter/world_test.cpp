// The Bullet world built from the plugin's URDF: its link poses agree with the kinematic model, the
// arm holds the neutral pose under gravity, the motors obey the URDF velocity limit and the joint
// limits, objects rest on the table, contacts name what touched what, and a grasp lifts an object.
#include "cmpflow/baxter/world.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cmpflow/baxter/ik.hpp"
#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

const RobotModel& model() {
  static const RobotModel m = RobotModel::from_file(default_urdf_path());
  return m;
}

TEST(World, LinkPosesMatchForwardKinematics) {
  World w(model());
  const ArmChain hand = ArmChain::from_model(model(), "base", "left_hand");
  std::mt19937 rng(9);
  for (int k = 0; k < 20; ++k) {
    JointVector q;
    for (int i = 0; i < kArmDof; ++i) {
      q(i) = std::uniform_real_distribution<double>(w.arm().lower()(i), w.arm().upper()(i))(rng);
    }
    w.reset_arm(q);
    EXPECT_TRUE(w.arm_positions().isApprox(q, 1e-12));
    EXPECT_TRUE(w.link_pose("left_gripper").isApprox(w.arm().fk(q), 1e-9));
    EXPECT_TRUE(w.link_pose("left_hand").isApprox(hand.fk(q), 1e-9));
  }
  EXPECT_THROW(w.link_pose("left_elbow"), Error);
}

TEST(World, NeutralPoseHoldsUnderGravity) {
  World w(model());
  w.reset_arm(neutral_pose());
  double worst = 0.0;
  for (int s = 0; s < 2 * 240; ++s) {
    w.step();
    worst = std::max(worst, (w.arm_positions() - neutral_pose()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_NEAR(w.time(), 2.0, 1e-9);
}

TEST(World, WithoutMotorsTheArmFalls) {
  // The counter-test: with zero motor gain the arm must sag, or the hold test proves nothing.
  WorldOptions o;
  o.position_gain = 0.0;
  o.velocity_gain = 0.0;
  World w(model(), o);
  w.reset_arm(neutral_pose());
  w.step(240);
  EXPECT_GT((w.arm_positions() - neutral_pose()).cwiseAbs().maxCoeff(), 0.05);
}

TEST(World, StepIsVelocityLimitedAndSettles) {
  World w(model());
  w.reset_arm(neutral_pose());
  JointVector target = neutral_pose();
  target(1) += 0.3;
  w.set_arm_targets(target);
  double peak = 0.0;
  for (int s = 0; s < 240; ++s) {
    w.step();
    peak = std::max(peak, std::abs(w.arm_velocities()(1)));
  }
  EXPECT_LE(peak, 1.5 * 1.01);  // the URDF velocity of s1
  EXPECT_GT(peak, 1.0);         // and it does move fast
  EXPECT_LT(std::abs(w.arm_positions()(1) - target(1)), 1e-3);
}

TEST(World, TargetsBeyondLimitsAreClamped) {
  World w(model());
  w.reset_arm(neutral_pose());
  JointVector target = neutral_pose();
  target(3) = -1.0;  // e1's lower limit is -0.05
  w.set_arm_targets(target);
  w.step(480);
  EXPECT_GT(w.arm_positions()(3), -0.05 - 2e-3);
  EXPECT_LT(w.arm_positions()(3), 0.0);
}

TEST(World, ObjectRestsOnTheTableAndTouchesIt) {
  World w(model());
  w.reset_arm(neutral_pose());
  w.add_table({0.65, 0.3, -0.155}, {0.9, 0.9});
  ObjectSpec cube;
  cube.pose.translation() << 0.7, 0.15, -0.155 + 0.025 + 0.01;  // dropped from 1 cm
  cube.mass = 0.5;
  const int id = w.add_object(cube);
  w.step(240);
  EXPECT_NEAR(w.object_pose(id).translation().z(), -0.13, 2e-3);
  EXPECT_NEAR(w.object_pose(id).translation().x(), 0.7, 1e-3);
  EXPECT_LT(w.object_velocity(id).norm(), 1e-2);
  bool on_table = false;
  for (const Contact& c : w.contacts()) {
    on_table |= c.robot_link.empty() && ((c.object == id && c.other == Contact::kTable) ||
                                         (c.object == Contact::kTable && c.other == id));
  }
  EXPECT_TRUE(on_table);
}

TEST(World, ContactNamesTheRobotLinkThatTouched) {
  World w(model());
  w.add_table({0.65, 0.3, -0.155}, {0.9, 0.9});
  // Closed fingers (3 cm apart) pressed 1 cm into the top of a 5 cm cube.
  const IkSolver ik(w.arm());
  const Eigen::Vector3d cube_at(0.7, 0.15, -0.13);
  const IkResult r =
      ik.solve_axis(cube_at + Eigen::Vector3d(0, 0, 0.015), {0, 0, -1}, neutral_pose());
  ASSERT_TRUE(r.ok);
  ObjectSpec cube;
  cube.pose.translation() = cube_at;
  const int id = w.add_object(cube);
  w.reset_arm(r.q);
  w.step();
  bool finger = false;
  for (const Contact& c : w.contacts()) {
    if (c.object == id && !c.robot_link.empty()) {
      finger |= c.robot_link.find("finger") != std::string::npos;
    }
  }
  EXPECT_TRUE(finger);
}

TEST(World, GraspLiftsTheObject) {
  World w(model());
  w.add_table({0.65, 0.3, -0.155}, {0.9, 0.9});
  ObjectSpec cube;
  cube.pose.translation() << 0.7, 0.15, -0.13;
  cube.mass = 0.5;
  const int id = w.add_object(cube);
  const IkSolver ik(w.arm());
  const Eigen::Vector3d grasp(0.7, 0.15, -0.13 - 0.01);
  const IkResult down = ik.solve_axis(grasp, {0, 0, -1}, neutral_pose());
  ASSERT_TRUE(down.ok);
  const IkResult up = ik.solve_axis(grasp + Eigen::Vector3d(0, 0, 0.1), {0, 0, -1}, down.q);
  ASSERT_TRUE(up.ok);
  w.reset_arm(down.q);
  w.set_gripper_target(w.max_opening());
  w.step(60);
  w.set_gripper_target(0.0);
  w.step(120);
  EXPECT_GT(w.gripper_opening(), 0.005);  // stopped by the 5 cm cube, not closed
  w.attach(id);
  w.set_arm_targets(up.q);
  w.step(240);
  EXPECT_NEAR(w.object_pose(id).translation().z(), -0.13 + 0.1, 5e-3);
  w.detach();
  EXPECT_FALSE(w.attached());
}

}  // namespace
}  // namespace cmpflow::baxter
