// Draws docs/img/primitives_rollouts.png (OpenCV): a demonstration, its position-space and
// force-space reconstructions, and both systems kicked by 10 cm at s = 0.5 — the force-space
// DMP converging back to the goal, the position-space replay (on a velocity-controlled plant)
// carrying the offset to the end — plus each one's deviation from its own unkicked run.
//
//   build/bin/primitives_make_figure [out.png]   (default: $CMPFLOW_SOURCE_DIR/docs/img/...)
#include <cmath>
#include <cmpflow/types/weights.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "cmpflow/draw/text.hpp"
#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/policies.hpp"
#include "cmpflow/primitives/position.hpp"
#include "paths.hpp"

namespace {

using cmpflow::primitives::DmpStepper;

// A panel: data rectangle -> pixel rectangle, with axes, ticks and labels.
struct Panel {
  cv::Mat& img;
  cv::Rect px;
  double x0, x1, y0, y1;
  bool log_y = false;

  cv::Point map(double x, double y) const {
    const double fy =
        log_y ? (std::log10(std::max(y, y0)) - std::log10(y0)) / (std::log10(y1) - std::log10(y0))
              : (y - y0) / (y1 - y0);
    return {px.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * px.width)),
            px.y + px.height - static_cast<int>(std::lround(fy * px.height))};
  }
  void axes(const std::string& title, const std::string& xl, const std::string& yl,
            const std::vector<double>& xt, const std::vector<double>& yt) const {
    cv::rectangle(img, px, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
    cmpflow::common::TextPainter text;
    for (double x : xt) {
      const cv::Point p = map(x, y0);
      cv::line(img, p, p + cv::Point(0, 5), cv::Scalar(90, 90, 90));
      char b[32];
      std::snprintf(b, sizeof b, "%g", x);
      text.put(img, b, p + cv::Point(-12, 22), 14, cv::Scalar(60, 60, 60));
    }
    for (double y : yt) {
      const cv::Point p = map(x0, y);
      cv::line(img, p, p - cv::Point(5, 0), cv::Scalar(90, 90, 90));
      cv::line(img, p, map(x1, y), cv::Scalar(235, 235, 235));
      char b[32];
      std::snprintf(b, sizeof b, "%g", y);
      text.put(img, b, p + cv::Point(-52, 5), 14, cv::Scalar(60, 60, 60));
    }
    text.put(img, title, {px.x, px.y - 12}, 18, cv::Scalar(0, 0, 0));
    text.put(img, xl, {px.x + px.width / 2 - 40, px.y + px.height + 45}, 15, cv::Scalar(0, 0, 0));
    text.put(img, yl, {px.x - 70, px.y - 12 + 0}, 15, cv::Scalar(0, 0, 0));
  }
  void line(const std::vector<cv::Point2d>& pts, cv::Scalar colour, int thickness = 2,
            bool dashed = false) const {
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (dashed && (i / 3) % 2 == 1) continue;
      cv::line(img, map(pts[i - 1].x, pts[i - 1].y), map(pts[i].x, pts[i].y), colour, thickness,
               cv::LINE_AA);
    }
  }
  void marker(double x, double y, cv::Scalar colour, int r = 6) const {
    cv::circle(img, map(x, y), r, colour, -1, cv::LINE_AA);
  }
};

