// The baxter plugin's nodes one at a time, through the node test harness
// (cmpflow::testkit::NodeRun): their params are bound to options structs, so a list of the wrong
// length is refused before anything runs, and a param's value reaches the node.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmpflow/policy/policy.hpp>
#include <cmpflow/registry.hpp>
#include <cmpflow/testing.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/outcome.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/reach_map.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/kinematics.hpp"

namespace cmpflow::baxter {
namespace {

using testkit::NodeRun;

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();  // lives as long as the plugins' values may
    const std::filesystem::path dir = CMPFLOW_PLUGIN_DIR;
    load_plugin_file(*reg, dir / "libcmpflow_common_types.so");
    load_plugin_file(*reg, dir / "libcmpflow_baxter.so");
    return reg;
  }();
  return *r;
}

// The message of what `f` throws ("" when it does not).
template <class F>
std::string thrown(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(BaxterNodes, ReachMapRefusesACornerOfTwoNumbers) {
  const std::string e = thrown([] {
    NodeRun(registry(), "baxter.ReachMap").param("min", std::vector<double>{0.3, -0.3});
  });
  EXPECT_NE(e.find("'min'"), std::string::npos) << e;
  EXPECT_NE(e.find("needs exactly 3 numbers, found 2"), std::string::npos) << e;
}

TEST(BaxterNodes, ReachMapParamsReachTheGrid) {
  const auto out = NodeRun(registry(), "baxter.ReachMap")
                       .param("min", std::vector<double>{0.60, 0.20, -0.10})
                       .param("max", std::vector<double>{0.70, 0.30, -0.10})
                       .param("step", 0.05)
                       .param("lift", 0.04)
                       .run();
  const auto& m = out.value<common::ReachMap>("reach");
  EXPECT_EQ(m.origin, Eigen::Vector3d(0.60, 0.20, -0.10));
  EXPECT_EQ(m.step, Eigen::Vector3d::Constant(0.05));
  EXPECT_EQ(m.nx, 3);
  EXPECT_EQ(m.ny, 3);
  EXPECT_EQ(m.nz, 1);
  EXPECT_EQ(m.lift, 0.04);
  EXPECT_EQ(m.reachable.size(), 9u);
}

TEST(BaxterNodes, ReachMapDefaultsAreTheDocumentedGrid) {
  const auto& c = NodeRun(registry(), "baxter.ReachMap").contract();
  EXPECT_EQ(std::get<std::vector<double>>(*c.find_param("min")->default_value),
            (std::vector<double>{0.30, -0.30, -0.16}));
  EXPECT_EQ(std::get<std::vector<double>>(*c.find_param("max")->default_value),
            (std::vector<double>{1.00, 0.90, 0.12}));
  EXPECT_EQ(std::get<double>(*c.find_param("step")->default_value), 0.02);
  EXPECT_EQ(c.find_param("min")->length, 3u);
}

TEST(BaxterNodes, ExecutePolicyRefusesAPushForceOfTwoNumbers) {
  const std::string e = thrown([] {
    NodeRun(registry(), "baxter.ExecutePolicy")
        .param("push_force", std::vector<double>{0.0, -100.0});
  });
  EXPECT_NE(e.find("needs exactly 3 numbers, found 2"), std::string::npos) << e;
}

TEST(BaxterNodes, ExecutePolicyChecksThePushedLinkWhenItOpens) {
  // push_phase and push_link reach the node's Push: an unknown link is refused in open().
  const std::string e = NodeRun(registry(), "baxter.ExecutePolicy")
                            .param("push_phase", 0.5)
                            .param("push_link", "left_elbow_pad")
                            .packets_of<common::Scene>("scene", {common::Scene{}})
                            .packets_of<common::Task>("task", {common::Task{}})
                            .packets_of<common::Perception>("perception", {common::Perception{}})
                            .packets_of<common::PolicyHandle>("policy", {common::PolicyHandle{}})
                            .error();
  EXPECT_EQ(e, "world: no link 'left_elbow_pad'");
  EXPECT_NE(e.find("left_elbow_pad"), std::string::npos) << e;
}

TEST(BaxterNodes, ExecuteEpisodeNamesAWrongTrajectoryShape) {
  common::Trajectory t;
  t.positions = Eigen::MatrixXd::Zero(5, 2);
  t.phase = Eigen::VectorXd::LinSpaced(5, 0.0, 1.0);
  NodeRun run(registry(), "baxter.ExecuteEpisode", "execute");
  run.packets_of<common::Scene>("scene", {common::Scene{}})
      .packets_of<common::Task>("task", {common::Task{}})
      .packets_of<common::Perception>("perception", {common::Perception{}})
      .packets_of<common::Trajectory>("trajectory", {t});
  EXPECT_EQ(run.error(), "the trajectory must be T x 3 (xyz), found 5 x 2");
  // The framework names the node, its type and the tick.
  const std::string e = thrown([&] { run.run(); });
  EXPECT_NE(e.find("node 'execute' (baxter.ExecuteEpisode) failed"), std::string::npos) << e;
  EXPECT_NE(e.find("found 5 x 2"), std::string::npos) << e;
}

// baxter.EpisodeVideos: one MP4 for the first episode of each verdict (ticks 0 wrong, 1 success,
// 2 wrong again), named by the verdict; a verdict no episode had gives an empty path.
TEST(BaxterNodes, EpisodeVideosFilmTheFirstEpisodeOfEachVerdict) {
  std::vector<common::Outcome> outcomes(3);
  std::vector<common::Image> images(3);
  for (int k = 0; k < 3; ++k) {
    outcomes[k].episode = k;
    outcomes[k].verdict = k == 1 ? common::Verdict::kSuccess : common::Verdict::kWrong;
    outcomes[k].joints = neutral_pose().transpose().replicate(4, 1);
    outcomes[k].executed = Eigen::MatrixXd::Zero(4, 3);
    outcomes[k].planned = Eigen::MatrixXd::Zero(2, 3);
    images[k].camera = common::Camera::look_at({0.65, 0.30, 1.6}, {0.65, 0.30, -0.15},
                                               {1.0, 0.0, 0.0}, 90.0, 32, 32);
    images[k].rgb = cv::Mat(32, 32, CV_8UC3, cv::Scalar(40 * k, 80, 120));
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("cmpflow-videos-" + std::to_string(::getpid()));
  const auto out = NodeRun(registry(), "baxter.EpisodeVideos")
                       .packets_of("outcome", outcomes)
                       .packets_of("image", images)
                       .param("frames", 4)
                       .artifacts_dir(dir)
                       .run();
  EXPECT_EQ(out.value<std::string>("success"), (dir / "success.mp4").string());
  EXPECT_EQ(out.value<std::string>("wrong"), (dir / "wrong.mp4").string());
  EXPECT_EQ(out.value<std::string>("unfeasible"), "");
  EXPECT_TRUE(std::filesystem::exists(dir / "success.mp4"));
  cv::VideoCapture wrong((dir / "wrong.mp4").string());
  cv::Mat frame;
  ASSERT_TRUE(wrong.read(frame));
  EXPECT_LT(frame.at<cv::Vec3b>(120, 4)[2], 30);  // tick 0's red 0, not tick 2's 80
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cmpflow::baxter
