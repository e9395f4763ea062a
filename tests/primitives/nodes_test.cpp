// Each primitives node on inputs the test makes, through the real registry: what it outputs, and
// that every bad input is refused with a message naming the node, the tick and the sizes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/common/goal.hpp>
#include <cmpflow/common/policy.hpp>
#include <cmpflow/common/trajectory.hpp>
#include <cmpflow/common/weights.hpp>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/position.hpp"
#include "node_harness.hpp"
#include "paths.hpp"

namespace cmpflow::primitives {
namespace {

using testing::FakeContext;
using ::testing::HasSubstr;
using testing::run_once;

common::Trajectory demo(Eigen::Index samples = 100) {
  common::Trajectory t;
  t.phase = RbfBasis::uniform_phase(samples);
  t.positions = testing::curved_path(t.phase);
  return t;
}

common::Goal goal_of(const Eigen::VectorXd& p) {
  common::Goal g;
  g.position = p;
  return g;
}

common::Weights fitted(const std::string& space) {
  FakeContext ctx("primitives.FitWeights", {{"space", space}});
  ctx.set("trajectory", "Trajectory", demo());
  EXPECT_EQ(run_once(ctx), "");
  return ctx.out<common::Weights>("weights");
}

TEST(FitWeightsNode, FitsBothSpacesAndEmitsTheLastPointAsGoal) {
  for (const char* space : {"position", "force"}) {
    FakeContext ctx("primitives.FitWeights", {{"space", std::string(space)}});
    ctx.set("trajectory", "Trajectory", demo());
    ASSERT_EQ(run_once(ctx), "");
    const auto& w = ctx.out<common::Weights>("weights");
    EXPECT_EQ(w.w.size(), 45);
    EXPECT_EQ(w.basis, (common::BasisSpec{15, 1.5, 3}));
    EXPECT_EQ(w.space,
              std::string(space) == "force" ? common::Space::kForce : common::Space::kPosition);
    const auto& g = ctx.out<common::Goal>("goal");
    EXPECT_EQ(g.source, common::GoalSource::kLastPoint);
    EXPECT_EQ(g.position, demo().positions.row(99).transpose());
  }
  EXPECT_EQ(fitted("force").stiffness, 64.0);
  EXPECT_EQ(fitted("force").damping, 24.0);
}

// reference: min_jerk travels with the weights, and MakePolicy integrates them with it: fitted
// to a straight minimum-jerk path, the weights are close to zero, and the policy run to another
// goal goes straight there (without the reference, the same weights would not move the arm along
// a line at all).
TEST(FitWeightsNode, MinJerkReferenceTravelsWithTheWeights) {
  common::Trajectory t = demo();
  const Eigen::Vector3d a(0.5, 0.0, 0.3), b(1.3, 0.6, 0.1);
  t.positions = testing::min_jerk_path(t.phase, a, b);
  FakeContext with("primitives.FitWeights",
                   {{"space", std::string("force")}, {"reference", std::string("min_jerk")}});
  with.set("trajectory", "Trajectory", t);
  ASSERT_EQ(run_once(with), "");
  const auto& w = with.out<common::Weights>("weights");
  EXPECT_TRUE(w.min_jerk_reference);
  EXPECT_FALSE(fitted("force").min_jerk_reference);
  FakeContext without("primitives.FitWeights", {{"space", std::string("force")}});
  without.set("trajectory", "Trajectory", t);
  ASSERT_EQ(run_once(without), "");
  const auto& w0 = without.out<common::Weights>("weights");
  // (What remains is the derivative filter's error, spread over the overlapping kernels.)
  EXPECT_LT(w.w.cwiseAbs().maxCoeff(), 0.1 * w0.w.cwiseAbs().maxCoeff());

  const Eigen::Vector3d goal(0.9, -0.3, 0.0);
  FakeContext make("primitives.MakePolicy", {});
  make.set("weights", "Weights", w);
  ASSERT_EQ(run_once(make), "");
  auto run = make.out<common::PolicyHandle>("policy").policy->start(a, goal, 1.0);
  Eigen::VectorXd x = a, v;
  double off_line = 0.0;
  const Eigen::Vector3d d = (goal - a).normalized();
  for (int i = 0; i < 1000 && run->step(0.01, nullptr, nullptr, nullptr, x, v); ++i) {
    const Eigen::Vector3d p = x - a;
    off_line = std::max(off_line, (p - p.dot(d) * d).norm());
  }
  EXPECT_LT((x - goal).norm(), 2e-3);
  EXPECT_LT(off_line, 5e-3);
}

TEST(FitWeightsNode, MinJerkTimeLawRetimesBeforeFitting) {
  common::Trajectory t = demo();
  t.positions = testing::min_jerk_path(t.phase, {0.5, 0.0, 0.3}, {1.3, 0.6, 0.1});
  // A straight path at constant speed: retimed, it is the minimum-jerk path.
  common::Trajectory constant = t;
  for (Eigen::Index i = 0; i < 100; ++i) {
    constant.positions.row(i) =
        (Eigen::RowVector3d(0.5, 0.0, 0.3) + t.phase(i) * Eigen::RowVector3d(0.8, 0.6, -0.2));
  }
  FakeContext ctx("primitives.FitWeights", {{"time_law", std::string("min_jerk")}});
  ctx.set("trajectory", "Trajectory", constant);
  ASSERT_EQ(run_once(ctx), "");
  const auto& w = ctx.out<common::Weights>("weights");
  const RbfBasis basis(15, 1.5, 3);
  EXPECT_LT(path_error(basis.evaluate(w.w, t.phase), t.positions).max, 1e-3);
  EXPECT_GT(path_error(constant.positions, t.positions).max, 0.05);
}

TEST(FitWeightsNode, BadTrajectoriesAreRefusedWithSizes) {
  auto error = [](common::Trajectory t, std::vector<std::pair<std::string, ParamValue>> p = {}) {
    FakeContext ctx("primitives.FitWeights", std::move(p), 4);
    ctx.set("trajectory", "Trajectory", std::move(t));
    return run_once(ctx);
  };
  EXPECT_EQ(error(demo(10)),
            "primitives.FitWeights (node 'n', tick 4): trajectory has 10 samples, too few for 15 "
            "kernels (need at least as many samples as kernels)");
  common::Trajectory t = demo();
  t.positions(17, 2) = NAN;
  EXPECT_EQ(error(t),
            "primitives.FitWeights (node 'n', tick 4): input 'trajectory' has a non-finite "
            "position at sample 17, dim 2");
  t = demo();
  t.phase.conservativeResize(90);
  EXPECT_EQ(error(t),
            "primitives.FitWeights (node 'n', tick 4): input 'trajectory' has 90 phase samples "
            "for 100 positions (100 x 3); they must match");
  t = demo();
  t.phase(50) = 0.1;
  EXPECT_EQ(error(t),
            "primitives.FitWeights (node 'n', tick 4): phase must be non-decreasing "
            "within [0, 1]; sample 50 is 0.100000");
  t = demo();
  t.phase(51) = t.phase(50);  // fine for a position fit, not for derivatives
  EXPECT_EQ(error(t), "");
  EXPECT_EQ(error(t, {{"space", std::string("force")}}),
            "primitives.FitWeights (node 'n', tick 4): phase must be strictly increasing for "
            "derivatives; sample 51 is not above sample 50");
  EXPECT_THAT(error(demo(20), {{"space", std::string("force")},
                               {"kernels", std::int64_t{5}},
                               {"derivative_window", std::int64_t{12}}}),
              HasSubstr("trajectory has 20 samples, too few for force-space derivatives over a "
                        "window of 25"));
}

TEST(ReconstructNode, ReproducesThePathAndRefusesForceSpace) {
  FakeContext ctx("primitives.Reconstruct", {{"duration", 2.0}});
  ctx.set("weights", "Weights", fitted("position"));
  ASSERT_EQ(run_once(ctx), "");
  const auto& t = ctx.out<common::Trajectory>("trajectory");
  EXPECT_LT(path_error(t.positions, demo().positions).max, 1e-3);
  EXPECT_DOUBLE_EQ(t.times(99), 2.0);
  FakeContext bad("primitives.Reconstruct", {});
  bad.set("weights", "Weights", fitted("force"));
  EXPECT_THAT(run_once(bad), HasSubstr("primitives.Reconstruct (node 'n', tick 0): weights are "
                                       "in force space"));
  common::Weights w = fitted("position");
  w.basis.dims = 2;
  FakeContext sizes("primitives.Reconstruct", {});
  sizes.set("weights", "Weights", w);
  EXPECT_EQ(run_once(sizes),
            "primitives.Reconstruct (node 'n', tick 0): weights have 45 entries, their basis (15 "
            "kernels x 2 dims) needs 30");
}

TEST(IntegrateNode, RollsOutToTheGoalAndChecksPoints) {
  const common::Trajectory d = demo();
  const Eigen::VectorXd start = d.positions.row(0).transpose();
  const Eigen::VectorXd end = d.positions.row(99).transpose();
  FakeContext ctx(
      "primitives.Integrate",
      {{"start", std::vector<double>(start.data(), start.data() + 3)}, {"duration", 0.99}});
  ctx.set("weights", "Weights", fitted("force")).set("goal", "Goal", goal_of(end));
  ASSERT_EQ(run_once(ctx), "");
  const auto& t = ctx.out<common::Trajectory>("trajectory");
  EXPECT_LT(path_error(t.positions.topRows(100), d.positions).max, 5e-3);
  EXPECT_LT((t.positions.bottomRows(1).transpose() - end).norm(), 1e-3);
  EXPECT_EQ(t.times.size(), t.positions.rows());

  FakeContext wrong("primitives.Integrate", {{"start", std::vector<double>{0.1, 0.2}}});
  wrong.set("weights", "Weights", fitted("force")).set("goal", "Goal", goal_of(end));
  EXPECT_EQ(run_once(wrong),
            "primitives.Integrate (node 'n', tick 0): start has 2 coordinates, the weights have 3 "
            "dims");
  FakeContext bad_goal("primitives.Integrate", {{"start", std::vector<double>{0, 0, 0}}});
  bad_goal.set("weights", "Weights", fitted("force"))
      .set("goal", "Goal", goal_of(Eigen::Vector4d(1, 2, 3, 4)));
  EXPECT_EQ(run_once(bad_goal),
            "primitives.Integrate (node 'n', tick 0): goal has 4 coordinates, the weights have 3 "
            "dims");
  FakeContext nan_goal("primitives.Integrate", {{"start", std::vector<double>{0, 0, 0}}});
  nan_goal.set("weights", "Weights", fitted("force"))
      .set("goal", "Goal", goal_of(Eigen::Vector3d(1, NAN, 3)));
  EXPECT_EQ(run_once(nan_goal), "primitives.Integrate (node 'n', tick 0): goal is not finite");
  FakeContext missing("primitives.Integrate", {});
  missing.set("weights", "Weights", fitted("force"));
  EXPECT_THAT(run_once(missing), HasSubstr("no start: wire the 'start' input or set the 'start' "
                                           "param (3 coordinates)"));
  FakeContext position("primitives.Integrate", {});
  position.set("weights", "Weights", fitted("position"));
  EXPECT_THAT(run_once(position), HasSubstr("weights are in position space"));
}

TEST(MakePolicyNode, MakesClosedAndOpenLoopPolicies) {
  const common::Trajectory d = demo();
  const Eigen::VectorXd end = d.positions.row(99).transpose();
  FakeContext ctx("primitives.MakePolicy", {});
  ctx.set("weights", "Weights", fitted("force")).set("goal", "Goal", goal_of(end));
  ASSERT_EQ(run_once(ctx), "");
  const auto& h = ctx.out<common::PolicyHandle>("policy");
  ASSERT_TRUE(h.policy);
  EXPECT_TRUE(h.policy->closed_loop());
  // Started with an empty goal, it uses the default one from the `goal` input.
  auto run = h.policy->start(d.positions.row(0).transpose(), Eigen::VectorXd(), 1.0);
  Eigen::VectorXd x, v;
  int steps = 0;
  while (run->step(0.01, nullptr, nullptr, nullptr, x, v) && steps < 1000) ++steps;
  EXPECT_LT((x - end).norm(), 1e-3);

  FakeContext open("primitives.MakePolicy", {});
  open.set("weights", "Weights", fitted("position"));
  ASSERT_EQ(run_once(open), "");
  EXPECT_FALSE(open.out<common::PolicyHandle>("policy").policy->closed_loop());

  FakeContext bad("primitives.MakePolicy", {});
  bad.set("weights", "Weights", fitted("force"))
      .set("goal", "Goal", goal_of(Eigen::Vector2d(1, 2)));
  EXPECT_EQ(run_once(bad),
            "primitives.MakePolicy (node 'n', tick 0): goal has 2 coordinates, the weights have 3 "
            "dims");
}

common::WeightDistribution distribution() {
  FakeContext ctx("primitives.FitDistribution", {});
  auto node = ctx.make_node();
  node->open(ctx);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 30; ++i) {
    ctx.set_tick(i);
    common::Trajectory t = demo();
    t.positions = testing::curved_path(t.phase, 0.15 * u(rng), 0.1 + 0.05 * u(rng), 0.03 * u(rng));
    FakeContext fit("primitives.FitWeights", {});
    fit.set("trajectory", "Trajectory", t);
    EXPECT_EQ(run_once(fit), "");
    ctx.set("weights", "Weights", fit.out<common::Weights>("weights"));
    node->process(ctx);
  }
  ctx.set_tick(-1);
  node->close(ctx);
  return ctx.out<common::WeightDistribution>("distribution");
}

TEST(DistributionNodes, FitConditionSample) {
  const common::WeightDistribution d = distribution();
  EXPECT_EQ(d.mean.size(), 45);
  EXPECT_NEAR(d.observation_variance, 1e-6, 1e-18);
  // Condition on a goal at s = 1 from the family, beyond the drawn range.
  Eigen::VectorXd one(1);
  one << 1.0;
  Eigen::VectorXd s_mid(1);
  s_mid << 0.5;
  const Eigen::VectorXd mid = testing::curved_path(s_mid, 0.22, 0.16, 0.0).row(0).transpose();
  FakeContext cond("primitives.Condition",
                   {{"phases", std::vector<double>{0.5}},
                    {"points", std::vector<double>(mid.data(), mid.data() + 3)},
                    {"sigma", 1e-4}});
  cond.set("distribution", "WeightDistribution", d);
  ASSERT_EQ(run_once(cond), "");
  const auto& post = cond.out<common::WeightDistribution>("distribution");
  const RbfBasis basis(15, 1.5, 3);
  EXPECT_LT((basis.evaluate(post.mean, s_mid).row(0).transpose() - mid).norm(), 2e-3);
  EXPECT_GT((basis.evaluate(d.mean, s_mid).row(0).transpose() - mid).norm(), 0.02);

  FakeContext sample("primitives.Sample", {{"count", std::int64_t{3}}});
  sample.set("distribution", "WeightDistribution", post);
  auto node = sample.make_node();
  node->open(sample);
  EXPECT_EQ(sample.ticks(), 3);
  for (int i = 0; i < 3; ++i) {
    sample.set_tick(i);
    node->process(sample);
  }
  const auto& w0 = sample.out<common::Weights>("weights", 0);
  const auto& w1 = sample.out<common::Weights>("weights", 1);
  EXPECT_EQ(w0.space, common::Space::kPosition);
  EXPECT_GT((w0.w - w1.w).norm(), 0.0);  // per-tick seeds differ
  // A draw of the conditioned distribution passes near the via-point too.
  EXPECT_LT((basis.evaluate(w0.w, s_mid).row(0).transpose() - mid).norm(), 5e-3);
}

TEST(DistributionNodes, BadInputsAreRefused) {
  const common::WeightDistribution d = distribution();
  FakeContext count("primitives.Condition", {{"phases", std::vector<double>{0.5}},
                                             {"points", std::vector<double>{1.0, 2.0}}});
  count.set("distribution", "WeightDistribution", d);
  EXPECT_EQ(run_once(count),
            "primitives.Condition (node 'n', tick 0): 'points' has 2 numbers for 1 phases of 3 "
            "dims (expected 3)");
  FakeContext none("primitives.Condition", {});
  none.set("distribution", "WeightDistribution", d);
  EXPECT_THAT(run_once(none), HasSubstr("no via-points"));
  common::WeightDistribution broken = d;
  broken.cov.conservativeResize(44, 44);
  FakeContext sizes("primitives.Sample", {});
  sizes.set("distribution", "WeightDistribution", broken);
  EXPECT_EQ(run_once(sizes),
            "primitives.Sample (node 'n', tick 0): distribution has a mean of 45 entries and a "
            "covariance of 44 x 44 for 15 kernels x 3 dims (45)");
  FakeContext mixed("primitives.FitDistribution", {});
  auto node = mixed.make_node();
  node->open(mixed);
  mixed.set("weights", "Weights", fitted("position"));
  node->process(mixed);
  mixed.set_tick(1);
  mixed.set("weights", "Weights", fitted("force"));
  try {
    node->process(mixed);
    ADD_FAILURE() << "mixed spaces accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("primitives.FitDistribution (node 'n', tick 1): weights differ from the "
                          "first tick's: 15 kernels x 3 dims, force space, here vs 15 x 3, "
                          "position at first"));
  }
}

}  // namespace
}  // namespace cmpflow::primitives
