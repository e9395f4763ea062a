// Crops of the scene camera (cmpflow/types/crop.hpp) drawn by the scene renderer: the window's
// camera is the scaled camera shifted, the crop shows the target at its centre, and the top view
// shows a cube's yaw (modulo 90 degrees) the way the header says: turned counter-clockwise.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/error.hpp>
#include <cmpflow/scene/renderer.hpp>
#include <cmpflow/types/crop.hpp>
#include <opencv2/imgproc.hpp>

#include "scene_fixtures.hpp"

namespace {

using cmpflow::common::crop_camera;
using cmpflow::common::CropSpec;
using cmpflow::common::top_view;

// One cube (the target) alone on the table at yaw `yaw` (radians).
cmpflow::common::Scene lone_cube(double yaw) {
  auto s = scene_test::blocked_scene();
  s.objects.resize(1);
  s.objects[0].yaw = yaw;
  return s;
}

cmpflow::common::Image crop_around(const cmpflow::common::Scene& s, const Eigen::Vector3d& centre,
                                   const CropSpec& spec, std::uint64_t seed = 1) {
  auto view = s;
  view.camera = crop_camera(s.camera, centre, spec);
  return cmpflow::scene::render_scene(view, -1, cmpflow::scene::RenderConfig(), seed).image;
}

// The angle (degrees, modulo 90) of the edges of the largest non-table region of a top view,
// in picture coordinates (x right, y down).
double edge_angle_mod_90(const cv::Mat& view, const cv::Vec3b& table) {
  cv::Mat diff;
  cv::absdiff(view, cv::Scalar(table[0], table[1], table[2]), diff);
  cv::Mat grey, mask;
  cv::cvtColor(diff, grey, cv::COLOR_RGB2GRAY);
  cv::threshold(grey, mask, 40, 255, cv::THRESH_BINARY);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  EXPECT_FALSE(contours.empty());
  std::size_t best = 0;
  for (std::size_t k = 0; k < contours.size(); ++k) {
    if (cv::contourArea(contours[k]) > cv::contourArea(contours[best])) best = k;
  }
  cv::Point2f p[4];
  cv::minAreaRect(contours[best]).points(p);
  const double a = std::atan2(p[1].y - p[0].y, p[1].x - p[0].x) * 180.0 / M_PI;
  return std::fmod(std::fmod(a, 90.0) + 90.0, 90.0);
}

double mod_90_distance(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 90.0);
  return std::min(d, 90.0 - d);
}

TEST(Crop, TheWindowIsTheScaledCameraShiftedAndCoversTheSquare) {
  const auto s = lone_cube(0.0);
  const Eigen::Vector3d centre = cmpflow::common::grasp_point(s.objects[0]);
  const CropSpec spec{8.0, 0.12};
  const auto c = crop_camera(s.camera, centre, spec);
  const auto big = s.camera.scaled(8.0);
  const Eigen::Vector2d shift(big.cx - c.cx, big.cy - c.cy);
  EXPECT_EQ(shift.x(), std::round(shift.x()));  // a whole number of pixels
  for (const auto& p : {centre, Eigen::Vector3d(centre + Eigen::Vector3d(0.05, -0.04, 0.0))}) {
    EXPECT_LT((c.project(p) - (big.project(p) - shift)).norm(), 1e-9);
  }
  for (double dx : {-0.06, 0.06}) {
    for (double dy : {-0.06, 0.06}) {
      const Eigen::Vector2d px = c.project(centre + Eigen::Vector3d(dx, dy, 0.0));
      EXPECT_GE(px.x(), -0.5);
      EXPECT_LE(px.x(), c.width - 0.5);
      EXPECT_GE(px.y(), -0.5);
      EXPECT_LE(px.y(), c.height - 0.5);
    }
  }
  // Eight times the resolution: the window is several tens of pixels wide, not a few.
  EXPECT_GT(c.width, 40);
  EXPECT_LT(c.width, 8 * s.camera.width);
}

TEST(Crop, TheTopViewShowsTheCubesYawTurnedCounterClockwise) {
  const cv::Vec3b table(static_cast<std::uint8_t>(255 * lone_cube(0).table.colour.x()),
                        static_cast<std::uint8_t>(255 * lone_cube(0).table.colour.y()),
                        static_cast<std::uint8_t>(255 * lone_cube(0).table.colour.z()));
  for (double deg : {0.0, 12.0, 31.0, 47.0, 66.0, 80.0}) {
    const auto s = lone_cube(deg * M_PI / 180.0);
    const Eigen::Vector3d top = s.objects[0].position + Eigen::Vector3d(0, 0, 0.025);
    const auto crop = crop_around(s, top, CropSpec{8.0, 0.12});
    const cv::Mat view = top_view(crop, top, 0.12, 64);
    ASSERT_EQ(view.rows, 64);
    ASSERT_EQ(view.type(), CV_8UC3);
    // Picture y is down: a counter-clockwise turn by θ is an edge angle of -θ (modulo 90).
    EXPECT_LT(mod_90_distance(edge_angle_mod_90(view, table), -deg), 4.0) << deg << " degrees";
    // The cube is at the view's centre.
    const cv::Vec3b mid = view.at<cv::Vec3b>(32, 32);
    EXPECT_GT(cv::norm(cv::Vec3d(mid) - cv::Vec3d(table)), 40.0) << "the centre shows the table";
  }
}

TEST(Crop, BadWindowsAreErrors) {
  const auto s = lone_cube(0.0);
  const Eigen::Vector3d centre = cmpflow::common::grasp_point(s.objects[0]);
  EXPECT_THROW(crop_camera(s.camera, centre, CropSpec{0.5, 0.12}), cmpflow::Error);
  EXPECT_THROW(crop_camera(s.camera, centre, CropSpec{8.0, 0.0}), cmpflow::Error);
  EXPECT_THROW(crop_camera(s.camera, Eigen::Vector3d(NAN, 0, 0), CropSpec{}), cmpflow::Error);
  EXPECT_THROW(crop_camera(s.camera, Eigen::Vector3d(40.0, 30.0, -0.1), CropSpec{}), cmpflow::Error);
  EXPECT_THROW(crop_camera(s.camera, s.camera.position + Eigen::Vector3d(0, 0, 1.0), CropSpec{}),
               cmpflow::Error);
  cmpflow::common::Image empty;
  EXPECT_THROW(top_view(empty, centre, 0.12, 32), cmpflow::Error);
}

}  // namespace
