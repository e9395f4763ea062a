// Text in pictures, in any script: UTF-8 drawn by OpenCV's freetype module with DejaVu Sans
// (Debian's fonts-dejavu-core; the file CMake found). OpenCV's own cv::putText has the Hershey
// fonts, ASCII only: "CMP − LN" lost its minus, "σ" and "×" came out as "?". Every picture writer
// draws its text through this painter (make one per picture: it holds the loaded font).
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/freetype.hpp>
#include <string>

namespace cmpflow::common {

class TextPainter {
 public:
  // Loads `font` (default: the configured DejaVu Sans); throws cmpflow::Error naming the file and
  // the package to install when it cannot be read.
  TextPainter();
  explicit TextPainter(const std::filesystem::path& font);

  // Draws `utf8` with the left end of its baseline at `origin` (as cv::putText), `height` pixels
  // from the font's lowest descender to its highest ascender, anti-aliased. Throws cmpflow::Error
  // when `utf8` is not valid UTF-8 (saying at which byte).
  void put(cv::Mat& img, const std::string& utf8, cv::Point origin, int height,
           const cv::Scalar& colour);
  // The size `utf8` takes at `height` (as cv::getTextSize: the height above the baseline), and in
  // `baseline` how far it reaches below it.
  cv::Size size(const std::string& utf8, int height, int* baseline = nullptr);

  static std::filesystem::path default_font();

 private:
  cv::Ptr<cv::freetype::FreeType2> ft_;
};

}  // namespace cmpflow::common
