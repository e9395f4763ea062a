// cmpflow_policy: the Policy interface as an executor drives it (start, then step until done),
// with a policy written here: a straight line from x0 to the goal over its duration, which
// follows a measured position when closed-loop. Links cmpflow_policy (header-only) alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmpflow/policy/policy.hpp>

namespace cmpflow::common {
namespace {

class LineRun : public PolicyRun {
 public:
  LineRun(Eigen::VectorXd x, Eigen::VectorXd goal, double duration, bool closed)
      : x_(std::move(x)), goal_(std::move(goal)), duration_(duration), closed_(closed) {}
  bool step(double dt, const Eigen::VectorXd* measured_pos, const Eigen::VectorXd*,
            const Eigen::VectorXd* new_goal, Eigen::VectorXd& target_pos,
            Eigen::VectorXd& target_vel) override {
    if (closed_ && measured_pos) x_ = *measured_pos;
    if (new_goal) goal_ = *new_goal;
    const double left = std::max(duration_ - t_, dt);
    target_vel = (goal_ - x_) / left;
    x_ += dt * target_vel;
    t_ += dt;
    target_pos = x_;
    return t_ < duration_ - 1e-12;
  }
  double phase() const override { return std::min(1.0, t_ / duration_); }

 private:
  Eigen::VectorXd x_, goal_;
  double duration_, t_ = 0;
  bool closed_;
};

class Line : public Policy {
 public:
  explicit Line(bool closed) : closed_(closed) {}
  std::unique_ptr<PolicyRun> start(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
                                   double duration_s) const override {
    return std::make_unique<LineRun>(x0, goal.size() ? goal : Eigen::VectorXd::Ones(x0.size()),
                                     duration_s, closed_);
  }
  std::string describe() const override { return "line"; }
  bool closed_loop() const override { return closed_; }
  Eigen::Index dims() const override { return 3; }

 private:
  bool closed_;
};

TEST(Policy, AnExecutorStepsARunToItsGoal) {
  const PolicyHandle handle{std::make_shared<const Line>(true)};
  auto run = handle.policy->start(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 2, 3), 1.0);
  Eigen::VectorXd pos, vel;
  int steps = 0;
  while (run->step(0.1, nullptr, nullptr, nullptr, pos, vel)) ++steps;
  EXPECT_EQ(steps, 9);  // the 10th step returns false, its targets still valid
  EXPECT_NEAR((pos - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(run->phase(), 1.0);
}

TEST(Policy, AClosedLoopRunContinuesFromTheMeasurementAndANewGoal) {
  const Line policy(true);
  auto run = policy.start(Eigen::Vector3d::Zero(), Eigen::VectorXd(), 1.0);  // default goal
  Eigen::VectorXd pos, vel;
  const Eigen::VectorXd pushed = Eigen::Vector3d(-1, 0, 0);
  run->step(0.5, &pushed, nullptr, nullptr, pos, vel);
  EXPECT_NEAR(pos.x(), 0.0, 1e-12);  // halfway from -1 to the default goal 1
  const Eigen::VectorXd moved = Eigen::Vector3d(2, 2, 2);
  EXPECT_FALSE(run->step(0.5, nullptr, nullptr, &moved, pos, vel));
  EXPECT_NEAR((pos - moved).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace cmpflow::common
