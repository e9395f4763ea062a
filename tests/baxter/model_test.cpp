// The plugin's own URDF parses into the model the rest of the plugin relies on, and each kind of
// broken URDF is refused with a message that names the element and the problem.
#include "cmpflow/baxter/model.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

std::string shipped_urdf() {
  std::ifstream in(default_urdf_path());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces the first match of `pattern` in the shipped URDF; fails the test if nothing matched.
std::string edited(const std::string& pattern, const std::string& replacement) {
  const std::string xml = shipped_urdf();
  const std::regex re(pattern);
  EXPECT_TRUE(std::regex_search(xml, re)) << pattern;
  return std::regex_replace(xml, re, replacement, std::regex_constants::format_first_only);
}

std::string error_of(const std::string& xml) {
  try {
    RobotModel::from_string(xml, "edited.urdf");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RobotModel, ShippedUrdfHasTheLeftArm) {
  const RobotModel m = RobotModel::from_file(default_urdf_path());
  EXPECT_EQ(m.root(), "base");
  const char* arm[] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
  const double lower[] = {-1.70167993878, -2.147,         -3.05417993878, -0.05,
                          -3.059,         -1.57079632679, -3.059};
  const double effort[] = {50, 100, 50, 50, 15, 15, 15};  // s1: the flat URDF's 100
  for (int i = 0; i < 7; ++i) {
    const Joint& j = m.joint(std::string("left_") + arm[i]);
    EXPECT_EQ(j.type, Joint::Type::kRevolute) << arm[i];
    EXPECT_DOUBLE_EQ(j.lower, lower[i]) << arm[i];
    EXPECT_DOUBLE_EQ(j.effort, effort[i]) << arm[i];
    EXPECT_DOUBLE_EQ(j.damping, 0.7) << arm[i];
    EXPECT_DOUBLE_EQ(j.velocity, i < 4 ? 1.5 : 4.0) << arm[i];
  }
  // Arm mass: the eight links from upper_shoulder to hand sum to 19.71 kg.
  double arm_mass = 0.0;
  for (const char* l : {"upper_shoulder", "lower_shoulder", "upper_elbow", "lower_elbow",
                        "upper_forearm", "lower_forearm", "wrist", "hand"}) {
    arm_mass += m.link(std::string("left_") + l).inertial->mass;
  }
  EXPECT_NEAR(arm_mass, 19.71, 0.005);
  // Every link has an inertial; the arm links collide as cylinders.
  for (const Link& l : m.links()) EXPECT_TRUE(l.inertial.has_value()) << l.name;
  EXPECT_EQ(m.link("left_upper_elbow_visual").collisions.at(0).kind, Shape::Kind::kCylinder);
  EXPECT_DOUBLE_EQ(m.link("left_upper_elbow_visual").collisions.at(0).length, 0.273);
  EXPECT_DOUBLE_EQ(m.link("left_hand").collisions.at(0).radius, 0.04);
  // The gripper: two prismatic fingers along y, mirrored.
  const Joint& fl = m.joint("left_gripper_l_finger_joint");
  const Joint& fr = m.joint("left_gripper_r_finger_joint");
  EXPECT_EQ(fl.type, Joint::Type::kPrismatic);
  EXPECT_EQ(fr.type, Joint::Type::kPrismatic);
  EXPECT_DOUBLE_EQ(fl.upper, 0.020833);
  EXPECT_DOUBLE_EQ(fr.lower, -0.020833);
  EXPECT_TRUE(fl.axis.isApprox(Eigen::Vector3d::UnitY()));
  // Off-diagonal inertia survives parsing (it matters for the Bullet world's diagonalisation).
  EXPECT_DOUBLE_EQ(m.link("left_upper_shoulder").inertial->inertia(0, 2), 0.00614870039);
}

TEST(RobotModel, JointPathRunsFromBaseToGripper) {
  const RobotModel m = RobotModel::from_file(default_urdf_path());
  const std::vector<int> path = m.joint_path("base", "left_gripper");
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(m.joints()[path.front()].name, "torso_t0");
  EXPECT_EQ(m.joints()[path.back()].name, "left_endpoint");
  int revolute = 0;
  for (int j : path) revolute += m.joints()[j].type == Joint::Type::kRevolute;
  EXPECT_EQ(revolute, 7);
  EXPECT_THROW(m.joint_path("left_hand", "base"), Error);
}

TEST(RobotModel, MissingFileSaysWhichPath) {
  try {
    RobotModel::from_file("/nonexistent/robot.urdf");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

TEST(RobotModel, MissingLinkIsNamed) {
  // Remove the definition of left_lower_elbow: joints e1 and w0 now name a link that does not
  // exist.
  const std::string msg = error_of(edited(R"(<link name="left_lower_elbow">[\s\S]*?</link>)", ""));
  EXPECT_NE(msg.find("edited.urdf"), std::string::npos) << msg;
  EXPECT_NE(msg.find("left_lower_elbow"), std::string::npos) << msg;
}

TEST(RobotModel, MalformedXmlIsRefused) {
  const std::string msg = error_of("<robot name=\"x\"><link name=\"a\"></robot>");
  EXPECT_NE(msg.find("not a valid URDF"), std::string::npos) << msg;
}

TEST(RobotModel, LowerAboveUpperIsRefused) {
  const std::string msg =
      error_of(edited(R"(lower="-2.147" upper="1.047")", R"(lower="1.047" upper="-2.147")"));
  EXPECT_NE(msg.find("joint 'left_s1'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not below upper"), std::string::npos) << msg;
}

TEST(RobotModel, NonPositiveVelocityIsRefused) {
  const std::string msg =
      error_of(edited(R"(effort="15" velocity="4.0")", R"(effort="15" velocity="0")"));
  EXPECT_NE(msg.find("joint 'left_w0'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("velocity 0 is not positive"), std::string::npos) << msg;
}

TEST(RobotModel, NonPositiveMassIsRefused) {
  const std::string msg =
      error_of(edited(R"(<mass value="2.07206"/>)", R"(<mass value="-2.07206"/>)"));
  EXPECT_NE(msg.find("link 'left_lower_elbow'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not positive"), std::string::npos) << msg;
}

TEST(RobotModel, ImpossibleInertiaIsRefused) {
  // izz far above ixx + iyy: no rigid body has these moments.
  const std::string msg = error_of(edited(R"(izz="0.0055275524")", R"(izz="0.5")"));
  EXPECT_NE(msg.find("link 'left_lower_forearm'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("triangle inequality"), std::string::npos) << msg;
}

TEST(RobotModel, RevoluteWithoutLimitsIsRefused) {
  const std::string msg =
      error_of(edited(R"(<limit lower="-3.059" upper="3.059" effort="15" velocity="4.0"/>)", ""));
  EXPECT_NE(msg.find("left_w0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit"), std::string::npos) << msg;
}

TEST(RobotModel, ZeroSizeCylinderIsRefused) {
  const std::string msg =
      error_of(edited(R"(radius="0.06" length="0.2722")", R"(radius="0" length="0.2722")"));
  EXPECT_NE(msg.find("link 'left_upper_shoulder'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("radius > 0"), std::string::npos) << msg;
}

TEST(RobotModel, UnknownLinkLookupListsLinks) {
  const RobotModel m = RobotModel::from_file(default_urdf_path());
  try {
    m.link("left_elbow");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no link 'left_elbow'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("left_lower_elbow"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace cmpflow::baxter
