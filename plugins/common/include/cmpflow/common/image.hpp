// Image: an 8-bit RGB picture of a scene with the camera that took it, so that any consumer can
// map pixels to the table plane (e.g. the localization network's goal) without knowing the
// renderer. The cv::Mat is CV_8UC3 in R, G, B channel order (not OpenCV's usual BGR).
#pragma once

#include <opencv2/core.hpp>

#include "cmpflow/common/camera.hpp"

namespace cmpflow::common {

struct Image {
  cv::Mat rgb;    // CV_8UC3, RGB, continuous, camera.height x camera.width
  Camera camera;  // the camera that took it

  int width() const { return rgb.cols; }
  int height() const { return rgb.rows; }
};

}  // namespace cmpflow::common
