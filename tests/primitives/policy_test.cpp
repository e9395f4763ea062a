// The two motion control systems through the common::Policy interface, under the same 10 cm kick
// at s = 0.5, on two simple plants an executor could be:
//   - a position-controlled plant: the robot is where the policy last told it to be;
//   - a velocity-controlled plant: the robot integrates the commanded velocity.
// The force-space DMP recovers on both; the position-space replay does not: on the position
// plant its next target jumps straight back (a 10 cm step in one control period, i.e. 10 m/s at
// 100 Hz), on the velocity plant the offset is never corrected and it misses the goal.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/policies.hpp"
#include "cmpflow/primitives/position.hpp"
#include "paths.hpp"

namespace cmpflow::primitives {
namespace {

constexpr double kDt = 0.01;

struct Fitted {
  Eigen::VectorXd phase = RbfBasis::uniform_phase(100);
  Eigen::MatrixXd path = testing::curved_path(phase);
  RbfBasis basis{15, 1.5, 3};
  common::Weights weights(common::Space space) const {
    common::Weights w;
    w.basis = {15, 1.5, 3};
    w.space = space;
    if (space == common::Space::kPosition) {
      w.w = PositionFit(basis, phase).fit(path);
    } else {
      w.w = ForceFit(basis, phase).fit(path);
      w.stiffness = 64;
      w.damping = 24;
    }
    return w;
  }
  Eigen::VectorXd start() const { return path.row(0).transpose(); }
  Eigen::VectorXd goal() const { return path.row(path.rows() - 1).transpose(); }
};

struct Outcome {
  double final_error = 0;       // |x_end - g|
  double max_step = 0;          // largest displacement in one control period after the kick
  double max_step_nominal = 0;  // the same before the kick
  int steps = 0;
};

enum class Plant { kPosition, kVelocity };

Outcome run(const common::Policy& policy, const Fitted& f, Plant plant, bool kick) {
  auto r = policy.start(f.start(), f.goal(), 1.0);
  Eigen::VectorXd x = f.start(), target(3), vel(3);
  Outcome o;
  bool more = true;
  while (more && o.steps < 1000) {
    const bool kicked = kick && o.steps == 50;
    if (kicked) x += Eigen::Vector3d(0.0, 0.0, 0.10);
    const Eigen::VectorXd before = x;
    more = r->step(kDt, &x, nullptr, nullptr, target, vel);
    x = plant == Plant::kPosition ? target : Eigen::VectorXd(x + kDt * vel);
    const double step = (x - before).norm();
    (o.steps > 50 ? o.max_step : o.max_step_nominal) =
        std::max(o.steps > 50 ? o.max_step : o.max_step_nominal, kicked ? 0.0 : step);
    if (kicked) o.max_step = std::max(o.max_step, step);
    ++o.steps;
  }
  o.final_error = (x - f.goal()).norm();
  return o;
}

TEST(Policy, ForceSpaceRecoversFromAKickWherePositionSpaceDoesNot) {
  const Fitted f;
  const auto dmp = make_policy(f.weights(common::Space::kForce));
  const auto replay = make_policy(f.weights(common::Space::kPosition));
  ASSERT_TRUE(dmp->closed_loop());
  ASSERT_FALSE(replay->closed_loop());
  for (Plant plant : {Plant::kPosition, Plant::kVelocity}) {
    SCOPED_TRACE(plant == Plant::kPosition ? "position plant" : "velocity plant");
    const Outcome calm = run(*dmp, f, plant, false);
    const Outcome d = run(*dmp, f, plant, true);
    const Outcome p = run(*replay, f, plant, true);
    EXPECT_LT(calm.final_error, 1e-3);
    EXPECT_LT(d.final_error, 1e-3);  // the DMP still ends at the goal...
    // ...without a jump: its largest step after the kick is of the order of its normal steps.
    EXPECT_LT(d.max_step, 1.5 * calm.max_step_nominal + 1e-3);
    if (plant == Plant::kPosition) {
      EXPECT_GT(p.max_step, 0.09);  // the replay snaps back by the whole kick in one period
    } else {
      EXPECT_GT(p.final_error, 0.09);  // the replay keeps the offset and misses the goal
    }
  }
}

TEST(Policy, ForceSpaceFollowsAGoalChangedThroughTheInterface) {
  const Fitted f;
  const auto dmp = make_policy(f.weights(common::Space::kForce));
  auto r = dmp->start(f.start(), f.goal(), 2.0);
  const Eigen::VectorXd g2 = f.goal() + Eigen::Vector3d(0.1, -0.2, 0.0);
  Eigen::VectorXd target, vel;
  int steps = 0;
  bool more = true;
  while (more && steps < 2000)
    more = r->step(kDt, nullptr, nullptr, steps == 120 ? &g2 : nullptr, target, vel), ++steps;
  EXPECT_FALSE(more);
  EXPECT_LT((target - g2).norm(), 1e-3);
  EXPECT_NEAR(r->phase(), 1.0, 1e-12);
}

TEST(Policy, ReplayFollowsThePositionSpacePath) {
  const Fitted f;
  const auto replay = make_policy(f.weights(common::Space::kPosition));
  auto r = replay->start(f.start(), f.goal(), 0.99);
  Eigen::VectorXd target, vel;
  double worst = 0.0;
  for (int i = 1; i < 100; ++i) {
    const bool more = r->step(kDt, nullptr, nullptr, nullptr, target, vel);
    EXPECT_EQ(more, i < 99);
    worst = std::max(worst, (target - f.path.row(i).transpose()).norm());
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_NE(replay->describe().find("open loop"), std::string::npos);
}

TEST(Policy, BadWeightsAndGoalsAreRefused) {
  const Fitted f;
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  common::Weights w = f.weights(common::Space::kForce);
  w.w.conservativeResize(40);
  EXPECT_EQ(message([&] { make_policy(w); }),
            "weights have 40 entries, their basis (15 kernels x 3 dims) needs 45");
  w = f.weights(common::Space::kForce);
  w.damping = 0;
  EXPECT_NE(message([&] { make_policy(w); }).find("positive gains"), std::string::npos);
  const auto dmp = make_policy(f.weights(common::Space::kForce));
  EXPECT_EQ(message([&] { dmp->start(f.start(), Eigen::VectorXd::Zero(2), 1.0); }),
            "goal has 2 entries, the primitive has 3 dims");
  EXPECT_EQ(message([&] { dmp->start(f.start(), Eigen::VectorXd(), 1.0); }),
            "force-space policy started without a goal and has no default");
}

}  // namespace
}  // namespace cmpflow::primitives
