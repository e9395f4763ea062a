#include "cmpflow/types/camera.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cmpflow/error.hpp>
#include <numbers>
#include <sstream>

namespace cmpflow::common {

Camera Camera::look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up, double fov_deg, int width, int height) {
  if (width < 8 || height < 8) {
    throw Error("camera: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is too small; expected at least 8x8");
  }
  if (!(fov_deg > 1.0 && fov_deg < 170.0)) {
    throw Error("camera: field of view " + std::to_string(fov_deg) +
                " deg is out of range; expected (1, 170) degrees");
  }
  Eigen::Vector3d z = target - eye;
  if (z.norm() < 1e-9) throw Error("camera: eye and target coincide; move the camera");
  z.normalize();
  // Image "down" is the opposite of `up` projected onto the image plane.
  Eigen::Vector3d y = -(up - up.dot(z) * z);
  if (y.norm() < 1e-9) {
    throw Error("camera: the up vector is parallel to the viewing direction; choose another up");
  }
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  Camera c;
  c.width = width;
  c.height = height;
  c.rotation.col(0) = x;
  c.rotation.col(1) = y;
  c.rotation.col(2) = z;
  c.position = eye;
  const double f = 0.5 * width / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0);
  c.fx = c.fy = f;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

Eigen::Vector3d Camera::to_camera(const Eigen::Vector3d& p_base) const {
  return rotation.transpose() * (p_base - position);
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& p_base) const {
  const Eigen::Vector3d p = to_camera(p_base);
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Vector3d Camera::unproject(const Eigen::Vector2d& pixel, double plane_z) const {
  const Eigen::Vector3d ray_cam((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0);
  const Eigen::Vector3d ray = rotation * ray_cam;
  if (std::abs(ray.z()) < 1e-12) {
    throw Error("camera: the ray through pixel (" + std::to_string(pixel.x()) + ", " +
                std::to_string(pixel.y()) +
                ") is parallel to the plane z = " + std::to_string(plane_z));
  }
  const double t = (plane_z - position.z()) / ray.z();
  if (t <= 0.0) {
    throw Error("camera: the plane z = " + std::to_string(plane_z) + " is behind the camera at " +
                "pixel (" + std::to_string(pixel.x()) + ", " + std::to_string(pixel.y()) + ")");
  }
  return position + t * ray;
}

Camera Camera::scaled(double factor) const {
  Camera c = *this;
  c.width = static_cast<int>(std::lround(width * factor));
  c.height = static_cast<int>(std::lround(height * factor));
  c.fx = fx * factor;
  c.fy = fy * factor;
  c.cx = factor * (cx + 0.5) - 0.5;
  c.cy = factor * (cy + 0.5) - 0.5;
  return c;
}

bool Camera::operator==(const Camera& o) const {
  return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx &&
         cy == o.cy && rotation == o.rotation && position == o.position;
}

}  // namespace cmpflow::common
