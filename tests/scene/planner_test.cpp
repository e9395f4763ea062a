#include <gtest/gtest.h>

#include <cmpflow/error.hpp>
#include <cmpflow/scene/planner.hpp>
#include <cmpflow/scene/reachability.hpp>

#include "scene_fixtures.hpp"

namespace {

using namespace cmpflow::scene;

void expect_valid(const cmpflow::common::Scene& scene, int target, const Demonstration& d,
                  const PlannerConfig& cfg) {
  ASSERT_EQ(d.positions.rows(), cfg.samples);
  ASSERT_EQ(d.positions.cols(), 3);
  // Starts at the start, ends at the grasp point, exactly (the noise vanishes at both ends).
  EXPECT_EQ((d.positions.row(0).transpose() - scene.start).norm(), 0.0);
  const Eigen::Vector3d g = cmpflow::common::grasp_point(*scene.find_class(target));
  EXPECT_EQ((d.positions.row(cfg.samples - 1).transpose() - g).norm(), 0.0);
  // The planned (noise-free) path keeps off every other object inflated by the margin: the
  // planner's own path strictly, its resampling within 0.1 mm (a chord between two samples may
  // cut a corner of the path).
  EXPECT_GT(path_clearance(scene, target, d.clean, cfg.margin), -1e-4);
  Eigen::MatrixXd raw(d.raw_path.size(), 3);
  for (std::size_t i = 0; i < d.raw_path.size(); ++i) raw.row(i) = d.raw_path[i].transpose();
  EXPECT_GT(path_clearance(scene, target, raw, cfg.margin), 0.0);
  // Arc-length resampling: equal steps along the path (a chord is shorter only at a corner).
  const double step = d.length / (cfg.samples - 1);
  double chords = 0.0;
  for (int k = 1; k < cfg.samples; ++k) {
    const double chord = (d.clean.row(k) - d.clean.row(k - 1)).norm();
    EXPECT_LE(chord, step + 1e-9);
    EXPECT_GT(chord, 0.4 * step);
    chords += chord;
  }
  EXPECT_NEAR(chords, d.length, 0.02 * d.length);
  // The final approach comes straight down from above.
  const Eigen::RowVector3d before = d.clean.row(cfg.samples - 2);
  EXPECT_NEAR(before.x(), g.x(), 1e-9);
  EXPECT_NEAR(before.y(), g.y(), 1e-9);
}

TEST(Planner, PathsAreCollisionFreeAndEndWhereTheyMust) {
  PlannerConfig cfg;
  SamplerConfig scfg;
  for (const auto* set : {&scene_test::cubes(), &scene_test::ycb()}) {
    for (std::uint64_t seed = 0; seed < 25; ++seed) {
      const auto s = sample_scene(*set, scfg, seed);
      const auto d = plan_demonstration(s.scene, s.task.target_class, cfg, seed);
      expect_valid(s.scene, s.task.target_class, d, cfg);
    }
  }
}

// Tall YCB objects make wide detours; with `reach` (the default) no path leaves the arm's
// top-down reach, without it some do (so the check is what keeps them in).
TEST(Planner, PathsStayWithinTheArmsReach) {
  SamplerConfig scfg;
  scfg.gap = 0.035;
  scfg.margin = 0.05;
  PlannerConfig cfg;
  cfg.margin = 0.05;
  PlannerConfig unbounded = cfg;
  unbounded.reach = false;
  auto out_of_reach = [](const Demonstration& d) {
    int n = 0;
    for (Eigen::Index k = 0; k < d.clean.rows(); ++k) {
      n += !reachable_top_down(d.clean.row(k).transpose());
    }
    return n;
  };
  int left_without = 0;
  for (std::uint64_t seed = 0; seed < 80; ++seed) {
    const auto s = sample_scene(scene_test::ycb(), scfg, seed);
    const auto d = plan_demonstration(s.scene, s.task.target_class, cfg, seed);
    expect_valid(s.scene, s.task.target_class, d, cfg);
    EXPECT_EQ(out_of_reach(d), 0) << "seed " << seed;
    left_without += out_of_reach(plan_demonstration(s.scene, s.task.target_class, unbounded, seed)) > 0;
  }
  EXPECT_GT(left_without, 0);
}

TEST(Planner, PrmToo) {
  PlannerConfig cfg;
  cfg.planner = "prm";
  const auto scene = scene_test::blocked_scene();
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    const auto d = plan_demonstration(scene, 0, cfg, seed);
    expect_valid(scene, 0, d, cfg);
    const auto again = plan_demonstration(scene, 0, cfg, seed);
    EXPECT_EQ(d.positions, again.positions);
  }
}

