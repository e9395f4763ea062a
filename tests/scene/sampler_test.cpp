#include <gtest/gtest.h>

#include <cmpflow/error.hpp>
#include <cmpflow/scene/footprint.hpp>
#include <cmpflow/scene/reachability.hpp>
#include <set>

#include "scene_fixtures.hpp"

namespace {

using namespace cmpflow::scene;

TEST(Footprint, DistancesAreExact) {
  Footprint box;
  box.half = Eigen::Vector2d(0.1, 0.05);
  box.yaw = 0.0;
  EXPECT_DOUBLE_EQ(distance(box, Eigen::Vector2d(0.3, 0.0)), 0.2);
  EXPECT_DOUBLE_EQ(distance(box, Eigen::Vector2d(0.0, 0.0)), 0.0);
  EXPECT_NEAR(distance(box, Eigen::Vector2d(0.13, 0.09)), 0.05, 1e-12);
  // A segment passing through the box, and one passing beside it.
  EXPECT_DOUBLE_EQ(distance(box, Eigen::Vector2d(-1, 0.0), Eigen::Vector2d(1, 0.0)), 0.0);
  EXPECT_NEAR(distance(box, Eigen::Vector2d(-1, 0.15), Eigen::Vector2d(1, 0.15)), 0.1, 1e-12);
  Footprint turned = box;
  turned.yaw = M_PI / 2;  // now 0.1 along y
  EXPECT_NEAR(distance(turned, Eigen::Vector2d(0.0, 0.3)), 0.2, 1e-12);
  Footprint disc;
  disc.round = true;
  disc.radius = 0.05;
  disc.centre = Eigen::Vector2d(0.5, 0.0);
  EXPECT_NEAR(distance(box, disc), 0.35, 1e-12);
  Footprint other = box;
  other.centre = Eigen::Vector2d(0.0, 0.12);
  EXPECT_NEAR(distance(box, other), 0.02, 1e-12);
  other.centre = Eigen::Vector2d(0.0, 0.2);
  other.yaw = M_PI / 4;  // its lowest corner, at x = -0.035, points down at the first box
  EXPECT_NEAR(distance(box, other), 0.2 - 0.15 / std::sqrt(2.0) - 0.05, 1e-9);
}

TEST(Reachability, LeftArmReachesInFrontNotFarOrRight) {
  const double z = -0.13;  // a cube's grasp point
  EXPECT_TRUE(reachable_top_down({0.6, 0.3, z}));
  EXPECT_TRUE(reachable_top_down({0.45, 0.6, z}));
  EXPECT_FALSE(reachable_top_down({1.10, 0.3, z}));   // too far forward
  EXPECT_FALSE(reachable_top_down({0.6, -0.6, z}));   // across to the right
  EXPECT_FALSE(reachable_top_down({0.10, 0.26, z}));  // under the shoulder
}

TEST(Sampler, ScenesRespectOverlapReachAndCounts) {
  SamplerConfig cfg;
  for (const auto* set : {&scene_test::cubes(), &scene_test::ycb()}) {
    std::set<int> counts;
    for (std::uint64_t seed = 0; seed < 60; ++seed) {
      const auto s = sample_scene(*set, cfg, seed);
      const auto& objs = s.scene.objects;
      ASSERT_GE(static_cast<int>(objs.size()), cfg.min_objects);
      ASSERT_LE(static_cast<int>(objs.size()), cfg.max_objects);
      counts.insert(static_cast<int>(objs.size()));
      std::set<int> classes;
      for (std::size_t i = 0; i < objs.size(); ++i) {
        classes.insert(objs[i].class_index);
        EXPECT_TRUE(reachable_top_down(cmpflow::common::grasp_point(objs[i])));
        EXPECT_NEAR(objs[i].position.z() - 0.5 * objs[i].size.z(), s.scene.table.z, 1e-12);
        EXPECT_GE(objs[i].position.x(), cfg.workspace.region_min.x());
        EXPECT_LE(objs[i].position.y(), cfg.workspace.region_max.y());
        for (std::size_t j = 0; j < i; ++j) {
          EXPECT_GE(distance(Footprint::of(objs[i]), Footprint::of(objs[j])), cfg.gap - 1e-12);
        }
      }
      EXPECT_EQ(classes.size(), objs.size());  // distinct classes
      const auto* target = s.scene.find_class(s.task.target_class);
      ASSERT_NE(target, nullptr);
      EXPECT_EQ(s.task.num_classes, static_cast<int>(set->classes.size()));
      EXPECT_EQ(s.task.target_name, target->class_name);
      EXPECT_TRUE(target_approachable(s.scene, *target, cfg.margin));
      EXPECT_EQ(s.scene.rejected, s.stats.scenes_rejected());
    }
    EXPECT_GE(counts.size(), 4u);  // the number of objects varies
  }
}

TEST(Sampler, SameSeedSameSceneOtherSeedOther) {
  SamplerConfig cfg;
  const auto a = sample_scene(scene_test::cubes(), cfg, 42);
  const auto b = sample_scene(scene_test::cubes(), cfg, 42);
  const auto c = sample_scene(scene_test::cubes(), cfg, 43);
  EXPECT_TRUE(a.scene == b.scene);
  EXPECT_FALSE(a.scene == c.scene);
}

TEST(Sampler, BlockedTargetsAreRejectedAndCounted) {
  // A tight region with many wide objects: scenes get blocked or crowded, and are counted.
  SamplerConfig cfg;
  cfg.min_objects = cfg.max_objects = 7;
  cfg.workspace.region_min = Eigen::Vector2d(0.50, 0.05);
  cfg.workspace.region_max = Eigen::Vector2d(0.75, 0.55);
  cfg.margin = 0.05;
  cfg.gap = 0.005;
  int rejected = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const auto s = sample_scene(scene_test::cubes(), cfg, seed);
    rejected += s.stats.scenes_rejected();
    const auto* t = s.scene.find_class(s.task.target_class);
    EXPECT_TRUE(target_approachable(s.scene, *t, cfg.margin));
  }
  EXPECT_GT(rejected, 0);
  // A hand-made enclosure: the target ringed by others is not approachable.
  auto scene = scene_test::blocked_scene();
  const auto target = scene.objects[0];
  for (int k = 0; k < 8; ++k) {
    auto o = scene.objects[1];
    o.id = 2 + k;
    const double a = k * M_PI / 4;
    o.position.head<2>() =
        target.position.head<2>() + 0.07 * Eigen::Vector2d(std::cos(a), std::sin(a));
    scene.objects.push_back(o);
  }
  EXPECT_FALSE(target_approachable(scene, target, 0.03));
}

TEST(Sampler, ImpossibleConfigurationsAreErrors) {
  SamplerConfig cfg;
  cfg.max_objects = 12;
  try {
    sample_scene(scene_test::cubes(), cfg, 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("only 9 classes"), std::string::npos) << e.what();
  }
  cfg.max_objects = 3;
  cfg.min_objects = 5;
  EXPECT_THROW(sample_scene(scene_test::cubes(), cfg, 0), cmpflow::Error);
  cfg = SamplerConfig();
  cfg.workspace.region_min = Eigen::Vector2d(0.5, 0.1);
  cfg.workspace.region_max = Eigen::Vector2d(0.52, 0.12);
  cfg.min_objects = cfg.max_objects = 7;
  cfg.max_scenes = 5;
  try {
    sample_scene(scene_test::cubes(), cfg, 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("no feasible scene"), std::string::npos) << e.what();
  }
}

}  // namespace
