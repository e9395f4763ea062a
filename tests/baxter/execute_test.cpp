// Episodes end in the verdicts of cmp-method.md: a clean approach to a free cube is a success, a
// path through another cube is wrong (naming it), a target out of reach or a path too fast for the
// joints is unfeasible, and an approach that stops short is wrong by its distance.
#include "cmpflow/baxter/execute.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cmpflow/error.hpp"
#include "objects.hpp"

namespace cmpflow::baxter {
namespace {

const RobotModel& model() {
  static const RobotModel m = RobotModel::from_file(default_urdf_path());
  return m;
}

ObjectSpec cube_at(double x, double y) {
  ObjectSpec c;
  c.pose.translation() << x, y, -0.155 + 0.025;
  c.mass = 0.2;
  return c;
}

// start -> `height` above the point -> down onto it, `n` waypoints per leg.
std::vector<Eigen::Vector3d> approach(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                      int n = 25, double height = 0.12) {
  std::vector<Eigen::Vector3d> path;
  const Eigen::Vector3d above = goal + Eigen::Vector3d(0, 0, height);
  for (int i = 0; i < n; ++i) path.push_back(start + (above - start) * i / (n - 1.0));
  for (int i = 1; i < n; ++i) path.push_back(above + (goal - above) * i / (n - 1.0));
  return path;
}

const Eigen::Vector3d kStart(0.55, 0.45, 0.10);

EpisodeScene two_cubes() {
  EpisodeScene s;
  s.objects = {cube_at(0.70, 0.15), cube_at(0.55, 0.60)};
  s.names = {"cube 3", "cube 8"};
  s.target = 0;
  s.grasp_point = s.objects[0].pose.translation();
  return s;
}

TEST(ExecutePath, CleanApproachIsASuccess) {
  const EpisodeScene scene = two_cubes();
  const EpisodeResult r = execute_path(model(), scene, perceive_ground_truth(scene),
                                       approach(kStart, scene.grasp_point));
  EXPECT_EQ(r.verdict, Verdict::kSuccess) << r.reason;
  EXPECT_LT(r.final_distance, 0.01);
  EXPECT_GT(r.lifted_by, 0.09);
  EXPECT_TRUE(r.touched.empty());
  EXPECT_FALSE(r.executed_tool.empty());
  // Brought back: the last recorded tool position is the start again.
  EXPECT_LT((r.executed_tool.back() - kStart).norm(), 0.01);
}

// The scripted grasp's wrist (GraspOptions::align_yaw): the fingers (the tool's y axis,
// (sin yaw, -cos yaw)) close across the narrower side; the nearest of the equivalent yaws.
TEST(GraspYaw, FingersCloseAcrossTheNarrowerSide) {
  ObjectSpec box;
  box.size << 0.03, 0.09, 0.1;  // narrow along its own x
  const double theta = 0.4;
  box.pose.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double yaw = grasp_yaw(perceived_object(box), 0.0);
  const Eigen::Vector2d fingers(std::sin(yaw), -std::cos(yaw));
  const Eigen::Vector2d narrow(std::cos(theta), std::sin(theta));
  EXPECT_NEAR(std::abs(fingers.dot(narrow)), 1.0, 1e-12);
  EXPECT_LE(std::abs(yaw), M_PI / 2 + 1e-12);
  // Equal sides: every 90 degrees is a grasp; the one nearest the current yaw is chosen.
  ObjectSpec cube = cube_at(0.7, 0.2);
  cube.pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(grasp_yaw(perceived_object(cube), 1.5), 0.3 + M_PI / 2, 1e-12);
  EXPECT_NEAR(grasp_yaw(perceived_object(cube), 0.0), 0.3, 1e-12);
  // Round solids: any yaw; the current one is kept.
  ObjectSpec can;
  can.kind = ObjectSpec::Kind::kCylinder;
  EXPECT_EQ(grasp_yaw(perceived_object(can), 0.7), 0.7);
}

// The open fingers' footprints come from the URDF: the inner gap 7.17 cm open, 1.35 cm thick
// along the closing axis, 1 cm wide, 11.27 cm long above the tool frame (at the fingertips).
TEST(GraspYaw, OpenFingerFootprintsAreReadFromTheModel) {
  const std::vector<FingerFootprint> f =
      open_finger_footprints(model(), WorldOptions{}, kGripperLink);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].centre.y(), 0.0717 / 2 + 0.0135 / 2, 2e-4);
  EXPECT_NEAR(f[1].centre.y(), -(0.0717 / 2 + 0.0135 / 2), 2e-4);
  for (const FingerFootprint& x : f) {
    EXPECT_NEAR(x.centre.x(), 0.0, 1e-9);
    EXPECT_NEAR(x.half.x(), 0.005, 1e-9);
    EXPECT_NEAR(x.half.y(), 0.00675, 1e-9);
    EXPECT_NEAR(x.z_high, 0.0, 1e-9);
    EXPECT_NEAR(x.z_low, -0.1127, 1e-9);
  }
  WorldOptions bad;
  bad.left_finger = "left_gripper_x_finger_joint";
  EXPECT_THROW(open_finger_footprints(model(), bad, kGripperLink), cmpflow::Error);
}

