// The scene nodes one at a time, outside a graph (cmpflow/testing.hpp): each param reaches the
// library's config as a graph sets it (every packet equals what the library gives for the same
// settings and seed), and lists of the wrong length are refused with the check's message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/graph.hpp>
#include <cmpflow/scene/planner.hpp>
#include <cmpflow/scene/random.hpp>
#include <cmpflow/scene/renderer.hpp>
#include <cmpflow/scene/sampler.hpp>
#include <cmpflow/testing.hpp>
#include <cmpflow/types/crop.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "scene_fixtures.hpp"

#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using cmpflow::testkit::NodeRun;
using namespace cmpflow::common;
using namespace cmpflow::scene;
using ::testing::HasSubstr;

cmpflow::Registry& registry() {
  static cmpflow::Registry* r = [] {
    auto* reg = new cmpflow::Registry();  // lives as long as the plugins' values may
    const fs::path dir = CMPFLOW_PLUGIN_DIR;
    cmpflow::load_plugin_file(*reg, dir / "libcmpflow_common_types.so");
    cmpflow::load_plugin_file(*reg, dir / "libcmpflow_scene.so");
    return reg;
  }();
  return *r;
}

fs::path temp_dir() {
  return cmpflow::test_support::scratch_dir("scene_nodes");
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const cmpflow::Error& e) {
    return e.what();
  }
  return "";
}

constexpr std::uint64_t kGraphSeed = 3;

// Scene and task packets sampled by the library, with cubes' default settings but small images.
struct Scenes {
  std::vector<Scene> scene;
  std::vector<Task> task;
};
Scenes library_scenes(int n) {
  SamplerConfig cfg;
  cfg.workspace.image_size = 32;
  Scenes out;
  for (int k = 0; k < n; ++k) {
    SampledScene s = sample_scene(scene_test::cubes(), cfg, 100 + k);
    out.scene.push_back(std::move(s.scene));
    out.task.push_back(std::move(s.task));
  }
  return out;
}

TEST(SceneNodes, ListsOfTheWrongLengthAreRefusedWithTheChecksMessage) {
  NodeRun run(registry(), "scene.SampleScenes");
  EXPECT_THAT(message_of([&] {
                run.param("start", std::vector<double>{0.4, 0.3});
              }),
              HasSubstr("needs exactly 3 numbers, found 2"));
  EXPECT_THAT(message_of([&] {
                run.param("region", std::vector<double>{0.4, 0.3, 0.8});
              }),
              HasSubstr("needs exactly 4 numbers, found 3"));
  EXPECT_THAT(message_of([&] {
                run.param("camera_eye", std::vector<double>{0, 0, 1, 2});
              }),
              HasSubstr("needs exactly 3 numbers, found 4"));
  EXPECT_THAT(message_of([&] { run.param("camera_target", std::vector<double>{}); }),
              HasSubstr("needs exactly 3 numbers, found 0"));
}

