// baxter.ExecuteEpisode in a graph, in-process through the built plugins: scenes sampled and
// demonstrations planned by the scene plugin are executed and judged. Planned demonstrations go
// around the other objects to the target's grasp point, so most should succeed; every outcome must
// carry its reason and paths. A trajectory of the wrong shape is a clear error naming the node.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmpflow/baxter/reach.hpp>
#include <cmpflow/session.hpp>
#include <cmpflow/types/outcome.hpp>
#include <cmpflow/types/reach_map.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <filesystem>

namespace {

const char* kGraph = R"(cmpflow: 1
name: baxter-graph-test
doc: plan and execute a few cube demonstrations
seed: 5
nodes:
  scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: 4, image_size: 32, min_objects: 3, max_objects: 4}
  perceive:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
  plan:
    type: scene.PlanDemonstration
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {samples: 40}
  execute:
    type: baxter.ExecuteEpisode
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             trajectory: plan.trajectory}
    params: {label: planned, render: true}
outputs:
  outcome: execute.outcome
)";

cmpflow::Session& session() {
  static cmpflow::Session* s = new cmpflow::Session;  // lives for the whole test program
  return *s;
}

TEST(BaxterGraph, PlannedDemonstrationsAreExecutedAndJudged) {
  if (session().registry().find_node("baxter.ExecuteEpisode") == nullptr ||
      session().registry().find_node("scene.PlanDemonstration") == nullptr) {
    GTEST_SKIP() << "baxter or scene plugin not found next to the build";
  }
  const auto g = session().check_text(kGraph);
  cmpflow::RunOptions o;
  o.threads = 2;
  o.use_cache = false;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cmpflow_baxter_graph_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  o.run_dir = dir;
  const auto r = session().run(g, o);
  ASSERT_TRUE(r.ok) << r.error;
  const auto& out = r.outputs.at("outcome");
  ASSERT_TRUE(out.stream);
  ASSERT_EQ(out.packets.size(), 4u);
  int success = 0;
  for (std::size_t i = 0; i < out.packets.size(); ++i) {
    const auto& oc = out.packets[i].get<cmpflow::common::Outcome>();
    EXPECT_EQ(oc.episode, static_cast<std::int64_t>(i));
    EXPECT_EQ(oc.label, "planned");
    EXPECT_FALSE(oc.reason.empty());
    EXPECT_EQ(oc.planned.rows(), 40);
    std::printf("episode %zu: %s: %s\n", i, cmpflow::common::to_string(oc.verdict),
                oc.reason.c_str());
    if (oc.verdict == cmpflow::common::Verdict::kSuccess) {
      ++success;
      EXPECT_TRUE(oc.lifted);
      EXPECT_LT(oc.approach_error_m, 0.02);
      EXPECT_EQ(oc.joints.cols(), 7);
      EXPECT_EQ(oc.executed.rows(), oc.joints.rows());
    }
  }
  EXPECT_GE(success, 3);
  // render: true drew one picture per episode under the node's artifacts.
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(
        std::filesystem::exists(dir / "execute" / ("episode_" + std::to_string(i) + ".png")))
        << i;
  }
}

const char* kPolicyGraph = R"(cmpflow: 1
name: baxter-policy-graph-test
doc: fit force-space weights to planned demonstrations and run them in closed loop
seed: 5
nodes:
  scenes:
    type: scene.SampleScenes
    params: {objects: cubes, count: 2, image_size: 32, min_objects: 3, max_objects: 4}
  perceive:
    type: scene.GroundTruthPerception
    inputs: {scene: scenes.scene, task: scenes.task}
  plan:
    type: scene.PlanDemonstration
    inputs: {scene: scenes.scene, task: scenes.task}
    params: {samples: 60, noise: 0.0}
  fit:
    type: primitives.FitWeights
    inputs: {trajectory: plan.trajectory}
    params: {space: force, reference: REFERENCE}
  policy:
    type: primitives.MakePolicy
    inputs: {weights: fit.weights, goal: fit.goal}
  execute:
    type: baxter.ExecutePolicy
    inputs: {scene: scenes.scene, task: scenes.task, perception: perceive.perception,
             policy: policy.policy, goal: plan.goal}
    params: {label: dmp}
