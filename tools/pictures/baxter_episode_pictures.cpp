// Draws the three verdicts of docs/baxter.md: a success, a path through another cube (wrong) and a
// target out of reach (unfeasible).   baxter_episode_pictures <output dir>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "cmpflow/baxter/render.hpp"

using cmpflow::baxter::EpisodeScene;
using cmpflow::baxter::ObjectSpec;

namespace {

ObjectSpec cube(double x, double y) {
  ObjectSpec c;
  c.pose.translation() << x, y, -0.13;
  c.mass = 0.2;
  return c;
}

std::vector<Eigen::Vector3d> line(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * i / (n - 1.0));
  return out;
}

std::vector<Eigen::Vector3d> over_and_down(const Eigen::Vector3d& start,
                                           const Eigen::Vector3d& goal) {
  std::vector<Eigen::Vector3d> path = line(start, goal + Eigen::Vector3d(0, 0, 0.12), 25);
  for (const auto& p : line(goal + Eigen::Vector3d(0, 0, 0.12), goal, 25)) path.push_back(p);
  return path;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const auto model = cmpflow::baxter::RobotModel::from_file(cmpflow::baxter::default_urdf_path());
  const auto arm = cmpflow::baxter::ArmChain::from_model(model);
  const Eigen::Vector3d start(0.55, 0.45, 0.10);
  EpisodeScene scene;
  scene.objects = {cube(0.70, 0.15), cube(0.55, 0.62), cube(0.70, 0.32), cube(0.45, 0.15)};
  scene.names = {"cube 3", "cube 8", "cube 5", "cube 1"};
  scene.grasp_point = scene.objects[0].pose.translation();

  struct Case {
    const char* name;
    EpisodeScene scene;
    std::vector<Eigen::Vector3d> path;
  };
  std::vector<Case> cases;
  // success: over the obstacle and down onto the target
  EpisodeScene s1 = scene;
  s1.objects.erase(s1.objects.begin() + 2);
  s1.names.erase(s1.names.begin() + 2);
  cases.push_back({"success", s1, over_and_down(start, s1.grasp_point)});
  // wrong: low and sideways, through cube 5
  std::vector<Eigen::Vector3d> low = over_and_down(start, Eigen::Vector3d(0.70, 0.47, -0.13));
  for (const auto& p : line(Eigen::Vector3d(0.70, 0.47, -0.13), scene.grasp_point, 30)) {
    low.push_back(p);
  }
  cases.push_back({"wrong", scene, low});
  // unfeasible: a target at the table's far edge
  EpisodeScene s3 = scene;
  s3.objects[0] = cube(1.02, 0.10);
  s3.grasp_point = s3.objects[0].pose.translation();
  cases.push_back({"unfeasible", s3, over_and_down(start, s3.grasp_point)});

  for (const Case& c : cases) {
    const auto r = cmpflow::baxter::execute_path(
        model, c.scene, cmpflow::baxter::perceive_ground_truth(c.scene), c.path);
    const cv::Mat img = cmpflow::baxter::render_episode(arm, c.scene, c.path, r);
    const std::string file = dir + "/baxter_" + c.name + ".png";
    cv::imwrite(file, img);
    std::printf("%s: %s: %s\n", file.c_str(), cmpflow::common::to_string(r.verdict),
                r.reason.c_str());
  }
  return 0;
}
