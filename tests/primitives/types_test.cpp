// The motion types' serializers (what the cache stores): round trips, and clear errors for
// another layout version, a truncated entry and corrupt sizes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmpflow/archive.hpp>
#include <cmpflow/common/goal.hpp>
#include <cmpflow/common/trajectory.hpp>
#include <cmpflow/common/weights.hpp>
#include <sstream>

#include "registry.hpp"

namespace cmpflow::primitives {
namespace {

using ::testing::HasSubstr;
using testing::registry;

template <class T>
std::string save(const std::string& type, const T& object) {
  std::ostringstream out;
  OutArchive a(out, std::filesystem::temp_directory_path());
  registry().type(type).save(&object, a);
  return out.str();
}

template <class T>
T load(const std::string& type, const std::string& bytes) {
  std::istringstream in(bytes);
  InArchive a(in, std::filesystem::temp_directory_path(), type);
  const auto p = registry().type(type).load(a);
  return *static_cast<const T*>(p.get());
}

std::string load_error(const std::string& type, const std::string& bytes) {
  try {
    std::istringstream in(bytes);
    InArchive a(in, std::filesystem::temp_directory_path(), type);
    registry().type(type).load(a);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MotionTypes, RoundTrip) {
  common::Trajectory t;
  t.phase = Eigen::VectorXd::LinSpaced(7, 0.0, 1.0);
  t.positions = Eigen::MatrixXd::Random(7, 3);
  t.times = 2.0 * t.phase;
  const auto t2 = load<common::Trajectory>("Trajectory", save("Trajectory", t));
  EXPECT_EQ(t2.phase, t.phase);
  EXPECT_EQ(t2.positions, t.positions);
  EXPECT_EQ(t2.times, t.times);

  common::Weights w;
  w.w = Eigen::VectorXd::Random(20);
  w.basis = {10, 0.8, 2};
  w.space = common::Space::kForce;
  w.stiffness = 100;
  w.damping = 20;
  w.min_jerk_reference = true;
  const auto w2 = load<common::Weights>("Weights", save("Weights", w));
  EXPECT_EQ(w2.w, w.w);
  EXPECT_EQ(w2.basis, w.basis);
  EXPECT_EQ(w2.space, w.space);
  EXPECT_EQ(w2.stiffness, 100);
  EXPECT_EQ(w2.damping, 20);
  EXPECT_TRUE(w2.min_jerk_reference);

  common::WeightDistribution d;
  d.mean = Eigen::VectorXd::Random(4);
  d.cov = Eigen::MatrixXd::Identity(4, 4) * 0.3;
  d.basis = {2, 1.0, 2};
  d.observation_variance = 2e-6;
  d.min_jerk_reference = true;
  const auto d2 =
      load<common::WeightDistribution>("WeightDistribution", save("WeightDistribution", d));
  EXPECT_EQ(d2.mean, d.mean);
  EXPECT_EQ(d2.cov, d.cov);
  EXPECT_EQ(d2.observation_variance, 2e-6);
  EXPECT_TRUE(d2.min_jerk_reference);

  common::Goal g;
  g.position = Eigen::Vector3d(0.7, 0.1, -0.1);
  g.source = common::GoalSource::kLocalization;
  const auto g2 = load<common::Goal>("Goal", save("Goal", g));
  EXPECT_EQ(g2.position, g.position);
  EXPECT_EQ(g2.source, common::GoalSource::kLocalization);

  EXPECT_FALSE(registry().type("Policy").serializable());
}

TEST(MotionTypes, OtherVersionTruncatedOrCorruptEntriesAreErrors) {
  common::Weights w;
  w.w = Eigen::VectorXd::Random(30);
  w.basis = {15, 1.5, 2};
  std::string bytes = save("Weights", w);
  std::string v9 = bytes;
  v9[0] = 9;
  EXPECT_EQ(load_error("Weights", v9),
            "cached Weights has layout version 9, this build reads version 2; rerun the node "
            "(--rerun) or clear the cache");
  EXPECT_THAT(load_error("Weights", bytes.substr(0, bytes.size() - 5)),
              ::testing::Not(HasSubstr("no error")));
  // Weights whose count does not match the basis.
  w.basis = {15, 1.5, 3};
  EXPECT_EQ(load_error("Weights", save("Weights", w)),
            "cached Weights is corrupt: 30 weights for 15 kernels x 3 dims; clear the cache");
  common::Goal g;
  g.position = Eigen::Vector3d::Zero();
  std::string gb = save("Goal", g);
  gb[gb.size() - 4] = 7;  // the source enum
  EXPECT_EQ(load_error("Goal", gb), "cached Goal has an unknown source (7); clear the cache");
}

}  // namespace
}  // namespace cmpflow::primitives
