#include <gtest/gtest.h>

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/scene/renderer.hpp>
#include <opencv2/imgproc.hpp>

#include "scene_fixtures.hpp"

namespace {

using namespace cmpflow::scene;

TEST(Renderer, TargetMaskLiesInItsTightBoxAndShowsTheObject) {
  SamplerConfig cfg;
  for (const auto* set : {&scene_test::cubes(), &scene_test::ycb()}) {
    for (std::uint64_t seed = 0; seed < 12; ++seed) {
      const auto s = sample_scene(*set, cfg, seed);
      const auto r = render_scene(s.scene, s.task.target_class, RenderConfig(), seed);
      ASSERT_EQ(r.image.rgb.type(), CV_8UC3);
      ASSERT_EQ(r.image.rgb.cols, 128);
      ASSERT_EQ(r.mask.type(), CV_8UC1);
      cv::Mat nz;
      cv::findNonZero(r.mask, nz);
      ASSERT_GT(nz.total(), 4u) << "target hardly visible, seed " << seed;
      const cv::Rect box = cv::boundingRect(nz);
      // The box is tight around the mask (touches it on all four sides).
      EXPECT_EQ(box.x, r.bbox[0]);
      EXPECT_EQ(box.y, r.bbox[1]);
      EXPECT_EQ(box.x + box.width - 1, r.bbox[2]);
      EXPECT_EQ(box.y + box.height - 1, r.bbox[3]);
      // The box mask covers every target pixel.
      const cv::Mat bm = cmpflow::common::box_mask(r.bbox, r.mask.rows, r.mask.cols);
      EXPECT_EQ(cv::countNonZero(r.mask & ~bm), 0);
      // The target's grasp point projects inside its box, and its pixels have its colour.
      const auto* t = s.scene.find_class(s.task.target_class);
      const Eigen::Vector2d g = r.image.camera.project(t->position);
      EXPECT_GE(g.x(), r.bbox[0] - 1);
      EXPECT_LE(g.x(), r.bbox[2] + 1);
      EXPECT_GE(g.y(), r.bbox[1] - 1);
      EXPECT_LE(g.y(), r.bbox[3] + 1);
      const cv::Scalar mean = cv::mean(r.image.rgb, r.mask);
      const Eigen::Vector3d m(mean[0], mean[1], mean[2]);
      const Eigen::Vector3d table = s.scene.table.colour * 255.0;
      EXPECT_LT((m / m.norm() - t->colour / t->colour.norm()).norm(),
                (m / m.norm() - table / table.norm()).norm())
          << "the masked pixels look more like the table than the target";
    }
  }
}

TEST(Renderer, TableIsBlueAndJitterIsMildAndSeeded) {
  const auto s = sample_scene(scene_test::cubes(), SamplerConfig(), 3);
  const auto a = render_scene(s.scene, -1, RenderConfig(), 1);
  const auto b = render_scene(s.scene, -1, RenderConfig(), 1);
  const auto c = render_scene(s.scene, -1, RenderConfig(), 2);
  EXPECT_EQ(cv::norm(a.image.rgb, b.image.rgb, cv::NORM_INF), 0.0);
  const double diff = cv::norm(a.image.rgb, c.image.rgb, cv::NORM_L1) / a.image.rgb.total() / 3;
  EXPECT_GT(diff, 0.5);   // jitter changes the picture...
  EXPECT_LT(diff, 30.0);  // ...mildly
  // A table pixel (a corner of the table, away from objects) is blue.
  const Eigen::Vector2d px = s.scene.camera.project(Eigen::Vector3d(
      s.scene.table.centre.x() + 0.4, s.scene.table.centre.y() - 0.4, s.scene.table.z));
  const cv::Vec3b p = a.image.rgb.at<cv::Vec3b>(static_cast<int>(px.y()), static_cast<int>(px.x()));
  EXPECT_GT(p[2], p[0] + 40);
  EXPECT_GT(p[2], p[1] + 30);
}

TEST(Renderer, NearerObjectsHideFartherOnes) {
  // Two stacked-in-view objects: a tall box in front (nearer the camera) of a cube; the cube's
  // visible mask shrinks compared with rendering it alone.
  auto scene = scene_test::blocked_scene();
  const auto alone = render_scene(scene, 0, RenderConfig(), 0);
  scene.objects[1].size = Eigen::Vector3d(0.05, 0.2, 0.4);
  scene.objects[1].position =
      Eigen::Vector3d(0.67, scene.objects[0].position.y(), scene.table.z + 0.2);
  scene.objects[1].shape = cmpflow::common::Shape::kBox;
  const auto hidden = render_scene(scene, 0, RenderConfig(), 0);
  EXPECT_LT(cv::countNonZero(hidden.mask), cv::countNonZero(alone.mask));
}

TEST(Renderer, BadInputsAreErrors) {
  const auto s = sample_scene(scene_test::cubes(), SamplerConfig(), 3);
  int missing = 0;
  while (s.scene.find_class(missing) != nullptr) ++missing;
  try {
    render_scene(s.scene, missing, RenderConfig(), 0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not in the scene"), std::string::npos);
  }
  RenderConfig cfg;
  cfg.supersample = 9;
  EXPECT_THROW(render_scene(s.scene, -1, cfg, 0), cmpflow::Error);
}

}  // namespace
