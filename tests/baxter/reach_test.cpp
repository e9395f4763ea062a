// Top-down reachability: points in front of the left arm at table height are reachable, points past
// the arm's ~1.19 m reach (S0 to fingertips) or behind the shoulder are not, and a reachable answer
// is a real IK solution pointing the gripper down.
#include "cmpflow/baxter/reach.hpp"

#include <gtest/gtest.h>

namespace cmpflow::baxter {
namespace {

TEST(TopDownReach, FrontOfTheArmIsReachable) {
  EXPECT_TRUE(reachable_top_down({0.65, 0.30, -0.13}));
  EXPECT_TRUE(reachable_top_down({0.75, 0.00, -0.13}));  // the simulator's block pose
  EXPECT_TRUE(reachable_top_down({0.60, 0.60, -0.13}, 0.10));
}

TEST(TopDownReach, BeyondTheReachIsNot) {
  // The S0 joint is at (0.064, 0.259, 0.130): 1.25 m away from this point, beyond 1.19 m.
  EXPECT_FALSE(reachable_top_down({1.15, 0.90, -0.13}));
  EXPECT_FALSE(reachable_top_down({1.30, 0.25, -0.13}));
  EXPECT_FALSE(reachable_top_down({0.40, -1.00, -0.13}));
}

TEST(TopDownReach, SolutionPointsDownAtThePoint) {
  const TopDownReach reach(ArmChain::from_model(RobotModel::from_file(default_urdf_path())));
  const Eigen::Vector3d p(0.7, 0.2, -0.1);
  const IkResult r = reach.solve(p);
  ASSERT_TRUE(r.ok);
  const Eigen::Isometry3d tool = reach.ik().chain().fk(r.q);
  EXPECT_LT((tool.translation() - p).norm(), 1e-5);
  EXPECT_LT((tool.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-5);
  EXPECT_TRUE(reach.ik().chain().within_limits(r.q));
}

}  // namespace
}  // namespace cmpflow::baxter
