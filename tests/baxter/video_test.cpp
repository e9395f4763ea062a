// The episode videos: each frame's end-effector dot sits where the camera model projects the
// forward kinematics of that frame's joints, the MP4 opens again with its frames, and a bad outcome
// is refused with a message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmpflow/error.hpp>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cmpflow/baxter/kinematics.hpp"
#include "cmpflow/baxter/model.hpp"
#include "cmpflow/baxter/video.hpp"
#include "cmpflow/types/camera.hpp"

namespace cmpflow::baxter {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Episode {
  RobotModel model = RobotModel::from_file(default_urdf_path());
  ArmChain arm = ArmChain::from_model(model);
  common::Image image;
  common::Outcome outcome;
  std::vector<JointVector> qs;

  Episode() {
    // A camera 1.6 m above the table's centre looking down, x up the image (as the scene's).
    image.camera = common::Camera::look_at({0.65, 0.30, 1.6}, {0.65, 0.30, -0.15}, {1.0, 0.0, 0.0},
                                           90.0, 64, 64);
    image.rgb = cv::Mat(64, 64, CV_8UC3, cv::Scalar(120, 120, 120));
    JointVector a = neutral_pose(), b = a, c = a;
    b(0) += 0.5, b(1) += 0.2;
    c(0) -= 0.4, c(3) += 0.3;
    qs = {a, b, c};
    outcome.episode = 7;
    outcome.verdict = common::Verdict::kWrong;
    outcome.sim_seconds = 2.0;
    outcome.joints.resize(3, kArmDof);
    outcome.executed.resize(3, 3);
    for (int i = 0; i < 3; ++i) {
      outcome.joints.row(i) = qs[i].transpose();
      outcome.executed.row(i) = arm.fk(qs[i]).translation().transpose();
    }
  }
};

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("cmpflow-video-" + std::to_string(::getpid()) + "-" + name);
}

// The centroid of the magenta pixels of `frame` (the end-effector dot).
cv::Point2d magenta(const cv::Mat& frame) {
  cv::Mat mask;
  cv::inRange(frame, cv::Scalar(180, 0, 180), cv::Scalar(255, 90, 255), mask);
  const cv::Moments m = cv::moments(mask, true);
  return m.m00 > 0 ? cv::Point2d(m.m10 / m.m00, m.m01 / m.m00) : cv::Point2d(-1, -1);
}

TEST(EpisodeVideo, TheEndEffectorIsWhereTheCameraSeesTheForwardKinematics) {
  Episode e;
  const fs::path file = temp("fk.mp4");
  VideoOptions opt;
  opt.frames = 3;
  write_episode_video(file, e.arm, e.image, e.outcome, {}, opt);
  cv::VideoCapture video(file.string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_WIDTH), 256);
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_HEIGHT), 256);
  cv::Mat frame;
  int k = 0;
  std::vector<cv::Point2d> seen;
  while (video.read(frame)) {
    ASSERT_LT(k, 3);
    const cv::Point expected =
        video_pixel(e.image.camera, opt.scale, e.arm.fk(e.qs[k]).translation());
    const cv::Point2d dot = magenta(frame);
    EXPECT_NEAR(dot.x, expected.x, 2.0) << "frame " << k;
    EXPECT_NEAR(dot.y, expected.y, 2.0) << "frame " << k;
    seen.push_back(dot);
    ++k;
  }
  EXPECT_EQ(k, 3);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_GT(cv::norm(seen[1] - seen[0]), 10.0);  // the poses differ: the dot moved
  fs::remove(file);
}

TEST(EpisodeVideo, RefusesJointsThatAreNotTheArms) {
  Episode e;
  e.outcome.joints = Eigen::MatrixXd::Zero(3, 5);
  const fs::path file = temp("bad.mp4");
  try {
    write_episode_video(file, e.arm, e.image, e.outcome, {}, VideoOptions());
    FAIL() << "no error";
  } catch (const Error& err) {
    EXPECT_THAT(err.what(), HasSubstr("episode 7: the recorded joints are 3 x 5, expected E x 7"));
  }
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace cmpflow::baxter