TEST(Planner, NoiseIsZeroAtBothEndsAndShapedByACosine) {
  PlannerConfig cfg;
  cfg.noise = 0.02;
  const auto scene = scene_test::blocked_scene();
  const auto d = plan_demonstration(scene, 0, cfg, 5);
  const Eigen::MatrixXd n = d.positions - d.clean;
  EXPECT_EQ(n.row(0).norm(), 0.0);
  EXPECT_EQ(n.row(cfg.samples - 1).norm(), 0.0);
  const Eigen::RowVector3d peak = n.row(cfg.samples / 2);
  EXPECT_GT(peak.norm(), 1e-4);
  for (int k = 1; k + 1 < cfg.samples; ++k) {
    const double w = 0.5 * (1 - std::cos(2 * M_PI * d.phase[k]));
    EXPECT_NEAR((n.row(k) - w * n.row(cfg.samples / 2) /
                                (0.5 * (1 - std::cos(2 * M_PI * d.phase[cfg.samples / 2]))))
                    .norm(),
                0.0, 1e-12);
  }
}

TEST(Planner, SameSeedSamePathDemonstrationsGoBothWays) {
  PlannerConfig cfg;
  cfg.noise = 0.0;
  const auto scene = scene_test::blocked_scene();
  const double y0 = scene.objects[1].position.y();
  int left = 0, right = 0;
  for (std::uint64_t seed = 0; seed < 24; ++seed) {
    const auto d = plan_demonstration(scene, 0, cfg, seed);
    EXPECT_EQ(d.positions, plan_demonstration(scene, 0, cfg, seed).positions);
    // Where the path passes the blocking cube, is it to its left (+y) or right?
    const Eigen::Index k = [&] {
      Eigen::Index best = 0;
      for (Eigen::Index i = 0; i < d.clean.rows(); ++i) {
        if (std::abs(d.clean(i, 0) - 0.56) < std::abs(d.clean(best, 0) - 0.56)) best = i;
      }
      return best;
    }();
    (d.clean(k, 1) > y0 ? left : right)++;
  }
  EXPECT_GT(left, 2);
  EXPECT_GT(right, 2);
}

TEST(Planner, BadInputsAreErrors) {
  auto scene = scene_test::blocked_scene();
  PlannerConfig cfg;
  try {
    plan_demonstration(scene, 7, cfg, 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not in the scene"), std::string::npos);
  }
  cfg.planner = "rrt*";
  try {
    plan_demonstration(scene, 0, cfg, 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("expected rrtconnect or prm"), std::string::npos);
  }
  cfg = PlannerConfig();
  scene.objects[1].position.head<2>() =
      scene.objects[0].position.head<2>() + Eigen::Vector2d(0.052, 0);
  try {
    plan_demonstration(scene, 0, cfg, 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("within the margin"), std::string::npos) << e.what();
  }
  // Walled in: no path.
  scene = scene_test::blocked_scene();
  for (int k = 0; k < 12; ++k) {
    auto o = scene.objects[1];
    o.id = 2 + k;
    const double a = k * M_PI / 6;
    o.position.head<2>() =
        scene.objects[0].position.head<2>() + 0.09 * Eigen::Vector2d(std::cos(a), std::sin(a));
    scene.objects.push_back(o);
  }
  scene.objects.erase(scene.objects.begin() + 1);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) scene.objects[i].id = static_cast<int>(i);
  cfg.max_iterations = 300;
  try {
    plan_demonstration(scene, 0, cfg, 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("found no path"), std::string::npos) << e.what();
  }
}

}  // namespace
