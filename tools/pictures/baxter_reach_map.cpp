// Measures the left arm's top-down reachable region with the plugin's IK and gripper (the figures
// and picture in docs/baxter.md): a grid over x, y at the given heights of the tool frame, each
// point tested by reachable_top_down, and with the default 10 cm lift. Prints, per x, the reachable
// y intervals, and writes a PNG map when given a path.
//   baxter_reach_map [out.png]
#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/reach.hpp"
#include "cmpflow/draw/text.hpp"

int main(int argc, char** argv) {
  using cmpflow::baxter::reachable_top_down;
  const double step = 0.025, x0 = 0.0, x1 = 1.3, y0 = -0.8, y1 = 1.4;
  const std::vector<double> heights = {-0.13, 0.02};  // cube grasp point; 15 cm hover above it
  const int nx = static_cast<int>((x1 - x0) / step + 0.5) + 1;
  const int ny = static_cast<int>((y1 - y0) / step + 0.5) + 1;
  const int cell = 6;
  cv::Mat img(nx * cell, static_cast<int>(heights.size()) * (ny * cell + 20), CV_8UC3,
              cv::Scalar(255, 255, 255));
  long calls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t h = 0; h < heights.size(); ++h) {
    std::printf("tool frame z = %+.3f m (base frame); reachable y per x (with 0.10 m lift):\n",
                heights[h]);
    for (int ix = 0; ix < nx; ++ix) {
      const double x = x0 + ix * step;
      std::string row;
      bool in = false;
      double start = 0;
      for (int iy = 0; iy <= ny; ++iy) {
        const double y = y0 + iy * step;
        bool ok = false;
        if (iy < ny) {
          ok = reachable_top_down({x, y, heights[h]}, 0.10);
          ++calls;
          const cv::Scalar colour = ok ? cv::Scalar(80, 160, 60) : cv::Scalar(235, 235, 235);
          // Image: x (forward) points up, y (left) points left, as seen from above.
          const int r = (nx - 1 - ix) * cell,
                    c = static_cast<int>(h) * (ny * cell + 20) + (ny - 1 - iy) * cell;
          cv::rectangle(img, cv::Rect(c, r, cell - 1, cell - 1), colour, cv::FILLED);
        }
        if (ok && !in) {
          in = true;
          start = y;
        } else if (!ok && in) {
          in = false;
          char buf[64];
          std::snprintf(buf, sizeof buf, " [%.3f, %.3f]", start, y - step);
          row += buf;
        }
      }
      if (!row.empty()) std::printf("  x %.3f:%s\n", x, row.c_str());
    }
  }
  // Overlays per panel: the default table (common::TableTop, centre (0.65, 0.30), 0.9 x 0.9 m) in
  // blue, the S0 joint as a red dot, and the height in the corner.
  const auto to_px = [&](std::size_t h, double x, double y) {
    return cv::Point(static_cast<int>(h) * (ny * cell + 20) +
                         static_cast<int>((y1 - y) / step * cell + cell / 2),
                     static_cast<int>((x1 - x) / step * cell + cell / 2));
  };
  cmpflow::common::TextPainter text;
  for (std::size_t h = 0; h < heights.size(); ++h) {
    cv::rectangle(img, to_px(h, 1.10, 0.75), to_px(h, 0.20, -0.15), cv::Scalar(200, 60, 20), 2);
    cv::circle(img, to_px(h, 0.064, 0.259), 5, cv::Scalar(30, 30, 220), cv::FILLED);
    char label[64];
    std::snprintf(label, sizeof label, "tool z %+.2f m", heights[h]);
    text.put(img, label, to_px(h, 1.25, 1.35), 15, cv::Scalar(0, 0, 0));
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%ld queries in %.2f s (%.3f ms each, including the lift check)\n", calls, s,
              1e3 * s / calls);
  if (argc > 1) cv::imwrite(argv[1], img);
  return 0;
}
