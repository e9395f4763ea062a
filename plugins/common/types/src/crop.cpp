// Crops of the scene camera and their top views (cmpflow/types/crop.hpp).
#include "cmpflow/types/crop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cmpflow/error.hpp>
#include <opencv2/imgproc.hpp>

namespace cmpflow::common {
namespace {

// The square's corners, in the order of the top view's corners: far left (+x, +y), far right,
// near right, near left.
std::array<Eigen::Vector3d, 4> square(const Eigen::Vector3d& c, double window) {
  const double h = 0.5 * window;
  return {Eigen::Vector3d(c.x() + h, c.y() + h, c.z()), Eigen::Vector3d(c.x() + h, c.y() - h, c.z()),
          Eigen::Vector3d(c.x() - h, c.y() - h, c.z()), Eigen::Vector3d(c.x() - h, c.y() + h, c.z())};
}

}  // namespace

Camera crop_camera(const Camera& camera, const Eigen::Vector3d& centre, const CropSpec& spec) {
  if (!(spec.factor >= 1.0 && spec.factor <= 32.0)) {
    throw Error("a crop's factor must be in [1, 32], not " + std::to_string(spec.factor));
  }
  if (!(spec.window > 0.0 && spec.window <= 2.0)) {
    throw Error("a crop's window must be in (0, 2] m, not " + std::to_string(spec.window));
  }
  if (!centre.allFinite()) throw Error("a crop's centre is not finite");
  const Camera big = camera.scaled(spec.factor);
  double u0 = INFINITY, v0 = INFINITY, u1 = -INFINITY, v1 = -INFINITY;
  for (const Eigen::Vector3d& p : square(centre, spec.window)) {
    if (big.to_camera(p).z() <= 1e-6) throw Error("a crop's window is behind the camera");
    const Eigen::Vector2d px = big.project(p);
    u0 = std::min(u0, px.x());
    v0 = std::min(v0, px.y());
    u1 = std::max(u1, px.x());
    v1 = std::max(v1, px.y());
  }
  const auto clamp = [](double x, int n) {
    return static_cast<int>(std::clamp(x, 0.0, static_cast<double>(n - 1)));
  };
  const int a = clamp(std::floor(u0), big.width), b = clamp(std::ceil(u1), big.width);
  const int c = clamp(std::floor(v0), big.height), d = clamp(std::ceil(v1), big.height);
  if (u1 < -0.5 || v1 < -0.5 || u0 > big.width - 0.5 || v0 > big.height - 0.5 || b <= a || d <= c) {
    throw Error("a crop's window falls outside the camera's image");
  }
  Camera out = big;
  out.cx -= a;
  out.cy -= c;
  out.width = b - a + 1;
  out.height = d - c + 1;
  return out;
}

cv::Mat top_view(const Image& crop, const Eigen::Vector3d& centre, double window, int size) {
  if (size < 4 || size > 1024) throw Error("a top view's size must be in [4, 1024] px");
  if (crop.rgb.empty() || crop.rgb.type() != CV_8UC3) throw Error("a top view needs an RGB crop");
  if (!(window > 0.0) || !centre.allFinite()) throw Error("a top view needs a window and a centre");
  const int big = 2 * size;  // resampled at twice the size, then area-reduced (no aliasing)
  const float e = static_cast<float>(big) - 0.5F;
  const std::array<cv::Point2f, 4> to{cv::Point2f(-0.5F, -0.5F), cv::Point2f(e, -0.5F),
                                      cv::Point2f(e, e), cv::Point2f(-0.5F, e)};
  std::array<cv::Point2f, 4> from;
  const auto corners = square(centre, window);
  for (int k = 0; k < 4; ++k) {
    if (crop.camera.to_camera(corners[k]).z() <= 1e-6) throw Error("a top view behind the camera");
    const Eigen::Vector2d px = crop.camera.project(corners[k]);
    from[k] = cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  const cv::Mat h = cv::getPerspectiveTransform(to.data(), from.data());
  cv::Mat fine, out;
  cv::warpPerspective(crop.rgb, fine, h, cv::Size(big, big), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::resize(fine, out, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  return out;
}

const CropSet::Split& CropSet::split(const std::string& name) const {
  std::string there;
  for (const Split& s : splits) {
    if (s.name == name) return s;
    there += (there.empty() ? "" : ", ") + s.name;
  }
  throw Error("the crops hold no split '" + name + "' (they hold: " +
              (there.empty() ? "none" : there) + ")");
}

}  // namespace cmpflow::common
