// Image: an 8-bit RGB picture of a scene with the camera that took it, so that any consumer can
// map pixels to the table plane (e.g. the localization network's goal) without knowing the
// renderer. The cv::Mat is CV_8UC3 in R, G, B channel order (not OpenCV's usual BGR).
// A rendered (simulated) image also carries its ground truth for the task's target: the visible
// silhouette and its tight box, which datasets store and the localization network learns from.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "cmpflow/types/camera.hpp"

namespace cmpflow::common {

struct Image {
  cv::Mat rgb;    // CV_8UC3, RGB, continuous, camera.height x camera.width
  Camera camera;  // the camera that took it
  // Ground truth of the target, when known (rendered scenes): CV_8UC1, 1 on the target's visible
  // pixels (empty when unknown), and its box (u0, v0, u1, v1), inclusive pixels.
  cv::Mat target_mask;
  Eigen::Vector4d target_box = Eigen::Vector4d::Zero();

  bool has_target() const { return !target_mask.empty(); }

  int width() const { return rgb.cols; }
  int height() const { return rgb.rows; }
};

}  // namespace cmpflow::common