std::vector<cv::Point2d> xy(const Eigen::MatrixXd& p) {
  std::vector<cv::Point2d> out;
  for (Eigen::Index i = 0; i < p.rows(); ++i) out.emplace_back(p(i, 0), p(i, 1));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  namespace P = cmpflow::primitives;
  namespace C = cmpflow::common;
  const Eigen::VectorXd s = P::RbfBasis::uniform_phase(100);
  const Eigen::MatrixXd demo = P::testing::curved_path(s, 0.2, 0.1, 0.03);
  const P::RbfBasis basis(15, 1.5, 3);
  const Eigen::VectorXd x0 = demo.row(0).transpose(), g = demo.row(99).transpose();

  C::Weights wp, wf;
  wp.basis = wf.basis = {15, 1.5, 3};
  wp.w = P::PositionFit(basis, s).fit(demo);
  wf.space = C::Space::kForce;
  wf.w = P::ForceFit(basis, s).fit(demo);
  wf.stiffness = 64;
  wf.damping = 24;
  const Eigen::MatrixXd pos_rec = basis.evaluate(wp.w, s);
  const P::Dmp dmp(basis, wf.w);
  P::RolloutOptions o;
  o.duration = 0.99;
  o.dt = 0.01;
  const P::Rollout force_rec = dmp.rollout(x0, g, o);

  // Both policies on a velocity-controlled plant, kicked sideways by 10 cm at step 50 (s = 0.5).
  const Eigen::Vector3d kick(0.06, -0.08, 0.0);
  const double dt = 0.01, duration = 1.0;
  struct Run {
    Eigen::MatrixXd path;
    std::vector<cv::Point2d> dist;
  };
  auto execute = [&](const C::Policy& policy, bool kicked) {
    auto r = policy.start(x0, g, duration);
    Eigen::VectorXd x = x0, target(3), vel(3);
    std::vector<Eigen::Vector3d> pts = {x};
    Run out;
    out.dist.emplace_back(0.0, (x - g).norm());
    for (int i = 0; i < 250; ++i) {
      if (kicked && i == 50) {
        x += kick;
        pts.push_back(x);
      }
      const bool more = r->step(dt, &x, nullptr, nullptr, target, vel);
      x += dt * vel;
      if (!more && !policy.closed_loop()) vel.setZero();
      pts.push_back(x);
      out.dist.emplace_back((i + 1) * dt, (x - g).norm());
    }
    out.path.resize(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i)
      out.path.row(static_cast<Eigen::Index>(i)) = pts[i];
    return out;
  };
  const auto dmp_policy = P::make_policy(wf), replay_policy = P::make_policy(wp);
  const Run dmp_kicked = execute(*dmp_policy, true), dmp_calm = execute(*dmp_policy, false);
  const Run replay_kicked = execute(*replay_policy, true),
            replay_calm = execute(*replay_policy, false);
  // Deviation from the unkicked run at the same time (the kicked path has one extra point).
  auto deviation = [&](const Run& kicked, const Run& calm) {
    std::vector<cv::Point2d> d;
    for (Eigen::Index i = 0; i < calm.path.rows(); ++i) {
      const Eigen::Index k = i <= 50 ? i : i + 1;
      d.emplace_back(i * dt, (kicked.path.row(k) - calm.path.row(i)).norm());
      if (i == 50) d.emplace_back(i * dt, (kicked.path.row(51) - calm.path.row(i)).norm());
    }
    return d;
  };
  const auto dmp_dev = deviation(dmp_kicked, dmp_calm);
  const auto replay_dev = deviation(replay_kicked, replay_calm);

  const double pe = P::path_error(pos_rec, demo).max;
  const double fe = P::path_error(force_rec.position.topRows(100), demo).max;
  std::printf("position-space fit: max error %.3f mm; force-space rollout: max error %.3f mm\n",
              pe * 1e3, fe * 1e3);
  std::printf("kicked 10 cm at s = 0.5: DMP ends %.3f mm from g, replay ends %.1f mm from g\n",
              dmp_kicked.dist.back().y * 1e3, replay_kicked.dist.back().y * 1e3);

  cv::Mat img(560, 1300, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), blue(200, 90, 20), green(40, 160, 40), red(40, 40, 220),
      orange(0, 140, 255), grey(150, 150, 150);
  Panel top{img, cv::Rect(90, 60, 560, 420), 0.45, 1.55, 0.10, 0.95};
  top.axes("top view (x, y), m", "x (m)", "y (m)", {0.6, 0.8, 1.0, 1.2, 1.4}, {0.2, 0.4, 0.6, 0.8});
  top.line(xy(demo), black, 6);
  top.line(xy(force_rec.position), green, 2);
  top.line(xy(pos_rec), blue, 2, true);
  top.line(xy(replay_kicked.path), orange, 2);
  top.line(xy(dmp_kicked.path), red, 2);
  top.marker(x0(0), x0(1), grey);
  top.marker(g(0), g(1), black, 8);
  cmpflow::common::TextPainter text;
  const std::vector<std::pair<std::string, cv::Scalar>> legend = {
      {"demonstration", black},
      {"position space: Φᵀw (K = 15)", blue},
      {"force space: DMP rollout", green},
      {"DMP kicked 10 cm at s = 0.5", red},
      {"position replay kicked the same way", orange}};
  for (std::size_t i = 0; i < legend.size(); ++i) {
    const int y = 345 + 24 * static_cast<int>(i);
    cv::line(img, {330, y - 5}, {360, y - 5}, legend[i].second, 3, cv::LINE_AA);
    text.put(img, legend[i].first, {368, y}, 15, black);
  }

  Panel dist{img, cv::Rect(800, 60, 460, 420), 0.0, 2.5, 1e-4, 1.0, true};
  dist.axes("deviation from the unkicked run (m, log)", "time (s)", "",
            {0, 0.5, 1.0, 1.5, 2.0, 2.5}, {1e-4, 1e-3, 1e-2, 1e-1, 1.0});
  dist.line(replay_dev, orange, 2);
  dist.line(dmp_dev, red, 2);
  dist.line({{0.0, 1e-3}, {2.5, 1e-3}}, grey, 1, true);
  text.put(img, "1 mm", dist.map(2.05, 1.3e-3), 14, grey);
  text.put(img, "10 cm kick at s = 0.5", dist.map(0.55, 0.16), 14, black);
  text.put(img, "s = 1", dist.map(1.02, 2e-4), 14, grey);
  dist.line({{1.0, 1e-4}, {1.0, 1.0}}, grey, 1, true);

  std::filesystem::path out;
  if (argc > 1) {
    out = argv[1];
  } else {
    const char* src = std::getenv("CMPFLOW_SOURCE_DIR");
    out = std::filesystem::path(src ? src : ".") / "docs" / "img" / "primitives_rollouts.png";
  }
  std::filesystem::create_directories(out.parent_path());
  if (!cv::imwrite(out.string(), img)) {
    std::fprintf(stderr, "could not write %s\n", out.c_str());
    return 1;
  }
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