outputs:
  outcome: execute.outcome
)";

TEST(BaxterGraph, ForceSpacePoliciesRunInClosedLoop) {
  for (const char* type :
       {"baxter.ExecutePolicy", "scene.PlanDemonstration", "primitives.MakePolicy"}) {
    if (session().registry().find_node(type) == nullptr) GTEST_SKIP() << type << " not found";
  }
  // Both force-space formulations (docs/primitives.md, "Reference"): eq. 4 as written and the
  // minimum-jerk reference the datasets use.
  for (const std::string reference : {"none", "min_jerk"}) {
    std::string text = kPolicyGraph;
    text.replace(text.find("REFERENCE"), 9, reference);
    const auto g = session().check_text(text);
    cmpflow::RunOptions o;
    o.threads = 2;
    o.use_cache = false;
    const auto r = session().run(g, o);
    ASSERT_TRUE(r.ok) << r.error;
    const auto& out = r.outputs.at("outcome");
    ASSERT_EQ(out.packets.size(), 2u);
    for (const auto& packet : out.packets) {
      const auto& oc = packet.get<cmpflow::common::Outcome>();
      std::printf("policy episode %lld: %s: %s\n", static_cast<long long>(oc.episode),
                  cmpflow::common::to_string(oc.verdict), oc.reason.c_str());
      EXPECT_EQ(oc.label, "dmp");
      // The DMP converges to the goal it was given: the approach ends at the grasp point.
      EXPECT_NE(oc.verdict, cmpflow::common::Verdict::kUnfeasible) << oc.reason;
      EXPECT_GE(oc.approach_error_m, 0.0);
      EXPECT_LT(oc.approach_error_m, 0.02) << oc.reason;
    }
  }
}

}  // namespace

namespace {

// baxter.ReachMap feeds scene.SampleScenes: the two plugins meet through a ReachMap value, and
// every sampled target is then one the arm's own IK reaches (and lifts) top-down.
TEST(BaxterGraph, ReachMapConstrainsSampledTargets) {
  if (session().registry().find_node("baxter.ReachMap") == nullptr ||
      session().registry().find_node("scene.SampleScenes") == nullptr) {
    FAIL() << "baxter or scene plugin not found next to the build";
  }
  const auto g = session().check_text(R"(cmpflow: 1
name: reach-map-test
seed: 3
nodes:
  reach: {type: baxter.ReachMap, params: {step: 0.04, min: [0.30, -0.30, -0.14], max: [1.0, 0.9, -0.10]}}
  scenes:
    type: scene.SampleScenes
    inputs: {reach: reach.reach}
    params: {objects: cubes, count: 12, image_size: 32, region: [0.3, -0.3, 1.0, 0.9]}
outputs: {scene: scenes.scene, task: scenes.task, reach: reach.reach}
)");
  cmpflow::RunOptions o;
  o.threads = 2;
  const auto r = session().run(g, o);
  ASSERT_TRUE(r.ok) << r.error;
  const auto& map = r.outputs.at("reach").value.get<cmpflow::common::ReachMap>();
  EXPECT_GT(map.reachable_fraction(), 0.1);
  EXPECT_LT(map.reachable_fraction(), 0.9);  // the region is larger than the arm's reach
  const auto& scenes = r.outputs.at("scene").packets;
  const auto& tasks = r.outputs.at("task").packets;
  ASSERT_EQ(scenes.size(), 12u);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto& scene = scenes[i].get<cmpflow::common::Scene>();
    const auto& task = tasks[i].get<cmpflow::common::Task>();
    for (const auto& o : scene.objects) {
      const Eigen::Vector3d p = cmpflow::common::grasp_point(o);
      EXPECT_TRUE(map.reachable_at(p)) << "object " << o.id << " of scene " << i;
      if (o.class_index == task.target_class) {
        EXPECT_TRUE(cmpflow::baxter::reachable_top_down(p, map.lift)) << "target of scene " << i;
      }
    }
  }
}

}  // namespace