TEST(SceneNodes, SampleScenesEmitsTheLibrarysScenes) {
  // Every sampler param set away from its default, so a param bound to the wrong field shows.
  SamplerConfig cfg;
  cfg.min_objects = 2;
  cfg.max_objects = 5;
  cfg.gap = 0.03;
  cfg.margin = 0.04;
  cfg.reach_paths = false;
  cfg.workspace.region_min = Eigen::Vector2d(0.5, -0.1);
  cfg.workspace.region_max = Eigen::Vector2d(0.8, 0.7);
  cfg.workspace.start = Eigen::Vector3d(0.41, 0.31, 0.15);
  cfg.workspace.image_size = 40;
  cfg.workspace.camera_eye = Eigen::Vector3d(0.46, 0.31, 1.0);
  cfg.workspace.camera_target = Eigen::Vector3d(0.66, 0.29, -0.15);
  cfg.workspace.camera_fov_deg = 50.0;
  const auto out = NodeRun(registry(), "scene.SampleScenes", "scenes")
                       .param("objects", "ycb")
                       .param("count", 6)
                       .param("demos_per_scene", 2)
                       .param("first", 5)
                       .param("min_objects", 2)
                       .param("max_objects", 5)
                       .param("gap", 0.03)
                       .param("margin", 0.04)
                       .param("reach_paths", false)
                       .param("region", std::vector<double>{0.5, -0.1, 0.8, 0.7})
                       .param("start", std::vector<double>{0.41, 0.31, 0.15})
                       .param("image_size", 40)
                       .param("camera_eye", std::vector<double>{0.46, 0.31, 1.0})
                       .param("camera_target", std::vector<double>{0.66, 0.29, -0.15})
                       .param("camera_fov", 50)
                       .graph_seed(kGraphSeed)
                       .run();
  ASSERT_EQ(out.ticks(), 6);
  // Scene k is drawn from (node seed, first + k); demos_per_scene ticks share it.
  const std::uint64_t seed = cmpflow::node_seed(kGraphSeed, "scenes");
  for (int t = 0; t < 6; ++t) {
    const SampledScene s = sample_scene(scene_test::ycb(), cfg, derive_seed(seed, 5 + t / 2));
    EXPECT_TRUE(out.packet<Scene>("scene", t) == s.scene) << "tick " << t;
    EXPECT_EQ(out.packet<Task>("task", t), s.task) << "tick " << t;
  }
  EXPECT_EQ(out.packet<Scene>("scene", 0).camera.width, 40);
}

TEST(SceneNodes, SampleScenesRefusesADegenerateCameraBeforeTheFirstTick) {
  // In open(): the message has no "on tick 0".
  EXPECT_THAT(message_of([] {
                NodeRun(registry(), "scene.SampleScenes")
                    .param("camera_eye", std::vector<double>{0.65, 0.30, -0.155})
                    .run();
              }),
              HasSubstr("(scene.SampleScenes) failed: camera: eye and target coincide"));
  EXPECT_THAT(NodeRun(registry(), "scene.SampleScenes").param("max_objects", 12).error(),
              HasSubstr("has 9 classes"));
}

TEST(SceneNodes, RenderDrawsWhatTheLibraryDraws) {
  const auto [scene, task] = library_scenes(3);
  const auto out = NodeRun(registry(), "scene.Render", "render")
                       .packets_of("scene", scene)
                       .packets_of("task", task)
                       .param("supersample", 2)
                       .param("light_jitter", 0.2)
                       .param("colour_jitter", 0.1)
                       .param("noise", 3.0)
                       .param("shadows", false)
                       .graph_seed(kGraphSeed)
                       .run();
  RenderConfig cfg;
  cfg.supersample = 2;
  cfg.light_jitter = 0.2;
  cfg.colour_jitter = 0.1;
  cfg.noise = 3.0;
  cfg.shadows = false;
  const std::uint64_t seed = cmpflow::node_seed(kGraphSeed, "render");
  for (int t = 0; t < 3; ++t) {
    const Rendered r =
        render_scene(scene[t], task[t].target_class, cfg, cmpflow::tick_seed(seed, t));
    const Image& image = out.packet<Image>("image", t);
    EXPECT_EQ(cv::norm(image.rgb, r.image.rgb, cv::NORM_INF), 0.0) << "tick " << t;
    EXPECT_EQ(image.target_box, r.bbox) << "tick " << t;
  }
}

