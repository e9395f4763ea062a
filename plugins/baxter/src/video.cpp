#include "cmpflow/baxter/video.hpp"

#include <cmath>
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace cmpflow::baxter {

cv::Point video_pixel(const common::Camera& camera, int scale, const Eigen::Vector3d& p) {
  const Eigen::Vector2d uv = camera.scaled(scale).project(p);
  return {static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))};
}

namespace {

// Points in front of the camera, as pixels (a point behind it has no pixel).
std::vector<cv::Point> pixels(const common::Camera& camera, int scale,
                              const std::vector<Eigen::Vector3d>& pts) {
  std::vector<cv::Point> out;
  for (const auto& p : pts)
    if (camera.to_camera(p).z() > 1e-6) out.push_back(video_pixel(camera, scale, p));
  return out;
}

}  // namespace

cv::Mat draw_video_frame(const ArmChain& arm, const common::Camera& camera, int scale,
                         const cv::Mat& background, const JointVector& q,
                         const std::vector<Eigen::Vector3d>& path,
                         const std::vector<Eigen::Vector3d>& executed, bool success,
                         const std::string& caption, common::TextPainter& text) {
  cv::Mat img = background.clone();
  const int line = std::max(1, scale / 2);
  const auto planned = pixels(camera, scale, path);
  if (planned.size() > 1) cv::polylines(img, planned, false, {0, 215, 255}, line, cv::LINE_AA);
  const auto done = pixels(camera, scale, executed);
  const cv::Scalar trail = success ? cv::Scalar(40, 180, 40) : cv::Scalar(40, 40, 230);
  if (done.size() > 1) cv::polylines(img, done, false, trail, line, cv::LINE_AA);
  if (q.allFinite()) {
    const auto frames = arm.frames(q);
    std::vector<Eigen::Vector3d> joints;
    for (const auto& f : frames) joints.push_back(f.translation());
    const auto px = pixels(camera, scale, joints);
    if (px.size() == joints.size()) {
      for (std::size_t i = 1; i < px.size(); ++i)
        cv::line(img, px[i - 1], px[i], {50, 50, 50}, 2 * line + 1, cv::LINE_AA);
      for (std::size_t i = 0; i + 1 < px.size(); ++i)
        cv::circle(img, px[i], line + 1, {20, 20, 20}, cv::FILLED, cv::LINE_AA);
      cv::circle(img, px.back(), line + 3, kEffectorColour, cv::FILLED, cv::LINE_8);
    }
  }
  cv::rectangle(img, {0, 0}, {img.cols, 22}, {255, 255, 255}, cv::FILLED);
  text.put(img, caption, {6, 16}, 14, {0, 0, 0});
  return img;
}

void write_episode_video(const std::filesystem::path& file, const ArmChain& arm,
                         const common::Image& image, const common::Outcome& o,
                         const std::vector<Eigen::Vector3d>& path, const VideoOptions& options) {
  if (o.joints.rows() > 0 && o.joints.cols() != kArmDof) {
    throw Error("episode " + std::to_string(o.episode) + ": the recorded joints are " +
                std::to_string(o.joints.rows()) + " x " + std::to_string(o.joints.cols()) +
                ", expected E x " + std::to_string(kArmDof) + " (an execute node's outcome)");
  }
  if (image.rgb.empty() || image.rgb.type() != CV_8UC3) {
    throw Error("episode " + std::to_string(o.episode) + ": the scene image is empty or not RGB");
  }
  const int s = options.scale;
  cv::Mat background;
  cv::cvtColor(image.rgb, background, cv::COLOR_RGB2BGR);
  cv::resize(background, background, {}, s, s, cv::INTER_NEAREST);
  const cv::Size size(background.cols & ~1, background.rows & ~1);  // the codec wants even sizes
  background = background(cv::Rect({0, 0}, size)).clone();
  const Eigen::Index samples = o.joints.rows();
  const int frames = static_cast<int>(std::max<Eigen::Index>(
      1, std::min<Eigen::Index>(options.frames, std::max<Eigen::Index>(samples, 1))));
  const bool success = o.verdict == common::Verdict::kSuccess;
  common::TextPainter text;
  write_atomic(file, [&](const std::filesystem::path& tmp) {
    // VideoWriter picks the container by the extension: write "<tmp>.mp4", then move it.
    const std::filesystem::path mp4 = tmp.string() + ".mp4";
    cv::VideoWriter writer(mp4.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options.fps,
                           size);
    if (!writer.isOpened()) {
      throw Error("cannot write the MP4 " + file.string() +
                  ": OpenCV's video writer has no 'mp4v' encoder (Debian's libopencv-videoio "
                  "with FFmpeg has one)");
    }
    for (int k = 0; k < frames; ++k) {
      const Eigen::Index i =
          samples == 0 ? -1 : (frames == 1 ? samples - 1 : k * (samples - 1) / (frames - 1));
      JointVector q = JointVector::Constant(std::nan(""));
      std::vector<Eigen::Vector3d> done;
      if (i >= 0) {
        q = o.joints.row(i).transpose();
        for (Eigen::Index r = 0; r <= i && r < o.executed.rows(); ++r)
          done.emplace_back(o.executed.row(r).transpose());
      }
      char clock[48];  // the recorded samples are evenly spaced in simulated time
      std::snprintf(clock, sizeof clock, "   t = %.1f s",
                    samples > 1 ? o.sim_seconds * static_cast<double>(i) / (samples - 1) : 0.0);
      const std::string caption = std::string(common::to_string(o.verdict)) + " · episode " +
                                  std::to_string(o.episode) + clock;
      writer.write(draw_video_frame(arm, image.camera, s, background, q, path, done, success,
                                    caption, text));
    }
    writer.release();
    cv::VideoCapture check(mp4.string());
    if (!check.isOpened() || check.get(cv::CAP_PROP_FRAME_COUNT) < 1) {
      throw Error("the MP4 " + file.string() + " was written but does not open again");
    }
    std::filesystem::rename(mp4, tmp);
  });
}

}  // namespace cmpflow::baxter
