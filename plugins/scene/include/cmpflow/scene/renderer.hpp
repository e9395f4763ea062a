// Rendering a scene with OpenCV: the camera's view of the blue table and the objects as shaded
// solids (Lambert + ambient light, soft cast shadows), drawn far to near (painter's algorithm)
// with back faces culled so tops and the sides facing the camera show; digits warped onto cube
// tops; mild light and colour jitter and sensor noise drawn from the seed. Rendered at
// `supersample` times the size and reduced (area filter) for anti-aliasing. Also returns the
// target's visible silhouette (mask) and its tight bounding box in image pixels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>

#include "cmpflow/types/image.hpp"
#include "cmpflow/types/scene.hpp"

namespace cmpflow::scene {

struct RenderConfig {
  int supersample = 3;          // 1..4
  double light_jitter = 0.10;   // relative brightness and light-direction jitter
  double colour_jitter = 0.05;  // per-object relative colour jitter
  double noise = 2.0;           // sensor noise sd in 8-bit levels
  bool shadows = true;
};

struct Rendered {
  common::Image image;
  cv::Mat mask;                                    // CV_8UC1, 1 on the target's visible pixels
  Eigen::Vector4d bbox = Eigen::Vector4d::Zero();  // (u0, v0, u1, v1), inclusive pixels
};

// `target_class` < 0: no mask or box. Throws cmpflow::Error when the class is not in the scene.
Rendered render_scene(const common::Scene& scene, int target_class, const RenderConfig& config,
                      std::uint64_t seed);

// Draws a trajectory (T x 3, base frame) onto an RGB image through its camera: a polyline with
// a dot at the start and a ring at the end. For contact sheets and reports.
void draw_trajectory(cv::Mat& rgb, const common::Camera& camera, const Eigen::MatrixXd& positions,
                     const cv::Scalar& colour, int thickness = 1);

}  // namespace cmpflow::scene
