// IK round trips on reachable poses, limits respected, top-down targets, seeded paths, and the
// public Baxter targets of baxter-arm.md (one of which needs a restart).
#include "cmpflow/baxter/ik.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

const ArmChain& tool() {
  static const ArmChain c = ArmChain::from_model(RobotModel::from_file(default_urdf_path()));
  return c;
}

JointVector random_q(std::mt19937& rng) {
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    q(i) = std::uniform_real_distribution<double>(tool().lower()(i), tool().upper()(i))(rng);
  }
  return q;
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

TEST(IkSolver, RoundTripOnRandomReachablePoses) {
  const IkSolver ik(tool());
  std::mt19937 rng(42);
  int solved = 0;
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    const Eigen::Isometry3d target = tool().fk(random_q(rng));
    const IkResult r = ik.solve(target, tool().mid_range());
    // Whatever the outcome, the answer is within the limits and its reported errors are true.
    EXPECT_TRUE(tool().within_limits(r.q));
    const Eigen::Isometry3d got = tool().fk(r.q);
    EXPECT_NEAR((got.translation() - target.translation()).norm(), r.position_error, 1e-9);
    if (r.ok) {
      ++solved;
      EXPECT_LE((got.translation() - target.translation()).norm(), 1e-5);
      EXPECT_LE(angle_between(got.linear(), target.linear()), 1e-5);
    }
  }
  EXPECT_GE(solved, n - 2);
}

TEST(IkSolver, SolutionsStayInsideLimitsEvenWhenTheSeedIsOutside) {
  const IkSolver ik(tool());
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Isometry3d target = tool().fk(random_q(rng));
    const JointVector wild = 3.0 * JointVector::Ones();  // beyond s0, s1, w1 limits
    const IkResult r = ik.solve(target, wild);
    EXPECT_TRUE(tool().within_limits(r.q)) << r.q.transpose();
  }
}

TEST(IkSolver, OutOfReachFailsWithTheBestAttempt) {
  const IkSolver ik(tool(), [] {
    IkOptions o;
    o.max_attempts = 5;
    return o;
  }());
  const IkResult r = ik.solve_axis({2.0, 0.5, 0.0}, {0, 0, -1}, neutral_pose());
  EXPECT_FALSE(r.ok);
  EXPECT_GT(r.position_error, 0.5);  // ~1.1 m from the shoulder at best
  EXPECT_EQ(r.attempts, 5);
}

TEST(IkSolver, TopDownTargetPointsTheGripperDown) {
  const IkSolver ik(tool());
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.7, 0.15, -0.129), Eigen::Vector3d(0.75, 0, -0.129),
        Eigen::Vector3d(0.6, 0.5, 0.0)}) {
    const IkResult r = ik.solve_axis(p, {0, 0, -1}, neutral_pose());
    ASSERT_TRUE(r.ok) << p.transpose();
    const Eigen::Isometry3d got = tool().fk(r.q);
    EXPECT_LT((got.translation() - p).norm(), 1e-5);
    EXPECT_GT(-got.linear()(2, 2), std::cos(1e-5));
  }
}

TEST(IkSolver, PublicServiceClientTarget) {
  // baxter_examples' ik_service_client target, for the flat-URDF gripper frame hand + 0.025.
  const ArmChain gripper_base =
      ArmChain::from_model(RobotModel::from_file(default_urdf_path()), "base", "left_gripper_base");
  const IkSolver ik(gripper_base);
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 0.657579, 0.851981, 0.038835;
  target.linear() = Eigen::Quaterniond(0.262162, -0.366895, 0.885980, 0.108156).toRotationMatrix();
  const IkResult r = ik.solve(target, neutral_pose());
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.attempts, 1);  // converges from neutral without a restart
  // Near the published answer s1 = -0.4755, e1 = 1.1909, w1 = 0.2803 (the arm has a 1-D family
  // of solutions; the null-space pull keeps this one close to neutral).
  EXPECT_NEAR(r.q(1), -0.4755, 0.05);
  EXPECT_NEAR(r.q(3), 1.1909, 0.05);
  EXPECT_NEAR(r.q(5), 0.2803, 0.05);
}

TEST(IkSolver, FullPoseOverheadBlock) {
  // The pick-and-place scene's block with the published overhead orientation, electric-gripper tip.
  const IkSolver ik(tool());
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() << 0.75, 0.0, -0.129;
  target.linear() =
      Eigen::Quaterniond(0.00486, -0.02496, 0.99965, 0.00738).normalized().toRotationMatrix();
  const IkResult r = ik.solve(target, neutral_pose());
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(tool().within_limits(r.q));
}

TEST(IkSolver, PathIsSeededByThePreviousWaypoint) {
  const IkSolver ik(tool());
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 20; ++i) path.emplace_back(0.6 + 0.01 * i, 0.4 - 0.02 * i, 0.05);
  const std::vector<IkResult> rs = ik.solve_path(path, {0, 0, -1}, neutral_pose());
  ASSERT_EQ(rs.size(), path.size());
  double largest_jump = 0.0;
  for (std::size_t i = 0; i < rs.size(); ++i) {
    EXPECT_TRUE(rs[i].ok) << i;
    EXPECT_EQ(rs[i].attempts, 1) << i;  // the previous solution is a good seed: no restarts
    if (i > 0) largest_jump = std::max(largest_jump, (rs[i].q - rs[i - 1].q).cwiseAbs().maxCoeff());
  }
  // 2.2 cm between waypoints: a continuous joint path, not jumps between IK branches.
  EXPECT_LT(largest_jump, 0.15);
}

TEST(IkSolver, PathStopsAtTheFirstUnreachableWaypoint) {
  const IkSolver ik(tool(), [] {
    IkOptions o;
    o.max_attempts = 3;
    return o;
  }());
  const std::vector<Eigen::Vector3d> path = {
      {0.6, 0.3, 0.0}, {0.7, 0.3, 0.0}, {1.6, 0.3, 0.0}, {0.7, 0.3, 0.0}};
  const std::vector<IkResult> rs = ik.solve_path(path, {0, 0, -1}, neutral_pose());
  ASSERT_EQ(rs.size(), 3u);
  EXPECT_TRUE(rs[1].ok);
  EXPECT_FALSE(rs[2].ok);
}

TEST(IkSolver, BadOptionsAreRefused) {
  IkOptions o;
  o.max_attempts = 0;
  EXPECT_THROW(IkSolver(tool(), o), Error);
}

TEST(TopDownRotation, IsARotationPointingDown) {
  const Eigen::Matrix3d r = top_down_rotation(0.3);
  EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_NEAR(r(0, 0), std::cos(0.3), 1e-12);
}

}  // namespace
}  // namespace cmpflow::baxter