// A can 1.5 cm from a tall box on its +x side. The fingers' outer faces are 4.94 cm from the
// tool's axis, the box's face 4.8 cm: closing along x puts a finger into the box, along y clears
// it by more than a centimetre.
EpisodeScene can_beside_a_box() {
  EpisodeScene s;
  const ObjectSpec can = testing::soup_can(0.70, 0.20);
  ObjectSpec box;
  box.size << 0.06, 0.158, 0.21;
  box.pose.translation() << 0.70 + 0.033 + 0.015 + 0.03, 0.20, -0.155 + 0.105;
  box.mass = 0.41;
  s.objects = {can, box};
  s.names = {"tomato_soup_can", "cracker_box"};
  s.target = 0;
  s.grasp_point = can.pose.translation() + Eigen::Vector3d(0, 0, 0.02);
  return s;
}

TEST(GraspYaw, ARoundTargetIsGraspedAcrossTheSideAwayFromItsNeighbour) {
  const EpisodeScene scene = can_beside_a_box();
  const auto fingers = open_finger_footprints(model(), WorldOptions{}, kGripperLink);
  // Turned to 90 degrees, the fingers close along x, into the box.
  const GraspYaw kept =
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, M_PI / 2, fingers, 0.0);
  EXPECT_EQ(kept.yaw, M_PI / 2);
  EXPECT_LT(kept.clearance, 0.0);
  // Asking for more than any yaw gives: the most, closing along y, the fingers' 0.5 cm half width
  // from the box's face 4.8 cm away.
  const GraspYaw most =
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, M_PI / 2, fingers, 0.1);
  EXPECT_NEAR(std::sin(most.yaw), 0.0, 1e-9) << most.yaw;
  EXPECT_NEAR(most.clearance, 0.048 - 0.005, 1e-6);
  // Enough clearance at a smaller turn wins over more at a larger one.
  const GraspYaw some =
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, M_PI / 2, fingers, 0.02);
  EXPECT_GE(some.clearance, 0.02);
  EXPECT_LT(some.clearance, most.clearance);
  EXPECT_LT(std::abs(some.yaw - M_PI / 2), M_PI / 2 - 0.1) << some.yaw;
  // Already clear: no turn at all.
  const GraspYaw still =
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, 0.1, fingers, 0.01);
  EXPECT_EQ(still.yaw, 0.1);
}

TEST(GraspYaw, ASquareTargetTakesTheOtherQuarterTurnWhenANeighbourIsInTheWay) {
  EpisodeScene scene = two_cubes();
  scene.objects[1] = cube_at(0.70, 0.15 + 0.025 + 0.015 + 0.025);  // 1.5 cm beside, along +y
  const auto fingers = open_finger_footprints(model(), WorldOptions{}, kGripperLink);
  // At yaw 0 the fingers close along y: into the neighbour. 90 degrees turns them along x.
  EXPECT_LT(
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, 0.0, fingers, 0.0).clearance,
      0.0);
  const GraspYaw g =
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, 0.0, fingers, 0.02);
  EXPECT_NEAR(std::abs(g.yaw), M_PI / 2, 1e-9);
  EXPECT_GT(g.clearance, 0.01);
  // A box's narrow side leaves no choice: the same yaw, whatever the neighbours.
  scene.objects[0].size << 0.03, 0.09, 0.05;
  EXPECT_EQ(
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, 0.2, fingers, 0.02).yaw,
      grasp_yaw(perceived_object(scene.objects[0]), 0.2));
}

TEST(GraspYaw, ANeighbourBelowTheFingertipsDoesNotCount) {
  EpisodeScene scene = can_beside_a_box();
  scene.objects[1].size.z() = 0.02;  // a flat box, its top 3.5 cm under the grasp point
  scene.objects[1].pose.translation().z() = -0.155 + 0.01;
  const auto fingers = open_finger_footprints(model(), WorldOptions{}, kGripperLink);
  const GraspYaw g =
      clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, M_PI / 2, fingers, 0.02);
  EXPECT_EQ(g.yaw, M_PI / 2);
  EXPECT_TRUE(std::isinf(g.clearance));
  scene.target = 5;
  EXPECT_THROW(clear_grasp_yaw(perceive_ground_truth(scene), scene.grasp_point, 0.0, fingers, 0.02),
               cmpflow::Error);
}

