// Each primitives node on inputs the test makes, through the real registry and the framework's
// node test harness (cmpflow::testkit::NodeRun): what it outputs, that its params reach it, and
// that every bad input is refused with a message naming the node, the tick and the sizes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/policy/policy.hpp>
#include <cmpflow/testing.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cmpflow/types/weights.hpp>
#include <random>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/position.hpp"
#include "paths.hpp"
#include "registry.hpp"

namespace cmpflow::primitives {
namespace {

using ::testing::HasSubstr;
using testkit::NodeRun;

NodeRun node(const std::string& type) { return NodeRun(testing::registry(), type, "n"); }

// The error a graph run reports: "node 'n' (type) failed: on tick t: <the node's message>".
std::string failure(NodeRun run) {
  try {
    run.run();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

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
  const auto out = node("primitives.FitWeights")
                       .param("space", space)
                       .packets_of<common::Trajectory>("trajectory", {demo()})
                       .run();
  return out.packet<common::Weights>("weights", 0);
}

TEST(FitWeightsNode, FitsBothSpacesAndEmitsTheLastPointAsGoal) {
  for (const char* space : {"position", "force"}) {
    const auto out = node("primitives.FitWeights")
                         .param("space", space)
                         .packets_of<common::Trajectory>("trajectory", {demo()})
                         .run();
    const auto& w = out.packet<common::Weights>("weights", 0);
    EXPECT_EQ(w.w.size(), 45);
    EXPECT_EQ(w.basis, (common::BasisSpec{15, 1.5, 3}));
    EXPECT_EQ(w.space,
              std::string(space) == "force" ? common::Space::kForce : common::Space::kPosition);
    const auto& g = out.packet<common::Goal>("goal", 0);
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
  const auto with = node("primitives.FitWeights")
                        .param("space", "force")
                        .param("reference", "min_jerk")
                        .packets_of<common::Trajectory>("trajectory", {t})
                        .run();
  const auto& w = with.packet<common::Weights>("weights", 0);
  EXPECT_TRUE(w.min_jerk_reference);
  EXPECT_FALSE(fitted("force").min_jerk_reference);
  const auto without = node("primitives.FitWeights")
                           .param("space", "force")
                           .packets_of<common::Trajectory>("trajectory", {t})
                           .run();
  const auto& w0 = without.packet<common::Weights>("weights", 0);
  // (What remains is the derivative filter's error, spread over the overlapping kernels.)
  EXPECT_LT(w.w.cwiseAbs().maxCoeff(), 0.1 * w0.w.cwiseAbs().maxCoeff());

  const Eigen::Vector3d goal(0.9, -0.3, 0.0);
  const auto make = node("primitives.MakePolicy").packets_of<common::Weights>("weights", {w}).run();
  auto run = make.packet<common::PolicyHandle>("policy", 0).policy->start(a, goal, 1.0);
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
  const auto out = node("primitives.FitWeights")
                       .param("time_law", "min_jerk")
                       .packets_of<common::Trajectory>("trajectory", {constant})
                       .run();
  const auto& w = out.packet<common::Weights>("weights", 0);
  const RbfBasis basis(15, 1.5, 3);
  EXPECT_LT(path_error(basis.evaluate(w.w, t.phase), t.positions).max, 1e-3);
  EXPECT_GT(path_error(constant.positions, t.positions).max, 0.05);
}

TEST(FitWeightsNode, BadTrajectoriesAreRefusedWithSizes) {
  // Four good demonstrations, then t on tick 4.
  auto error = [](common::Trajectory t, std::vector<std::pair<std::string, ParamValue>> p = {}) {
    NodeRun run = node("primitives.FitWeights");
    for (auto& [name, value] : p) run.param(name, value);
    const common::Trajectory good = demo();
    return failure(
        run.packets_of<common::Trajectory>("trajectory", {good, good, good, good, std::move(t)}));
  };
  EXPECT_EQ(error(demo(10)),
            "node 'n' (primitives.FitWeights) failed: on tick 4: trajectory has 10 samples, too "
            "few for 15 kernels (need at least as many samples as kernels)");
  common::Trajectory t = demo();
  t.positions(17, 2) = NAN;
  EXPECT_EQ(error(t),
            "node 'n' (primitives.FitWeights) failed: on tick 4: input 'trajectory' has a "
            "non-finite position at sample 17, dim 2");
  t = demo();
  t.phase.conservativeResize(90);
  EXPECT_EQ(error(t),
            "node 'n' (primitives.FitWeights) failed: on tick 4: input 'trajectory' has 90 phase "
            "samples for 100 positions (100 x 3); they must match");
  t = demo();
  t.phase(50) = 0.1;
  EXPECT_EQ(error(t),
            "node 'n' (primitives.FitWeights) failed: on tick 4: phase must be non-decreasing "
            "within [0, 1]; sample 50 is 0.100000");
  t = demo();
  t.phase(51) = t.phase(50);  // fine for a position fit, not for derivatives
  EXPECT_EQ(error(t), "");
  EXPECT_EQ(error(t, {{"space", std::string("force")}}),
            "node 'n' (primitives.FitWeights) failed: on tick 4: phase must be strictly "
            "increasing for derivatives; sample 51 is not above sample 50");
  EXPECT_THAT(error(demo(20), {{"space", std::string("force")},
                               {"kernels", std::int64_t{5}},
                               {"derivative_window", std::int64_t{12}}}),
              HasSubstr("trajectory has 20 samples, too few for force-space derivatives over a "
                        "window of 25"));
}

TEST(ReconstructNode, ReproducesThePathAndRefusesForceSpace) {
  const auto out = node("primitives.Reconstruct")
                       .param("duration", 2.0)
                       .packets_of<common::Weights>("weights", {fitted("position")})
                       .run();
  const auto& t = out.packet<common::Trajectory>("trajectory", 0);
  EXPECT_LT(path_error(t.positions, demo().positions).max, 1e-3);
  EXPECT_DOUBLE_EQ(t.times(99), 2.0);
  EXPECT_THAT(
      failure(
          node("primitives.Reconstruct").packets_of<common::Weights>("weights", {fitted("force")})),
      HasSubstr("node 'n' (primitives.Reconstruct) failed: on tick 0: weights are in "
                "force space"));
  common::Weights w = fitted("position");
  w.basis.dims = 2;
  EXPECT_EQ(failure(node("primitives.Reconstruct").packets_of<common::Weights>("weights", {w})),
            "node 'n' (primitives.Reconstruct) failed: on tick 0: weights have 45 entries, their "
            "basis (15 kernels x 2 dims) needs 30");
}

TEST(IntegrateNode, RollsOutToTheGoalAndChecksPoints) {
  const common::Trajectory d = demo();
  const Eigen::VectorXd start = d.positions.row(0).transpose();
  const Eigen::VectorXd end = d.positions.row(99).transpose();
  auto integrate = [&](const common::Weights& w, const Eigen::VectorXd& goal) {
    NodeRun run = node("primitives.Integrate");
    run.packets_of<common::Weights>("weights", {w})
        .packets_of<common::Goal>("goal", {goal_of(goal)});
    return run;
  };
  const auto out = integrate(fitted("force"), end)
                       .param("start", std::vector<double>(start.data(), start.data() + 3))
                       .param("duration", 0.99)
                       .run();
  const auto& t = out.packet<common::Trajectory>("trajectory", 0);
  EXPECT_LT(path_error(t.positions.topRows(100), d.positions).max, 5e-3);
  EXPECT_LT((t.positions.bottomRows(1).transpose() - end).norm(), 1e-3);
  EXPECT_EQ(t.times.size(), t.positions.rows());

  EXPECT_EQ(failure(integrate(fitted("force"), end).param("start", std::vector<double>{0.1, 0.2})),
            "node 'n' (primitives.Integrate) failed: on tick 0: start has 2 coordinates, the "
            "weights have 3 dims");
  EXPECT_EQ(failure(integrate(fitted("force"), Eigen::Vector4d(1, 2, 3, 4))
                        .param("start", std::vector<double>{0, 0, 0})),
            "node 'n' (primitives.Integrate) failed: on tick 0: goal has 4 coordinates, the "
            "weights have 3 dims");
  EXPECT_EQ(failure(integrate(fitted("force"), Eigen::Vector3d(1, NAN, 3))
                        .param("start", std::vector<double>{0, 0, 0})),
            "node 'n' (primitives.Integrate) failed: on tick 0: goal is not finite");
  EXPECT_THAT(
      failure(
          node("primitives.Integrate").packets_of<common::Weights>("weights", {fitted("force")})),
      HasSubstr("no start: wire the 'start' input or set the 'start' param (3 "
                "coordinates)"));
  EXPECT_THAT(failure(node("primitives.Integrate")
                          .packets_of<common::Weights>("weights", {fitted("position")})),
              HasSubstr("weights are in position space"));
}

TEST(MakePolicyNode, MakesClosedAndOpenLoopPolicies) {
  const common::Trajectory d = demo();
  const Eigen::VectorXd end = d.positions.row(99).transpose();
  const auto out = node("primitives.MakePolicy")
                       .packets_of<common::Weights>("weights", {fitted("force")})
                       .packets_of<common::Goal>("goal", {goal_of(end)})
                       .run();
  const auto& h = out.packet<common::PolicyHandle>("policy", 0);
  ASSERT_TRUE(h.policy);
  EXPECT_TRUE(h.policy->closed_loop());
  // Started with an empty goal, it uses the default one from the `goal` input.
  auto run = h.policy->start(d.positions.row(0).transpose(), Eigen::VectorXd(), 1.0);
  Eigen::VectorXd x, v;
  int steps = 0;
  while (run->step(0.01, nullptr, nullptr, nullptr, x, v) && steps < 1000) ++steps;
  EXPECT_LT((x - end).norm(), 1e-3);

  const auto open = node("primitives.MakePolicy")
                        .packets_of<common::Weights>("weights", {fitted("position")})
                        .run();
  EXPECT_FALSE(open.packet<common::PolicyHandle>("policy", 0).policy->closed_loop());

  EXPECT_EQ(failure(node("primitives.MakePolicy")
                        .packets_of<common::Weights>("weights", {fitted("force")})
                        .packets_of<common::Goal>("goal", {goal_of(Eigen::Vector2d(1, 2))})),
            "node 'n' (primitives.MakePolicy) failed: on tick 0: goal has 2 coordinates, the "
            "weights have 3 dims");
}

// Bound params reach the node's options struct: an enum choice and an int into the RolloutOptions
// MakePolicy holds; a list of the wrong length and an unknown choice are refused before it runs.
TEST(MakePolicyNode, BoundParamsReachTheOptions) {
  const auto by_default =
      node("primitives.MakePolicy").packets_of<common::Weights>("weights", {fitted("force")}).run();
  EXPECT_THAT(by_default.packet<common::PolicyHandle>("policy", 0).policy->describe(),
              HasSubstr("RK4 x 10 substeps, tolerance 0.001 m"));
  const auto euler = node("primitives.MakePolicy")
                         .param("integrator", "euler")
                         .param("substeps", 7)
                         .param("tolerance", 0.002)
                         .packets_of<common::Weights>("weights", {fitted("force")})
                         .run();
  EXPECT_THAT(euler.packet<common::PolicyHandle>("policy", 0).policy->describe(),
              HasSubstr("semi-implicit Euler x 7 substeps, tolerance 0.002 m"));
  try {
    node("primitives.MakePolicy").param("integrator", "leapfrog");
    ADD_FAILURE() << "an unknown integrator was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("not one of its choices"));
  }
  try {
    node("primitives.SyntheticDemos").param("start", std::vector<double>{0.6, 0.2});
    ADD_FAILURE() << "a start of 2 numbers was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("needs exactly 3 numbers, found 2"));
  }
}

common::WeightDistribution distribution() {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<common::Weights> weights;
  for (int i = 0; i < 30; ++i) {
    common::Trajectory t = demo();
    t.positions = testing::curved_path(t.phase, 0.15 * u(rng), 0.1 + 0.05 * u(rng), 0.03 * u(rng));
    const auto fit =
        node("primitives.FitWeights").packets_of<common::Trajectory>("trajectory", {t}).run();
    weights.push_back(fit.packet<common::Weights>("weights", 0));
  }
  const auto out = node("primitives.FitDistribution").packets_of("weights", weights).run();
  return out.value<common::WeightDistribution>("distribution");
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
  const auto cond = node("primitives.Condition")
                        .param("phases", std::vector<double>{0.5})
                        .param("points", std::vector<double>(mid.data(), mid.data() + 3))
                        .param("sigma", 1e-4)
                        .input("distribution", d)
                        .run();
  const auto& post = cond.value<common::WeightDistribution>("distribution");
  const RbfBasis basis(15, 1.5, 3);
  EXPECT_LT((basis.evaluate(post.mean, s_mid).row(0).transpose() - mid).norm(), 2e-3);
  EXPECT_GT((basis.evaluate(d.mean, s_mid).row(0).transpose() - mid).norm(), 0.02);

  const auto sample = node("primitives.Sample").param("count", 3).input("distribution", post).run();
  EXPECT_EQ(sample.ticks(), 3);
  const auto& w0 = sample.packet<common::Weights>("weights", 0);
  const auto& w1 = sample.packet<common::Weights>("weights", 1);
  EXPECT_EQ(w0.space, common::Space::kPosition);
  EXPECT_GT((w0.w - w1.w).norm(), 0.0);  // per-tick seeds differ
  // A draw of the conditioned distribution passes near the via-point too.
  EXPECT_LT((basis.evaluate(w0.w, s_mid).row(0).transpose() - mid).norm(), 5e-3);
}

TEST(DistributionNodes, BadInputsAreRefused) {
  const common::WeightDistribution d = distribution();
  EXPECT_EQ(failure(node("primitives.Condition")
                        .param("phases", std::vector<double>{0.5})
                        .param("points", std::vector<double>{1.0, 2.0})
                        .input("distribution", d)),
            "node 'n' (primitives.Condition) failed: 'points' has 2 numbers for 1 phases of 3 "
            "dims (expected 3)");
  EXPECT_THAT(failure(node("primitives.Condition").input("distribution", d)),
              HasSubstr("no via-points"));
  common::WeightDistribution broken = d;
  broken.cov.conservativeResize(44, 44);
  EXPECT_EQ(failure(node("primitives.Sample").input("distribution", broken)),
            "node 'n' (primitives.Sample) failed: distribution has a mean of 45 entries and a "
            "covariance of 44 x 44 for 15 kernels x 3 dims (45)");
  EXPECT_THAT(
      failure(node("primitives.FitDistribution")
                  .packets_of<common::Weights>("weights", {fitted("position"), fitted("force")})),
      HasSubstr("node 'n' (primitives.FitDistribution) failed: on tick 1: weights differ "
                "from the first tick's: 15 kernels x 3 dims, force space, here vs 15 x 3, "
                "position at first"));
}

}  // namespace
}  // namespace cmpflow::primitives
