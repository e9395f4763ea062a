// The episode picture: the size asked for, the target drawn in its colour at its place in the top
// view, and the executed path green on success, red otherwise.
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

}  // namespace
}  // namespace cmpflow::baxter