// In the world: descending onto the can with the fingers toward the box touches it; with the yaw
// chosen by clearance the can is lifted.
TEST(ExecutePath, ARoundTargetBesideATallNeighbourIsGraspedClearOfIt) {
  EpisodeScene scene = can_beside_a_box();
  ExecutionOptions options;
  options.grasp.align_yaw = true;
  // Over the box's top (it stands 14 cm above the grasp point), then straight down.
  const std::vector<Eigen::Vector3d> path = approach(kStart, scene.grasp_point, 25, 0.25);
  // Without a choice the wrist keeps the start's free yaw for a can: put the box on the fingers'
  // closing axis at that yaw, 1.5 cm from the can.
  const EpisodeResult first =
      execute_path(model(), scene, perceive_ground_truth(scene), path, options);
  const Eigen::Matrix3d r =
      ArmChain::from_model(model()).fk(first.planned_joints.front()).rotation();
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  const Eigen::Vector2d axis(std::sin(yaw), -std::cos(yaw));
  ObjectSpec& box = scene.objects[1];
  box.pose.translation().head<2>() =
      scene.objects[0].pose.translation().head<2>() + (0.033 + 0.015 + 0.03) * axis;
  box.pose.linear() = Eigen::AngleAxisd(std::atan2(axis.y(), axis.x()), Eigen::Vector3d::UnitZ())
                          .toRotationMatrix();
  const EpisodeResult blind =
      execute_path(model(), scene, perceive_ground_truth(scene), path, options);
  EXPECT_EQ(blind.verdict, Verdict::kWrong) << blind.reason;
  EXPECT_NE(blind.reason.find("touched object 1 (cracker_box)"), std::string::npos) << blind.reason;
  options.grasp.yaw_clearance = 0.02;
  const EpisodeResult clear =
      execute_path(model(), scene, perceive_ground_truth(scene), path, options);
  EXPECT_EQ(clear.verdict, Verdict::kSuccess) << clear.reason;
}

TEST(ExecutePath, TurnedCubeIsGraspedWithTheWristTurned) {
  EpisodeScene scene = two_cubes();
  scene.objects[0].pose.linear() =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ExecutionOptions options;
  options.grasp.align_yaw = true;
  const EpisodeResult r = execute_path(model(), scene, perceive_ground_truth(scene),
                                       approach(kStart, scene.grasp_point), options);
  EXPECT_EQ(r.verdict, Verdict::kSuccess) << r.reason;
}

TEST(ExecutePath, PathThroughAnotherObjectIsWrong) {
  EpisodeScene scene = two_cubes();
  scene.objects.push_back(cube_at(0.70, 0.30));  // in the way of a low, sideways approach
  scene.names.push_back("cube 5");
  std::vector<Eigen::Vector3d> path;
  const Eigen::Vector3d low_start(0.70, 0.45, -0.13);
  for (const Eigen::Vector3d& p : approach(kStart, low_start, 15)) path.push_back(p);
  for (int i = 1; i <= 30; ++i)
    path.push_back(low_start + (scene.grasp_point - low_start) * i / 30.0);
  const EpisodeResult r = execute_path(model(), scene, perceive_ground_truth(scene), path);
  EXPECT_EQ(r.verdict, Verdict::kWrong) << r.reason;
  EXPECT_NE(r.reason.find("cube 5"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("touched"), std::string::npos) << r.reason;
}

TEST(ExecutePath, TargetOutOfReachIsUnfeasible) {
  EpisodeScene scene = two_cubes();
  scene.objects[0] = cube_at(1.05, 0.10);
  scene.grasp_point = scene.objects[0].pose.translation();
  ExecutionOptions o;
  o.ik.max_attempts = 20;
  const EpisodeResult r = execute_path(model(), scene, perceive_ground_truth(scene),
                                       approach(kStart, scene.grasp_point), o);
  EXPECT_EQ(r.verdict, Verdict::kUnfeasible) << r.reason;
  EXPECT_NE(r.reason.find("no IK solution for waypoint"), std::string::npos) << r.reason;
  EXPECT_LT(r.planned_joints.size(), 49u);  // stopped at the first unreachable waypoint
  EXPECT_EQ(r.failed_waypoint, static_cast<int>(r.planned_joints.size()) - 1);
  EXPECT_GT(r.failed_waypoint, 0);
}

TEST(ExecutePath, TooFastForTheJointsIsUnfeasible) {
  const EpisodeScene scene = two_cubes();
  ExecutionOptions o;
  o.approach.duration = 0.2;
  const EpisodeResult r = execute_path(model(), scene, perceive_ground_truth(scene),
                                       approach(kStart, scene.grasp_point), o);
  EXPECT_EQ(r.verdict, Verdict::kUnfeasible) << r.reason;
  EXPECT_NE(r.reason.find("velocity limit"), std::string::npos) << r.reason;
}

TEST(ExecutePath, StoppingShortIsWrongByItsDistance) {
  const EpisodeScene scene = two_cubes();
  const Eigen::Vector3d short_goal = scene.grasp_point + Eigen::Vector3d(0, 0, 0.05);
  const EpisodeResult r =
      execute_path(model(), scene, perceive_ground_truth(scene), approach(kStart, short_goal));
  EXPECT_EQ(r.verdict, Verdict::kWrong) << r.reason;
  EXPECT_NEAR(r.final_distance, 0.05, 0.005);
  EXPECT_NE(r.reason.find("5.0 cm from the target"), std::string::npos) << r.reason;
}

TEST(ExecutePath, BadInputIsAnError) {
  EpisodeScene scene = two_cubes();
  EXPECT_THROW(execute_path(model(), scene, perceive_ground_truth(scene), {}), Error);
  scene.target = 5;
  EXPECT_THROW(execute_path(model(), scene, perceive_ground_truth(scene), {kStart}), Error);
}

}  // namespace
}  // namespace cmpflow::baxter
