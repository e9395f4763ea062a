// An episode as a person would film it: a short MP4 from the scene camera. Each frame is the
// camera's image of the scene (magnified), the arm's links at that moment's measured joints
// projected by the same camera model (plugins/common/types' Camera, the renderer's), the sampled
// path the model proposed (yellow: the table is blue), the tool's executed path so far (green on
// success, red otherwise) and the end effector as a magenta dot, with the verdict and the time as
// the caption.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/kinematics.hpp"
#include "cmpflow/draw/text.hpp"
#include "cmpflow/types/image.hpp"
#include "cmpflow/types/outcome.hpp"

namespace cmpflow::baxter {

struct VideoOptions {
  int scale = 4;      // the camera image's magnification
  int frames = 48;    // frames over the whole episode (fewer when fewer samples were recorded)
  double fps = 12.0;  // frames per second
};

inline const cv::Scalar kEffectorColour(255, 0, 255);  // BGR: the end effector's dot

// The pixel of `p` (base frame) in an image magnified `scale` times (OpenCV's pixel-centre
// convention, as Camera::scaled).
cv::Point video_pixel(const common::Camera& camera, int scale, const Eigen::Vector3d& p);

// One frame: `background` (the camera image, BGR, already magnified) with the arm at `q`, the
// sampled `path`, the `executed` tool path so far and `caption`.
cv::Mat draw_video_frame(const ArmChain& arm, const common::Camera& camera, int scale,
                         const cv::Mat& background, const JointVector& q,
                         const std::vector<Eigen::Vector3d>& path,
                         const std::vector<Eigen::Vector3d>& executed, bool success,
                         const std::string& caption, common::TextPainter& text);

// Writes the episode `o` seen in `image` as an MP4 (MPEG-4 part 2, 'mp4v') at `file`, through a
// temporary file renamed into place, and reads it back: throws cmpflow::Error when the joints are
// not E × 7, when OpenCV cannot write the codec or when the written file does not open again.
// An episode without recorded joints (nothing executed) shows the scene and the path only.
void write_episode_video(const std::filesystem::path& file, const ArmChain& arm,
                         const common::Image& image, const common::Outcome& o,
                         const std::vector<Eigen::Vector3d>& path, const VideoOptions& options);

}  // namespace cmpflow::baxter
