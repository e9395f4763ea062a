// A line plot with labelled axes and numbered ticks, drawn with OpenCV (the eval plugin's
// figures; internal header).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace cmpflow::eval {

// A plot's size in pixels, and where its axes' box lies inside it (from its top-left corner).
inline constexpr int kPlotWidth = 440, kPlotHeight = 320;
inline constexpr int kPlotLeft = 78, kPlotRight = kPlotWidth - 16, kPlotTop = 34,
                     kPlotBottom = kPlotHeight - 52;

// Tick values covering [lo, hi] at a step of 1, 2 or 5 × 10^k (about `count` of them), the first at
// or below lo and the last at or above hi; integers only when `integers`.
std::vector<double> nice_ticks(double lo, double hi, int count, bool integers);

// Draws `points` (x, y; non-finite ones skipped) as a line in the plot whose top-left corner is
// `origin`: the box, the ticks with their numbers on both axes, the axis labels (the y label
// turned upright along the axis) and the title above.
void draw_plot(cv::Mat& img, cv::Point origin, const std::string& title, const std::string& x_label,
               const std::string& y_label, const std::vector<cv::Point2d>& points,
               const cv::Scalar& colour);

}  // namespace cmpflow::eval
