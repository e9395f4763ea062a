// The scene nodes in a graph, run in-process: sample -> render -> plan -> build dataset, on two
// threads; the file has the splits asked for, and the same seed gives the same bytes.
#include <gtest/gtest.h>

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/session.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;

const char* kGraph = R"(cmpflow: 1
name: scene-graph-test
doc: a tiny cube dataset
seed: 11
nodes:
  scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: 9, image_size: 48, demos_per_scene: 3}
  render:
    type: scene.Render
    inputs: {scene: scenes.scene, task: scenes.task}
  plan:
    type: scene.PlanDemonstration
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {samples: 30}
  data:
    type: scene.BuildDataset
    inputs: {scene: scenes.scene, task: scenes.task, image: render.image, trajectory: plan.trajectory, goal: plan.goal}
    params: {train: 5, val: 1, test: 3, name: tiny}
outputs:
  dataset: data.dataset
)";

fs::path root() {
  return cmpflow::test_support::scratch_dir("scene_graph");
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class SceneGraph : public ::testing::Test {
 protected:
  static cmpflow::Session& session() {
    static auto* session = new cmpflow::Session;  // lives for the whole test program
    return *session;
  }
  cmpflow::RunResult run(const std::string& yaml, const fs::path& dir,
                         const std::vector<cmpflow::Override>& sets = {}) {
    const auto g = session().check_text(yaml, sets);
    cmpflow::RunOptions o;
    o.threads = 2;
    o.run_dir = dir;
    o.use_cache = false;
    return session().run(g, o);
  }
  fs::path tmp(const std::string& name) {
    const fs::path d = root() / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }
};

TEST_F(SceneGraph, BuildsASplitDatasetReproducibly) {
  if (session().registry().find_node("scene.SampleScenes") == nullptr) {
    // Under CTest (CMPFLOW_BUILD_DIR set) the plugin must be there; run by hand, say how.
    ASSERT_EQ(std::getenv("CMPFLOW_BUILD_DIR"), nullptr) << "scene plugin not in the build tree";
    GTEST_SKIP() << "scene plugin not found: set CMPFLOW_BUILD_DIR=<build dir>";
  }
  const auto a = run(kGraph, tmp("a"));
  ASSERT_TRUE(a.ok) << a.error;
  const auto& d = a.outputs.at("dataset").value.get<cmpflow::common::Dataset>();
  EXPECT_EQ(d.counts, (std::vector<std::int64_t>{5, 1, 3}));
  EXPECT_EQ(d.samples, 30);
  EXPECT_EQ(d.image_width, 48);
  const auto train = cmpflow::common::read_split(d.path, "train");
  // demos_per_scene: 3 -> ticks 0..2 share a scene and target but the demonstrations differ.
  EXPECT_TRUE(train.scenes[0] == train.scenes[2]);
  EXPECT_EQ(train.tasks[0], train.tasks[2]);
  EXPECT_NE(train.trajectories[0], train.trajectories[2]);
  EXPECT_FALSE(train.scenes[0] == train.scenes[3]);
  for (std::int64_t i = 0; i < train.size(); ++i) {
    EXPECT_EQ((train.trajectories[i].row(29) - train.goals.row(i)).norm(), 0.0);
  }
  const auto b = run(kGraph, tmp("b"));
  ASSERT_TRUE(b.ok) << b.error;
  const auto& db = b.outputs.at("dataset").value.get<cmpflow::common::Dataset>();
  EXPECT_NE(d.path, db.path);
  EXPECT_EQ(bytes(d.path), bytes(db.path));
  // Another graph seed, another dataset.
  std::string other = kGraph;
  other.replace(other.find("seed: 11"), 8, "seed: 12");
  const auto c = run(other, tmp("c"));
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_NE(bytes(d.path),
            bytes(c.outputs.at("dataset").value.get<cmpflow::common::Dataset>().path));
}

// SampleScenes' `first`: scene k is drawn from (seed, first + k), so a run from first = 1 gives
// the same scenes shifted by one, and ranges apart give disjoint sets (validation vs test).
TEST_F(SceneGraph, FirstShiftsTheSceneIndex) {
  if (session().registry().find_node("scene.SampleScenes") == nullptr) GTEST_SKIP();
  const auto a = run(kGraph, tmp("first0"), {cmpflow::parse_override("scenes.demos_per_scene=1")});
  const auto b = run(kGraph, tmp("first1"),
                     {cmpflow::parse_override("scenes.demos_per_scene=1"),
                      cmpflow::parse_override("scenes.first=1")});
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_TRUE(b.ok) << b.error;
  const auto sa = cmpflow::common::read_split(
      a.outputs.at("dataset").value.get<cmpflow::common::Dataset>().path, "train");
  const auto sb = cmpflow::common::read_split(
      b.outputs.at("dataset").value.get<cmpflow::common::Dataset>().path, "train");
  for (int i = 0; i + 1 < 5; ++i) {
    EXPECT_TRUE(sb.scenes[i] == sa.scenes[i + 1]) << "scene " << i;
    EXPECT_FALSE(sb.scenes[i] == sa.scenes[i]) << "scene " << i;
  }
}

TEST_F(SceneGraph, WrongCountsAndBadParamsAreClearErrors) {
  if (session().registry().find_node("scene.SampleScenes") == nullptr) GTEST_SKIP();
  const auto r = run(kGraph, tmp("d"), {cmpflow::parse_override("data.test=4")});
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("got 9 demonstrations, but train + val + test = 10"), std::string::npos)
      << r.error;
  const auto bad = run(kGraph, tmp("e"), {cmpflow::parse_override("scenes.objects=cubez")});
  ASSERT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("did you mean 'cubes'"), std::string::npos) << bad.error;
  const auto many = run(kGraph, tmp("f"), {cmpflow::parse_override("scenes.max_objects=12")});
  ASSERT_FALSE(many.ok);
  EXPECT_NE(many.error.find("has 9 classes"), std::string::npos) << many.error;
}

}  // namespace
