// Forward kinematics of the plugin's own model against the reference poses read from Rethink's
// published description (docs/baxter.md), against an independent standard-DH model, and the
// Jacobian against finite differences.
#include "cmpflow/baxter/kinematics.hpp"

#include <gtest/gtest.h>

#include <random>

#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

const RobotModel& model() {
  static const RobotModel m = RobotModel::from_file(default_urdf_path());
  return m;
}

JointVector random_q(const ArmChain& c, std::mt19937& rng) {
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) {
    q(i) = std::uniform_real_distribution<double>(c.lower()(i), c.upper()(i))(rng);
  }
  return q;
}

void expect_pose(const Eigen::Isometry3d& t, const Eigen::Vector3d& p,
                 const Eigen::Quaterniond* q) {
  EXPECT_LT((t.translation() - p).norm(), 1e-3) << t.translation().transpose();
  if (q) {
    const double angle = Eigen::AngleAxisd(Eigen::Quaterniond(t.linear()) * q->conjugate()).angle();
    EXPECT_LT(std::abs(angle), 1e-3);
  }
}

TEST(ArmChain, ReferenceTableToOneMillimetre) {
  const ArmChain hand = ArmChain::from_model(model(), "base", "left_hand");
  const ArmChain base = ArmChain::from_model(model(), "base", "left_gripper_base");
  const Eigen::Quaterniond q_zero(0.6533, -0.2706, 0.6533, 0.2706);  // w x y z
  const Eigen::Quaterniond q_neutral(0.0512, -0.3821, 0.9225, 0.0212);
  const JointVector zero = JointVector::Zero();
  expect_pose(hand.fk(zero), {0.7975, 0.9925, 0.3210}, &q_zero);
  expect_pose(base.fk(zero), {0.8151, 1.0101, 0.3210}, nullptr);
  expect_pose(hand.fk(neutral_pose()), {0.6339, 0.8289, 0.2194}, &q_neutral);
  expect_pose(base.fk(neutral_pose()), {0.6359, 0.8309, 0.1945}, nullptr);
  // Joint origins: s0 is frame 0, s1 frame 1.
  const auto frames = hand.frames(neutral_pose());
  EXPECT_LT((frames[0].translation() - Eigen::Vector3d(0.0640, 0.2590, 0.1296)).norm(), 1e-3);
  EXPECT_LT((frames[1].translation() - Eigen::Vector3d(0.1128, 0.3078, 0.4000)).norm(), 1e-3);
}

TEST(ArmChain, GripperIsHandPlusPublishedOffset) {
  const ArmChain hand = ArmChain::from_model(model(), "base", "left_hand");
  const ArmChain tool = ArmChain::from_model(model());
  std::mt19937 rng(3);
  for (int k = 0; k < 50; ++k) {
    const JointVector q = random_q(tool, rng);
    const Eigen::Isometry3d h = hand.fk(q);
    const Eigen::Vector3d expected = h * Eigen::Vector3d(0, 0, 0.1577);
    EXPECT_LT((tool.fk(q).translation() - expected).norm(), 1e-12);
  }
}

// Standard DH (Ju et al. 2014 style) from docs/baxter.md: a second, independent derivation.
Eigen::Isometry3d dh_hand(const JointVector& q) {
  const double pi = 3.14159265358979323846;
  const double d[] = {0.27035, 0, 0.36442, 0, 0.37429, 0, 0.229525};
  const double a[] = {0.069, 0, 0.069, 0, 0.010, 0, 0};
  const double alpha[] = {-pi / 2, pi / 2, -pi / 2, pi / 2, -pi / 2, pi / 2, 0};
  const double offset[] = {0, pi / 2, 0, 0, 0, 0, 0};
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(0.024645, 0.219645, 0.118588));
  t.rotate(Eigen::AngleAxisd(0.7854, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0.055695, 0, 0.011038));
  for (int i = 0; i < 7; ++i) {
    t.rotate(Eigen::AngleAxisd(q(i) + offset[i], Eigen::Vector3d::UnitZ()));
    t.translate(Eigen::Vector3d(a[i], 0, d[i]));
    t.rotate(Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()));
  }
  return t;
}

TEST(ArmChain, AgreesWithStandardDh) {
  const ArmChain hand = ArmChain::from_model(model(), "base", "left_hand");
  std::mt19937 rng(11);
  for (int k = 0; k < 200; ++k) {
    const JointVector q = random_q(hand, rng);
    const Eigen::Isometry3d a = hand.fk(q), b = dh_hand(q);
    // The URDF rounds pi/2 to 1.5708 in the wrist joints: agreement to 1e-4, not 1e-12.
    EXPECT_LT((a.translation() - b.translation()).norm(), 1e-4);
    EXPECT_LT(Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle(), 1e-4);
  }
}

TEST(ArmChain, JacobianMatchesFiniteDifferences) {
  const ArmChain tool = ArmChain::from_model(model());
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const JointVector q = random_q(tool, rng);
    Eigen::Isometry3d tip;
    Jacobian j;
    tool.fk_jacobian(q, tip, j);
    EXPECT_TRUE(tip.isApprox(tool.fk(q), 1e-12));
    EXPECT_TRUE(tool.frames(q)[kArmDof].isApprox(tip, 1e-12));
    const double h = 1e-6;
    for (int i = 0; i < kArmDof; ++i) {
      JointVector qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Eigen::Isometry3d tp = tool.fk(qp), tm = tool.fk(qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / (2 * h);
      const Eigen::AngleAxisd w(tp.linear() * tm.linear().transpose());
      EXPECT_LT((j.block<3, 1>(0, i) - v).norm(), 1e-6) << i;
      EXPECT_LT((j.block<3, 1>(3, i) - w.axis() * w.angle() / (2 * h)).norm(), 1e-6) << i;
    }
  }
}

TEST(ArmChain, LimitsComeFromTheUrdf) {
  const ArmChain c = ArmChain::from_model(model());
  EXPECT_DOUBLE_EQ(c.lower()(1), -2.147);
  EXPECT_DOUBLE_EQ(c.upper()(3), 2.618);
  EXPECT_DOUBLE_EQ(c.velocity_limit()(5), 4.0);
  EXPECT_EQ(c.joint_names()[0], "left_s0");
  EXPECT_TRUE(c.within_limits(neutral_pose()));
  JointVector q = neutral_pose();
  q(3) = -0.2;
  EXPECT_FALSE(c.within_limits(q));
  EXPECT_DOUBLE_EQ(c.clamp(q)(3), -0.05);
}

TEST(ArmChain, RefusesChainsThatAreNotSevenRevoluteJoints) {
  EXPECT_THROW(ArmChain::from_model(model(), "base", "left_lower_elbow"), Error);
  try {
    ArmChain::from_model(model(), "base", "left_gripper_l_finger");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("prismatic"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cmpflow::baxter
