// The primitives nodes in real graphs, run in-process by cmpflow::Session: demonstrations ->
// weights in both spaces -> reconstruction and DMP rollouts; distribution -> conditioning ->
// samples; and a graph error naming the node, its type and its line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmpflow/session.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cmpflow/types/weights.hpp>
#include <filesystem>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/position.hpp"

namespace cmpflow::primitives {
namespace {

using ::testing::HasSubstr;

Session& session() {
  static Session* s = [] {
    auto* session = new Session({}, false);
    const std::filesystem::path dir = CMPFLOW_PLUGIN_DIR;
    load_plugin_file(session->registry(), dir / "libcmpflow_common_types.so");
    load_plugin_file(session->registry(), dir / "libcmpflow_primitives.so");
    return session;
  }();
  return *s;
}

RunResult run(const std::string& yaml) {
  RunOptions o;
  o.threads = 2;
  o.write_run_dir = false;
  return session().run(session().check_text(yaml, {}, "p.yaml"), o);
}

const common::Trajectory& traj(const RunResult& r, const std::string& out, std::size_t i) {
  return r.outputs.at(out).packets.at(i).get<common::Trajectory>();
}

TEST(PrimitivesGraph, FitReconstructAndIntegrateBothSpaces) {
  const auto r = run(R"(cmpflow: 1
name: primitives-roundtrip
seed: 3
nodes:
  demos: {type: primitives.SyntheticDemos, params: {count: 6, start: [0.6, 0.2, 0.3]}}
  pos: {type: primitives.FitWeights, inputs: {trajectory: demos.trajectory}}
  force:
    type: primitives.FitWeights
    inputs: {trajectory: demos.trajectory}
    params: {space: force}
  rec: {type: primitives.Reconstruct, inputs: {weights: pos.weights}}
  roll:
    type: primitives.Integrate
    inputs: {weights: force.weights, goal: force.goal}
    params: {start: [0.6, 0.2, 0.3], duration: 0.99, dt: 0.01}
outputs:
  demos: demos.trajectory
  rec: rec.trajectory
  roll: roll.trajectory
)");
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.outputs.at("demos").packets.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& demo = traj(r, "demos", i);
    EXPECT_LT(path_error(traj(r, "rec", i).positions, demo.positions).max, 1e-3) << i;
    const auto& roll = traj(r, "roll", i);
    EXPECT_LT(path_error(roll.positions.topRows(100), demo.positions).max, 5e-3) << i;
    EXPECT_LT((roll.positions.bottomRows(1) - demo.positions.bottomRows(1)).norm(), 1e-3) << i;
  }
  // The demonstrations differ (seeded per tick), so the test is not six times the same path.
  EXPECT_GT(path_error(traj(r, "demos", 0).positions, traj(r, "demos", 1).positions).max, 1e-3);
}

TEST(PrimitivesGraph, DistributionConditionedOnAViaPointThenSampled) {
  // SyntheticDemos' family at s = 0.5: mid (1.0, 0.5, 0.3) + side * (-0.6, 0.8, 0) + lift * z,
  // side in [-0.15, 0.15], lift in [0, 0.1]. The via-point has side 0.1 and lift 0.08, about
  // 0.07 m from the family's mean there.
  const auto r = run(R"(cmpflow: 1
name: primitives-promp
seed: 5
nodes:
  demos: {type: primitives.SyntheticDemos, params: {count: 40}}
  fit: {type: primitives.FitWeights, inputs: {trajectory: demos.trajectory}}
  dist: {type: primitives.FitDistribution, inputs: {weights: fit.weights}}
  cond:
    type: primitives.Condition
    inputs: {distribution: dist.distribution}
    params: {phases: [0.5], points: [0.94, 0.58, 0.38], sigma: 0.001}
  draw: {type: primitives.Sample, inputs: {distribution: cond.distribution}, params: {count: 8}}
  rec: {type: primitives.Reconstruct, inputs: {weights: draw.weights}, params: {samples: 101}}
  prior: {type: primitives.Sample, inputs: {distribution: dist.distribution}, params: {count: 1, mean: true}}
  prior_rec: {type: primitives.Reconstruct, inputs: {weights: prior.weights}, params: {samples: 101}}
outputs:
  rec: rec.trajectory
  prior: prior_rec.trajectory
)");
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.outputs.at("rec").packets.size(), 8u);
  const Eigen::RowVector3d via(0.94, 0.58, 0.38);
  EXPECT_GT((traj(r, "prior", 0).positions.row(50) - via).norm(), 0.04);
  for (std::size_t i = 0; i < 8; ++i) {
    const auto& p = traj(r, "rec", i).positions;
    EXPECT_LT((p.row(50) - via).norm(), 5e-3) << i;
    EXPECT_LT((p.row(100) - Eigen::RowVector3d(1.4, 0.8, 0.3)).norm(), 5e-3) << i;
  }
}

TEST(PrimitivesGraph, ANodeErrorNamesTheNodeAndTheCause) {
  const auto r = run(R"(cmpflow: 1
name: primitives-error
nodes:
  demos: {type: primitives.SyntheticDemos, params: {count: 2, samples: 10}}
  fit: {type: primitives.FitWeights, inputs: {trajectory: demos.trajectory}}
)");
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("fit"));
  EXPECT_THAT(r.error, HasSubstr("trajectory has 10 samples, too few for 15 kernels"));
}

}  // namespace
}  // namespace cmpflow::primitives