TEST(SceneNodes, PlanDemonstrationPlansWhatTheLibraryPlans) {
  const auto [scene, task] = library_scenes(3);
  const auto out = NodeRun(registry(), "scene.PlanDemonstration", "plan")
                       .packets_of("scene", scene)
                       .packets_of("task", task)
                       .param("planner", "prm")
                       .param("margin", 0.025)
                       .param("approach_height", 0.06)
                       .param("samples", 25)
                       .param("noise", 0.02)
                       .param("max_iterations", 5000)
                       .param("simplify_rounds", 2)
                       .param("bspline", false)
                       .param("reach", false)
                       .graph_seed(kGraphSeed)
                       .run();
  PlannerConfig cfg;
  cfg.planner = "prm";
  cfg.margin = 0.025;
  cfg.approach_height = 0.06;
  cfg.samples = 25;
  cfg.noise = 0.02;
  cfg.max_iterations = 5000;
  cfg.simplify_rounds = 2;
  cfg.bspline = false;
  cfg.reach = false;
  const std::uint64_t seed = cmpflow::node_seed(kGraphSeed, "plan");
  for (int t = 0; t < 3; ++t) {
    // The first attempt's seed (a retry would use the next stream).
    const Demonstration d = plan_demonstration(scene[t], task[t].target_class, cfg,
                                               derive_seed(cmpflow::tick_seed(seed, t), 0));
    EXPECT_EQ(out.packet<Trajectory>("trajectory", t).positions, d.positions) << "tick " << t;
    EXPECT_EQ(out.packet<Goal>("goal", t).position.head<3>(), d.goal) << "tick " << t;
  }
}

// An empty split (val: 0) is written, with the phase samples of the others.
// Scene, task, image and trajectory packets of n library scenes (rendered and planned by the
// library), as BuildDataset receives them.
struct Demonstrations {
  std::vector<Scene> scene;
  std::vector<Task> task;
  std::vector<Image> image;
  std::vector<Trajectory> trajectory;
};
Demonstrations library_demonstrations(int n) {
  auto [scene, task] = library_scenes(n);
  Demonstrations out{scene, task, {}, {}};
  PlannerConfig pcfg;
  pcfg.samples = 20;
  for (int k = 0; k < n; ++k) {
    out.image.push_back(render_scene(scene[k], task[k].target_class, RenderConfig(), k).image);
    const Demonstration d = plan_demonstration(scene[k], task[k].target_class, pcfg, k);
    Trajectory t;
    t.phase = d.phase;
    t.positions = d.positions;
    out.trajectory.push_back(t);
  }
  return out;
}

TEST(SceneNodes, BuildDatasetWritesAnEmptySplitAndLoadDatasetReadsIt) {
  const Demonstrations demos = library_demonstrations(3);
  const fs::path dir = temp_dir() / "build";
  const auto out = NodeRun(registry(), "scene.BuildDataset")
                       .packets_of("scene", demos.scene)
                       .packets_of("task", demos.task)
                       .packets_of("image", demos.image)
                       .packets_of("trajectory", demos.trajectory)
                       .param("train", 2)
                       .param("val", 0)
                       .param("test", 1)
                       .param("name", "tiny")
                       .artifacts_dir(dir)
                       .run();
  const Dataset& d = out.value<Dataset>("dataset");
  EXPECT_EQ(d.path, dir / "tiny.h5");
  EXPECT_EQ(d.counts, (std::vector<std::int64_t>{2, 0, 1}));
  EXPECT_EQ(read_split(d.path, "test").trajectories.at(0), demos.trajectory[2].positions);

  EXPECT_THAT(NodeRun(registry(), "scene.LoadDataset").error(),
              HasSubstr("required param 'path' was not given"));
  const auto loaded = NodeRun(registry(), "scene.LoadDataset").param("path", d.path.string()).run();
  EXPECT_EQ(loaded.value<Dataset>("dataset").counts, d.counts);
  EXPECT_THAT(
      NodeRun(registry(), "scene.LoadDataset").param("path", (dir / "none.h5").string()).error(),
      HasSubstr("does not exist"));
}

// A tiny dataset file (2 train, 1 val, 0 test) of library scenes, its goals the targets' grasp
// points (BuildDataset's default).
Dataset tiny_dataset(const fs::path& dir) {
  const Demonstrations demos = library_demonstrations(3);
  return NodeRun(registry(), "scene.BuildDataset")
      .packets_of("scene", demos.scene)
      .packets_of("task", demos.task)
      .packets_of("image", demos.image)
      .packets_of("trajectory", demos.trajectory)
      .param("train", 2)
      .param("val", 1)
      .param("test", 0)
      .param("name", "crops")
      .artifacts_dir(dir)
      .run()
      .value<Dataset>("dataset");
}

