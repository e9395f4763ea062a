// Camera: a pinhole camera with its pose in Baxter's base frame (x forward, y left, z up, metres).
// Scenes are rendered through it, and the localization network's goal pixel is lifted back to the
// table plane through it, so both directions live here, in one place, with one pixel convention:
// pixel (u, v) = (column, row) with integer values at pixel centres (OpenCV's convention), so the
// image spans u in [-0.5, width - 0.5].
#pragma once

#include <Eigen/Core>

namespace cmpflow::common {

struct Camera {
  int width = 128;
  int height = 128;
  double fx = 100.0, fy = 100.0;  // focal lengths in pixels
  double cx = 63.5, cy = 63.5;    // principal point in pixels
  // Columns are the camera's axes in the base frame: x to the image's right, y down the image,
  // z along the optical axis (into the scene).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // optical centre in the base frame

  // A camera at `eye` looking at `target`; `up` (base frame) points to the top of the image.
  // `fov_deg` is the full horizontal field of view. Throws cmpflow::Error on a degenerate pose.
  static Camera look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up, double fov_deg, int width, int height);

  // Base-frame point -> camera frame.
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p_base) const;
  // Base-frame point -> pixel. The point must be in front of the camera (z_cam > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p_base) const;
  // Pixel -> the base-frame point where its ray meets the horizontal plane z = plane_z.
  // Throws cmpflow::Error when the ray is parallel to the plane or meets it behind the camera.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel, double plane_z) const;
  // The same camera for an image `factor` times larger (supersampling); keeps the pixel-centre
  // convention exact: u' = factor * (u + 0.5) - 0.5.
  Camera scaled(double factor) const;

  bool operator==(const Camera& o) const;
};

}  // namespace cmpflow::common
