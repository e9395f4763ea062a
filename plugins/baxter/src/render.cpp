#include "cmpflow/baxter/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "cmpflow/draw/text.hpp"

namespace cmpflow::baxter {
namespace {

// Maps a world point onto one panel: (u, v) = chosen world axes, scaled and offset.
struct View {
  cv::Rect panel;
  double u0, u1, v0, v1;  // world range along the panel's horizontal / vertical axes
  bool top;  // top view: horizontal = -y, vertical = x; side view: horizontal = x, vertical = z
  cv::Point at(const Eigen::Vector3d& p) const {
    const double h = top ? -p.y() : p.x(), v = top ? p.x() : p.z();
    const double sx = panel.width / (u1 - u0), sy = panel.height / (v1 - v0);
    const double s = std::min(sx, sy);
    return {panel.x + static_cast<int>((h - u0) * s),
            panel.y + panel.height - static_cast<int>((v - v0) * s)};
  }
  double scale() const { return std::min(panel.width / (u1 - u0), panel.height / (v1 - v0)); }
};

void polyline(cv::Mat& img, const View& view, const std::vector<Eigen::Vector3d>& path,
              const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> pts;
  for (const auto& p : path) pts.push_back(view.at(p));
  if (pts.size() > 1) cv::polylines(img, pts, false, colour, thickness, cv::LINE_AA);
}

// Points on an object's surface whose convex hull is its outline in either view: a box's 8
// corners; a cylinder's top and bottom rims (a circle from above, a rectangle from the side); a
// sphere's three great circles (a circle from anywhere).
std::vector<Eigen::Vector3d> corners(const ObjectSpec& o) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::Vector3d half = 0.5 * o.size;
  if (o.kind == ObjectSpec::Kind::kBox) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d c(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
      out.push_back(o.pose * Eigen::Vector3d(c.cwiseProduct(half)));
    }
    return out;
  }
  constexpr int kPoints = 32;
  for (int k = 0; k < kPoints; ++k) {
    const double a = 2.0 * M_PI * k / kPoints, ca = std::cos(a), sa = std::sin(a);
    if (o.kind == ObjectSpec::Kind::kCylinder) {
      for (const double z : {-half.z(), half.z()}) {
        out.push_back(o.pose * Eigen::Vector3d(ca * half.x(), sa * half.y(), z));
      }
    } else {
      out.push_back(o.pose * Eigen::Vector3d(ca * half.x(), sa * half.y(), 0.0));
      out.push_back(o.pose * Eigen::Vector3d(ca * half.x(), 0.0, sa * half.z()));
      out.push_back(o.pose * Eigen::Vector3d(0.0, ca * half.y(), sa * half.z()));
    }
  }
  return out;
}

void draw_object(cv::Mat& img, const View& view, const ObjectSpec& o, bool target) {
  std::vector<cv::Point> pts;
  for (const auto& c : corners(o)) pts.push_back(view.at(c));
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  cv::fillConvexPoly(img, hull, target ? cv::Scalar(60, 170, 250) : cv::Scalar(150, 150, 150),
                     cv::LINE_AA);
  if (target) cv::polylines(img, hull, true, cv::Scalar(0, 90, 200), 2, cv::LINE_AA);
}

}  // namespace

cv::Mat render_episode(const ArmChain& arm, const EpisodeScene& scene,
                       const std::vector<Eigen::Vector3d>& planned, const EpisodeResult& result,
                       int width) {
  const int height = static_cast<int>(0.6 * width);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int caption = 56, pad = 10;
  const int panel_h = height - caption - 2 * pad;
  const View top{cv::Rect(pad, pad, width / 2 - 2 * pad, panel_h), -1.0, 0.3, -0.1, 1.2, true};
  const View side{
      cv::Rect(width / 2 + pad, pad, width / 2 - 2 * pad, panel_h), -0.1, 1.2, -0.3, 0.8, false};
  // Table.
  const Eigen::Vector3d c = table_top_centre(scene);
  const Eigen::Vector3d half(0.5 * scene.table.size.x(), 0.5 * scene.table.size.y(), 0.0);
  cv::rectangle(img, top.at(c + Eigen::Vector3d(half.x(), half.y(), 0)),
                top.at(c - Eigen::Vector3d(half.x(), half.y(), 0)), cv::Scalar(160, 70, 30),
                cv::FILLED);
  cv::rectangle(img, side.at(c + Eigen::Vector3d(-half.x(), 0, 0)),
                side.at(c + Eigen::Vector3d(half.x(), 0, -0.04)), cv::Scalar(160, 70, 30),
                cv::FILLED);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const bool target = static_cast<int>(i) == scene.target;
    draw_object(img, top, scene.objects[i], target);
    draw_object(img, side, scene.objects[i], target);
  }
  // The arm at the approach's end (the last planned joints), as a chain of link segments.
  const std::vector<JointVector>& qs = result.planned_joints;
  if (!qs.empty()) {
    const auto frames = arm.frames(qs.back());
    for (const View* v : {&top, &side}) {
      cv::Point prev = v->at(frames[0].translation());
      cv::circle(img, prev, 5, cv::Scalar(40, 40, 40), cv::FILLED, cv::LINE_AA);
      for (int i = 1; i <= kArmDof; ++i) {
        const cv::Point p = v->at(frames[i].translation());
        cv::line(img, prev, p, cv::Scalar(60, 60, 60), 7, cv::LINE_AA);
        cv::circle(img, p, 4, cv::Scalar(20, 20, 20), cv::FILLED, cv::LINE_AA);
        prev = p;
      }
    }
  }
  const cv::Scalar executed =
      result.verdict == Verdict::kSuccess ? cv::Scalar(40, 160, 40) : cv::Scalar(40, 40, 220);
  for (const View* v : {&top, &side}) {
    polyline(img, *v, planned, cv::Scalar(200, 110, 20), 2);
    polyline(img, *v, result.executed_tool, executed, 2);
    cv::drawMarker(img, v->at(scene.grasp_point), cv::Scalar(0, 0, 0), cv::MARKER_CROSS, 14, 2);
  }
  common::TextPainter text;
  text.put(img, "top (x up, y left)", {top.panel.x + 4, top.panel.y + 16}, 14, cv::Scalar(0, 0, 0));
  text.put(img, "side (x right, z up)", {side.panel.x + 4, side.panel.y + 16}, 14,
           cv::Scalar(0, 0, 0));
  std::string verdict = to_string(result.verdict);
  std::transform(verdict.begin(), verdict.end(), verdict.begin(), ::toupper);
  text.put(img, verdict, {pad, height - caption + 20}, 22, executed);
  std::string reason = result.reason;
  if (reason.size() > 130) {  // cut at a character's first byte, not inside a UTF-8 sequence
    std::size_t cut = 127;
    while (cut > 0 && (static_cast<unsigned char>(reason[cut]) & 0xC0) == 0x80) --cut;
    reason = reason.substr(0, cut) + "…";
  }
  text.put(img, reason, {pad, height - caption + 46}, 14, cv::Scalar(0, 0, 0));
  return img;
}

}  // namespace cmpflow::baxter
