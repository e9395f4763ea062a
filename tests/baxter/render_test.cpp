// The episode picture: the size asked for, the target drawn in its colour at its place in the top
// view (round solids round), and the executed path green on success, red otherwise.
#include "cmpflow/baxter/render.hpp"

#include <gtest/gtest.h>

namespace cmpflow::baxter {
namespace {

int count_colour(const cv::Mat& img, const cv::Vec3b& bgr) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) n += img.at<cv::Vec3b>(r, c) == bgr;
  }
  return n;
}

TEST(RenderEpisode, DrawsTargetPathsAndVerdictColour) {
  const ArmChain arm = ArmChain::from_model(RobotModel::from_file(default_urdf_path()));
  EpisodeScene scene;
  ObjectSpec cube;
  cube.pose.translation() << 0.7, 0.15, -0.13;
  scene.objects = {cube};
  scene.grasp_point = cube.pose.translation();
  EpisodeResult r;
  r.verdict = Verdict::kSuccess;
  r.reason = "test";
  r.planned_joints = {neutral_pose()};
  r.executed_tool = {{0.6, 0.3, 0.0}, {0.7, 0.15, -0.13}};
  const std::vector<Eigen::Vector3d> planned = r.executed_tool;
  const cv::Mat ok = render_episode(arm, scene, planned, r, 800);
  EXPECT_EQ(ok.cols, 800);
  EXPECT_EQ(ok.rows, 480);
  EXPECT_GT(count_colour(ok, cv::Vec3b(60, 170, 250)), 20);  // the target's fill
  EXPECT_GT(count_colour(ok, cv::Vec3b(40, 160, 40)), 20);   // green: success
  EXPECT_EQ(count_colour(ok, cv::Vec3b(40, 40, 220)), 0);
  r.verdict = Verdict::kWrong;
  const cv::Mat wrong = render_episode(arm, scene, planned, r, 800);
  EXPECT_GT(count_colour(wrong, cv::Vec3b(40, 40, 220)), 20);  // red
  EXPECT_EQ(count_colour(wrong, cv::Vec3b(40, 160, 40)), 0);
}

// Round solids are drawn round: from above a can's fill is the circle inside the square a box of
// its size fills (pi/4 of it), from the side the same rectangle; a ball is a circle in both views.
TEST(RenderEpisode, RoundSolidsAreDrawnRound) {
  const ArmChain arm = ArmChain::from_model(RobotModel::from_file(default_urdf_path()));
  auto fill = [&](ObjectSpec::Kind kind, const Eigen::Vector3d& size) {
    EpisodeScene scene;
    ObjectSpec o;
    o.kind = kind;
    o.size = size;
    o.pose.translation() << 0.7, 0.15, -0.155 + 0.5 * size.z();
    scene.objects = {o};
    scene.grasp_point = o.pose.translation();
    EpisodeResult r;
    r.verdict = Verdict::kSuccess;
    r.planned_joints = {neutral_pose()};
    return count_colour(render_episode(arm, scene, {}, r, 1600), cv::Vec3b(60, 170, 250));
  };
  const Eigen::Vector3d can(0.066, 0.066, 0.101), ball(0.065, 0.065, 0.065);
  // Areas: box 6.6² + 6.6 x 10.1 = 110.3 cm², can (π/4) 6.6² + 6.6 x 10.1 = 100.9 cm² (0.915);
  // a box of the ball's size 2 x 6.5², the ball 2 x (π/4) 6.5² (0.785).
  const double can_ratio = static_cast<double>(fill(ObjectSpec::Kind::kCylinder, can)) /
                           fill(ObjectSpec::Kind::kBox, can);
  const double ball_ratio = static_cast<double>(fill(ObjectSpec::Kind::kSphere, ball)) /
                            fill(ObjectSpec::Kind::kBox, ball);
  EXPECT_NEAR(can_ratio, 0.915, 0.04);
  EXPECT_NEAR(ball_ratio, 0.785, 0.04);
}

}  // namespace
}  // namespace cmpflow::baxter
