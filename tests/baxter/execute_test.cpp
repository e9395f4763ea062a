// Episodes end in the verdicts of cmp-method.md: a clean approach to a free cube is a success, a
// path through another cube is wrong (naming it), a target out of reach or a path too fast for the
// joints is unfeasible, and an approach that stops short is wrong by its distance.
#include "cmpflow/baxter/execute.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cmpflow/error.hpp"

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

// start -> above the point -> down onto it, `n` waypoints per leg.
std::vector<Eigen::Vector3d> approach(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                      int n = 25) {
  std::vector<Eigen::Vector3d> path;
  const Eigen::Vector3d above = goal + Eigen::Vector3d(0, 0, 0.12);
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
  const EpisodeResult r = execute_path(model(), scene, approach(kStart, scene.grasp_point));
  EXPECT_EQ(r.verdict, Verdict::kSuccess) << r.reason;
  EXPECT_LT(r.final_distance, 0.01);
  EXPECT_GT(r.lifted_by, 0.09);
  EXPECT_TRUE(r.touched.empty());
  EXPECT_FALSE(r.executed_tool.empty());
  // Brought back: the last recorded tool position is the start again.
  EXPECT_LT((r.executed_tool.back() - kStart).norm(), 0.01);
}

// The scripted grasp's wrist (ExecutionOptions::align_yaw): the fingers (the tool's y axis,
// (sin yaw, -cos yaw)) close across the narrower side; the nearest of the equivalent yaws.
TEST(GraspYaw, FingersCloseAcrossTheNarrowerSide) {
  ObjectSpec box;
  box.size << 0.03, 0.09, 0.1;  // narrow along its own x
  const double theta = 0.4;
  box.pose.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double yaw = grasp_yaw(box, 0.0);
  const Eigen::Vector2d fingers(std::sin(yaw), -std::cos(yaw));
  const Eigen::Vector2d narrow(std::cos(theta), std::sin(theta));
  EXPECT_NEAR(std::abs(fingers.dot(narrow)), 1.0, 1e-12);
  EXPECT_LE(std::abs(yaw), M_PI / 2 + 1e-12);
  // Equal sides: every 90 degrees is a grasp; the one nearest the current yaw is chosen.
  ObjectSpec cube = cube_at(0.7, 0.2);
  cube.pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_NEAR(grasp_yaw(cube, 1.5), 0.3 + M_PI / 2, 1e-12);
  EXPECT_NEAR(grasp_yaw(cube, 0.0), 0.3, 1e-12);
  // Round solids: any yaw; the current one is kept.
  ObjectSpec can;
  can.kind = ObjectSpec::Kind::kCylinder;
  EXPECT_EQ(grasp_yaw(can, 0.7), 0.7);
}

TEST(ExecutePath, TurnedCubeIsGraspedWithTheWristTurned) {
  EpisodeScene scene = two_cubes();
  scene.objects[0].pose.linear() =
      Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ExecutionOptions options;
  options.align_yaw = true;
  const EpisodeResult r =
      execute_path(model(), scene, approach(kStart, scene.grasp_point), options);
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
  const EpisodeResult r = execute_path(model(), scene, path);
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
  const EpisodeResult r = execute_path(model(), scene, approach(kStart, scene.grasp_point), o);
  EXPECT_EQ(r.verdict, Verdict::kUnfeasible) << r.reason;
  EXPECT_NE(r.reason.find("no IK solution for waypoint"), std::string::npos) << r.reason;
  EXPECT_LT(r.planned_joints.size(), 49u);  // stopped at the first unreachable waypoint
  EXPECT_EQ(r.failed_waypoint, static_cast<int>(r.planned_joints.size()) - 1);
  EXPECT_GT(r.failed_waypoint, 0);
}

TEST(ExecutePath, TooFastForTheJointsIsUnfeasible) {
  const EpisodeScene scene = two_cubes();
  ExecutionOptions o;
  o.approach_duration = 0.2;
  const EpisodeResult r = execute_path(model(), scene, approach(kStart, scene.grasp_point), o);
  EXPECT_EQ(r.verdict, Verdict::kUnfeasible) << r.reason;
  EXPECT_NE(r.reason.find("velocity limit"), std::string::npos) << r.reason;
}

TEST(ExecutePath, StoppingShortIsWrongByItsDistance) {
  const EpisodeScene scene = two_cubes();
  const Eigen::Vector3d short_goal = scene.grasp_point + Eigen::Vector3d(0, 0, 0.05);
  const EpisodeResult r = execute_path(model(), scene, approach(kStart, short_goal));
  EXPECT_EQ(r.verdict, Verdict::kWrong) << r.reason;
  EXPECT_NEAR(r.final_distance, 0.05, 0.005);
  EXPECT_NE(r.reason.find("5.0 cm from the target"), std::string::npos) << r.reason;
}

TEST(ExecutePath, BadInputIsAnError) {
  EpisodeScene scene = two_cubes();
  EXPECT_THROW(execute_path(model(), scene, {}), Error);
  scene.target = 5;
  EXPECT_THROW(execute_path(model(), scene, {kStart}), Error);
}

}  // namespace
}  // namespace cmpflow::baxter