TEST(SceneNodes, RenderCropsCropsEveryDemonstrationAroundItsJitteredGoal) {
  const Dataset d = tiny_dataset(temp_dir() / "crops");
  const auto exact = NodeRun(registry(), "scene.RenderCrops")
                         .input("dataset", d)
                         .param("jitter", 0.0)
                         .param("factor", 4.0)
                         .param("window", 0.1)
                         .run()
                         .value<CropSet>("crops");
  ASSERT_EQ(exact.splits.size(), 2u);
  EXPECT_EQ(exact.spec.window, 0.1);
  for (const char* name : {"train", "val"}) {
    const DatasetSplit split = read_split(d.path, name);
    const auto& c = exact.split(name);
    ASSERT_EQ(c.crops.size(), static_cast<std::size_t>(split.size())) << name;
    for (std::int64_t i = 0; i < split.size(); ++i) {
      const Eigen::Vector3d goal = split.goals.row(i).transpose();
      EXPECT_EQ(c.centres[i], goal);
      EXPECT_EQ(c.crops[i].camera, crop_camera(split.scenes[i].camera, goal, CropSpec{4.0, 0.1}));
      EXPECT_EQ(c.crops[i].rgb.cols, c.crops[i].camera.width);
      EXPECT_EQ(c.crops[i].rgb.type(), CV_8UC3);
    }
  }
  const auto moved = NodeRun(registry(), "scene.RenderCrops")
                         .input("dataset", d)
                         .param("jitter", 0.02)
                         .run()
                         .value<CropSet>("crops");
  const DatasetSplit train = read_split(d.path, "train");
  for (std::int64_t i = 0; i < train.size(); ++i) {
    const Eigen::Vector3d off = moved.split("train").centres[i] - train.goals.row(i).transpose();
    EXPECT_LE(off.head<2>().cwiseAbs().maxCoeff(), 0.02);
    EXPECT_GT(off.head<2>().norm(), 0.0);
    EXPECT_EQ(off.z(), 0.0);
  }
  EXPECT_THAT(NodeRun(registry(), "scene.RenderCrops")
                  .input("dataset", d)
                  .param("splits", "train,nope")
                  .error(),
              HasSubstr("nope"));
}

TEST(SceneNodes, RenderCropLooksWhereThePerceptionSaysAndNowhereElse) {
  const auto [scene, task] = library_scenes(3);
  std::vector<Perception> seen;
  seen.push_back(perceive_ground_truth(scene[0], task[0].target_class));
  seen.push_back(Perception());  // nothing found
  seen.push_back(perceive_ground_truth(scene[2], task[2].target_class));
  seen.back().grasp_point = Eigen::Vector3d(40.0, 30.0, -0.1);  // far off the camera's image
  const auto out = NodeRun(registry(), "scene.RenderCrop", "look")
                       .packets_of("scene", scene)
                       .packets_of("perception", seen)
                       .param("factor", 4.0)
                       .graph_seed(kGraphSeed)
                       .run();
  Scene view = scene[0];
  view.camera = crop_camera(scene[0].camera, seen[0].grasp_point, CropSpec{4.0, 0.12});
  const Image expected =
      render_scene(view, -1, RenderConfig(), cmpflow::tick_seed(cmpflow::node_seed(kGraphSeed, "look"), 0))
          .image;
  const Image& crop = out.packet<Image>("crop", 0);
  EXPECT_EQ(crop.camera, view.camera);
  EXPECT_EQ(cv::norm(crop.rgb, expected.rgb, cv::NORM_INF), 0.0);
  EXPECT_FALSE(crop.has_target());  // pixels only: no ground truth travels to the actor
  EXPECT_TRUE(out.packet<Image>("crop", 1).rgb.empty());
  EXPECT_TRUE(out.packet<Image>("crop", 2).rgb.empty());  // a point it cannot crop: no crop
}

}  // namespace
