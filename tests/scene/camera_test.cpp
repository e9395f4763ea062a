#include <gtest/gtest.h>

#include <cmpflow/error.hpp>
#include <cmpflow/scene/sampler.hpp>
#include <cmpflow/types/camera.hpp>

namespace {

using cmpflow::common::Camera;

TEST(Camera, PixelTablePixelRoundTripWithinHalfPixel) {
  const cmpflow::scene::Workspace ws;
  const Camera cam = ws.camera();
  double worst = 0.0;
  for (double u = -0.5; u <= cam.width - 0.5; u += 3.7) {
    for (double v = -0.5; v <= cam.height - 0.5; v += 4.1) {
      const Eigen::Vector3d p = cam.unproject({u, v}, ws.table.z);
      EXPECT_NEAR(p.z(), ws.table.z, 1e-12);
      worst = std::max(worst, (cam.project(p) - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_LT(worst, 0.5);
  EXPECT_LT(worst, 1e-6);  // in fact exact up to rounding
}

TEST(Camera, TableFillsTheImage) {
  // The whole 90 x 90 cm table is in view, and it covers most of the picture.
  const cmpflow::scene::Workspace ws;
  const Camera cam = ws.camera();
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      const Eigen::Vector3d c(ws.table.centre.x() + sx * 0.45, ws.table.centre.y() + sy * 0.45,
                              ws.table.z);
      const Eigen::Vector2d px = cam.project(c);
      EXPECT_GT(px.x(), -0.5);
      EXPECT_LT(px.x(), cam.width - 0.5);
      EXPECT_GT(px.y(), -0.5);
      EXPECT_LT(px.y(), cam.height - 0.5);
      EXPECT_TRUE(px.x() < cam.width * 0.15 || px.x() > cam.width * 0.85);
    }
  }
  // Base +x (away from the robot) is up in the image, +y (the robot's left) is left.
  const Eigen::Vector3d c(ws.table.centre.x(), ws.table.centre.y(), ws.table.z);
  EXPECT_LT(cam.project(c + Eigen::Vector3d(0.1, 0, 0)).y(), cam.project(c).y());
  EXPECT_LT(cam.project(c + Eigen::Vector3d(0, 0.1, 0)).x(), cam.project(c).x());
}

TEST(Camera, ScaledKeepsPixelCentres) {
  const Camera cam = cmpflow::scene::Workspace().camera();
  const Camera big = cam.scaled(3.0);
  const Eigen::Vector3d p(0.7, 0.2, -0.1);
  const Eigen::Vector2d a = cam.project(p), b = big.project(p);
  EXPECT_NEAR(b.x(), 3.0 * (a.x() + 0.5) - 0.5, 1e-9);
  EXPECT_NEAR(b.y(), 3.0 * (a.y() + 0.5) - 0.5, 1e-9);
}

TEST(Camera, BadPosesAreErrors) {
  const Eigen::Vector3d eye(0, 0, 1);
  try {
    Camera::look_at(eye, eye, Eigen::Vector3d::UnitX(), 45, 64, 64);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("eye and target coincide"), std::string::npos);
  }
  try {
    Camera::look_at(eye, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 45, 64, 64);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("parallel"), std::string::npos);
  }
  EXPECT_THROW(Camera::look_at(eye, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 200, 64, 64),
               cmpflow::Error);
  // A ray that meets the table behind the camera.
  const Camera up =
      Camera::look_at(eye, Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::UnitX(), 45, 64, 64);
  try {
    up.unproject({32, 32}, 0.0);
    FAIL();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("behind the camera"), std::string::npos);
  }
}

}  // namespace
