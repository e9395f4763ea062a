#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "cmpflow/draw/text.hpp"

namespace cmpflow::eval {

std::vector<double> nice_ticks(double lo, double hi, int count, bool integers) {
  if (!(hi > lo)) {  // one value (or none): a unit around it
    lo -= integers ? 1.0 : std::max(0.5, 0.1 * std::abs(lo));
    hi = lo + 2.0 * (integers ? 1.0 : std::max(0.5, 0.1 * std::abs(hi)));
  }
  const double raw = (hi - lo) / std::max(1, count - 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  if (integers) step = std::max(1.0, std::round(step));
  std::vector<double> ticks;
  const double first = std::floor(lo / step + 1e-9) * step;
  for (double v = first; v < hi + step - 1e-9 * step; v += step) ticks.push_back(v);
  if (ticks.size() < 2) ticks.push_back(first + step);
  return ticks;
}

namespace {

// The tick numbers' text: as many decimals as the step needs.
std::string tick_text(double v, double step) {
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  char buf[32];
  if (std::abs(v) >= 1e5 || (v != 0 && std::abs(v) < 1e-4)) {
    std::snprintf(buf, sizeof buf, "%.2g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 0.5 * step * 1e-6 ? 0.0 : v);
  }
  return buf;
}

const cv::Scalar kInk(0, 0, 0), kGrid(230, 230, 230), kTickInk(60, 60, 60);

// `text` turned upright (reading bottom to top), centred on `centre`: drawn on white, rotated and
// laid over the image by the darker of the two.
void put_upright(cv::Mat& img, common::TextPainter& painter, const std::string& text,
                 cv::Point centre, int height) {
  const cv::Size ts = painter.size(text, height);
  cv::Mat strip(height + 4, ts.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  painter.put(strip, text, {2, ts.height + 2}, height, kInk);
  cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
  cv::Rect r(centre.x - strip.cols / 2, centre.y - strip.rows / 2, strip.cols, strip.rows);
  r &= cv::Rect(0, 0, img.cols, img.rows);
  if (r.empty()) return;
  cv::Mat roi = img(r);
  cv::min(roi,
          strip(cv::Rect(r.x - (centre.x - strip.cols / 2), r.y - (centre.y - strip.rows / 2),
                         r.width, r.height)),
          roi);
}

}  // namespace

void draw_plot(cv::Mat& img, cv::Point origin, const std::string& title, const std::string& x_label,
               const std::string& y_label, const std::vector<cv::Point2d>& points,
               const cv::Scalar& colour) {
  const int left = origin.x + kPlotLeft, right = origin.x + kPlotRight;
  const int top = origin.y + kPlotTop, bottom = origin.y + kPlotBottom;
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (const auto& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x);
    y_lo = std::min(y_lo, p.y), y_hi = std::max(y_hi, p.y);
  }
  if (x_lo > x_hi) x_lo = x_hi = y_lo = y_hi = 0;  // nothing finite: empty axes
  const std::vector<double> xt = nice_ticks(x_lo, x_hi, 6, true);
  const std::vector<double> yt = nice_ticks(y_lo, y_hi, 6, false);
  auto px = [&](const cv::Point2d& p) {
    return cv::Point(left + static_cast<int>(std::lround(
                                (p.x - xt.front()) / (xt.back() - xt.front()) * (right - left))),
                     bottom - static_cast<int>(std::lround(
                                  (p.y - yt.front()) / (yt.back() - yt.front()) * (bottom - top))));
  };
  common::TextPainter text;
  for (const double v : yt) {
    const int y = px({xt.front(), v}).y;
    cv::line(img, {left, y}, {right, y}, kGrid, 1);
    cv::line(img, {left - 5, y}, {left, y}, kInk, 1);
    const std::string s = tick_text(v, yt[1] - yt[0]);
    const cv::Size ts = text.size(s, 12);
    text.put(img, s, {left - 8 - ts.width, y + ts.height / 2}, 12, kTickInk);
  }
  for (const double v : xt) {
    const int x = px({v, yt.front()}).x;
    cv::line(img, {x, bottom}, {x, bottom + 5}, kInk, 1);
    const std::string s = tick_text(v, 1.0);
    text.put(img, s, {x - text.size(s, 12).width / 2, bottom + 20}, 12, kTickInk);
  }
  cv::rectangle(img, {left, top}, {right, bottom}, kInk, 1);
  text.put(img, x_label, {(left + right - text.size(x_label, 14).width) / 2, bottom + 42}, 14,
           kInk);
  put_upright(img, text, y_label, {origin.x + 14, (top + bottom) / 2}, 14);
  text.put(img, title, {left, top - 12}, 15, kInk);
  std::vector<cv::Point> pts;
  for (const auto& p : points)
    if (std::isfinite(p.x) && std::isfinite(p.y)) pts.push_back(px(p));
  if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  for (const auto& p : pts) cv::circle(img, p, 3, colour, cv::FILLED, cv::LINE_AA);
}

}  // namespace cmpflow::eval
