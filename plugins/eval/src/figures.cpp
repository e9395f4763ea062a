// Figure nodes, drawn with OpenCV: grouped bars of a table (Table 2's outcome bars), and
// trajectories drawn over scene images (the paper's figure 4).
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/draw/text.hpp"
#include "cmpflow/types/goal.hpp"
#include "cmpflow/types/image.hpp"
#include "cmpflow/types/outcome.hpp"
#include "cmpflow/types/trajectory.hpp"
#include "eval.hpp"

namespace cmpflow::eval {

using common::Table;

namespace {

const std::vector<cv::Scalar>& palette() {  // BGR
  static const std::vector<cv::Scalar> p = {{180, 119, 31}, {14, 127, 255},  {44, 160, 44},
                                            {40, 39, 214},  {189, 103, 148}, {75, 86, 140}};
  return p;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const auto comma = s.find(',', start);
    std::string item = s.substr(start, comma == std::string::npos ? s.npos : comma - start);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void write_png(const std::filesystem::path& path, const cv::Mat& bgr) {
  write_atomic(path, [&](const std::filesystem::path& tmp) {
    if (!cv::imwrite(tmp.string(), bgr)) throw Error("cannot write " + path.string());
  });
}

// A cell's standard error, 0 when it has none (or one that is not a finite positive number).
double se(const common::Cell& c) {
  return c.stderr_ && std::isfinite(*c.stderr_) && *c.stderr_ > 0 ? *c.stderr_ : 0.0;
}

const cv::Scalar kWhisker(40, 40, 40);  // BGR of the error bars

struct BarChartOptions {
  std::string columns;
  std::string file = "bars.png";
  double max = 0.0;
};

class BarChart : public Node {
 public:
  static Contract contract() {
    return Contract("eval.BarChart",
                    "Draws grouped bars of a table's numeric columns, one group per row, each "
                    "with its standard error as an error bar (± 1 SE) where the cell has one")
        .input("table", "Table", Port::kValue, "rows: groups; columns: bars")
        .output("png", "String", Port::kValue, "path of the PNG")
        .param("columns", &BarChartOptions::columns,
               "comma-separated columns to draw (empty: every numeric column)")
        .param("file", &BarChartOptions::file, "file name in the node's artifacts")
        .output_file()
        .param("max", &BarChartOptions::max, 0.0, 1e9, "top of the axis (0: the largest value)")
        .version(2);  // 2: each bar's standard error as an error bar; text in any script
  }
  void process(Context& ctx) override {
    const auto opt = ctx.options<BarChartOptions>();
    const auto& t = ctx.in<Table>("table");
    std::vector<std::size_t> cols;
    const auto names = split_list(opt.columns);
    if (names.empty()) {
      for (std::size_t i = 1; i < t.columns().size(); ++i)
        if (!t.rows().empty() && t.rows()[0][i].is_number()) cols.push_back(i);
    } else {
      for (const auto& n : names) cols.push_back(t.column(n));
    }
    if (cols.empty() || t.rows().empty())
      throw Error("table '" + t.title() + "' has nothing to draw");
    double top = opt.max;
    if (top <= 0) {
      for (const auto& r : t.rows())
        for (auto c : cols) top = std::max(top, r[c].is_number() ? r[c].number() + se(r[c]) : 0.0);
      top = top > 0 ? top * 1.1 : 1.0;
    }
    const int group_w = 60 + 40 * static_cast<int>(cols.size());
    const int W = 90 + group_w * static_cast<int>(t.rows().size()) + 30, H = 440, y0 = 340, x0 = 70;
    cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
    common::TextPainter text;
    text.put(img, t.title(), {x0, 30}, 22, {0, 0, 0});
    for (int k = 0; k <= 4; ++k) {  // axis ticks
      const int y = y0 - (y0 - 60) * k / 4;
      cv::line(img, {x0 - 5, y}, {W - 20, y}, {225, 225, 225}, 1);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.3g", top * k / 4);
      text.put(img, buf, {5, y + 5}, 14, {60, 60, 60});
    }
    for (std::size_t g = 0; g < t.rows().size(); ++g) {
      const auto& r = t.rows()[g];
      const int gx = x0 + 20 + static_cast<int>(g) * group_w;
      for (std::size_t b = 0; b < cols.size(); ++b) {
        const auto& cell = r[cols[b]];
        if (!cell.is_number()) continue;
        // The value's height above the axis, clamped to the plot.
        auto y_of = [&](double v) {
          return y0 - static_cast<int>(std::lround((y0 - 60) * std::clamp(v, 0.0, top) / top));
        };
        const int x = gx + static_cast<int>(b) * 40;
        const int y = y_of(cell.number());
        cv::rectangle(img, {x, y}, {x + 32, y0}, palette()[b % palette().size()], cv::FILLED);
        int label_y = y;
        if (const double e = se(cell); e > 0) {  // the error bar: value ± one standard error
          const int hi = y_of(cell.number() + e), lo = y_of(cell.number() - e), cx = x + 16;
          cv::line(img, {cx, hi}, {cx, lo}, kWhisker, 2);
          cv::line(img, {cx - 6, hi}, {cx + 6, hi}, kWhisker, 2);
          cv::line(img, {cx - 6, lo}, {cx + 6, lo}, kWhisker, 2);
          label_y = std::min(label_y, hi);
        }
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.1f", cell.number());
        text.put(img, buf, {x, label_y - 6}, 12, {0, 0, 0});
      }
      text.put(img, r[0].str(), {gx, y0 + 22}, 14, {0, 0, 0});
    }
    // Legend: each entry as wide as its text, wrapping to a second line when the image is full.
    int lx = x0, ly = H - 28;
    for (std::size_t b = 0; b < cols.size(); ++b) {
      const std::string& name = t.columns()[cols[b]];
      const int tw = text.size(name, 14).width;
      if (lx > x0 && lx + 20 + tw > W - 10) {
        lx = x0;
        ly += 20;
      }
      cv::rectangle(img, {lx, ly - 12}, {lx + 14, ly + 2}, palette()[b % palette().size()],
                    cv::FILLED);
      text.put(img, name, {lx + 20, ly}, 14, {0, 0, 0});
      lx += 20 + tw + 24;
    }
    const auto path = ctx.artifacts_dir() / opt.file;
    write_png(path, img);
    ctx.out<std::string>("png", path.string());
  }
};

struct TrajectoryFigureOptions {
  std::string labels = "a,b,c";
  int max_images = 8;
  int columns = 4;
  int scale = 3;
  std::string file = "trajectories.png";
};

// The paper's figure 4: each model's trajectories drawn over held-out scene images.
class TrajectoryFigure : public Node {
 public:
  static Contract contract() {
    return Contract("eval.TrajectoryFigure",
                    "Draws trajectories of up to three models over scene images, in a grid")
        .input("image", "Image", Port::kStream, "the scene each trajectory was made for")
        .input("a", "Trajectory", Port::kStream, "first model's trajectory")
        .optional_input("b", "Trajectory", Port::kStream, "second model's trajectory")
        .optional_input("c", "Trajectory", Port::kStream, "third model's trajectory")
        .optional_input("goal", "Goal", Port::kStream, "a goal to mark (e.g. the localization's)")
        .output("png", "String", Port::kValue, "path of the PNG")
        .param("labels", &TrajectoryFigureOptions::labels,
               "comma-separated legend names of a, b, c")
        .param("max_images", &TrajectoryFigureOptions::max_images, 1, 64, "how many scenes to draw")
        .param("columns", &TrajectoryFigureOptions::columns, 1, 16, "scenes per row")
        .param("scale", &TrajectoryFigureOptions::scale, 1, 8, "pixel magnification")
        .param("file", &TrajectoryFigureOptions::file, "file name in the node's artifacts")
        .output_file()
        .version(2);  // 2: the legend's text in any script (cmpflow_draw), not ASCII only
  }
  void open(Context& ctx) override { opt_ = ctx.options<TrajectoryFigureOptions>(); }
  void process(Context& ctx) override {
    if (static_cast<std::int64_t>(tiles_.size()) >= opt_.max_images) return;
    const auto& im = ctx.in<common::Image>("image");
    const int s = opt_.scale;
    cv::Mat bgr;
    cv::cvtColor(im.rgb, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, bgr, {}, s, s, cv::INTER_NEAREST);
    auto to_px = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d uv = im.camera.project(p);
      return cv::Point(static_cast<int>(std::lround(s * (uv.x() + 0.5))),
                       static_cast<int>(std::lround(s * (uv.y() + 0.5))));
    };
    int k = 0;
    for (const char* port : {"a", "b", "c"}) {
      const cv::Scalar color = palette()[static_cast<std::size_t>(k++)];
      if (!ctx.has_input(port)) continue;
      const auto& tr = ctx.in<common::Trajectory>(port);
      if (tr.dims() != 3) throw Error(std::string("input '") + port + "' is not a 3-D trajectory");
      std::vector<cv::Point> pts;
      for (Eigen::Index i = 0; i < tr.samples(); ++i)
        pts.push_back(to_px(tr.positions.row(i).transpose()));
      cv::polylines(bgr, pts, false, color, 2, cv::LINE_AA);
      if (!pts.empty()) cv::circle(bgr, pts.back(), 4, color, cv::FILLED);
    }
    if (ctx.has_input("goal")) {
      const auto& g = ctx.in<common::Goal>("goal");
      if (g.position.size() == 3)
        cv::drawMarker(bgr, to_px(g.position), {255, 255, 255}, cv::MARKER_CROSS, 14, 2);
    }
    tiles_.push_back(bgr);
  }
  void close(Context& ctx) override {
    if (tiles_.empty()) throw Error("no images to draw");
    const int cols = static_cast<int>(
        std::min<std::size_t>(static_cast<std::size_t>(opt_.columns), tiles_.size()));
    const int rows = static_cast<int>((tiles_.size() + cols - 1) / cols);
    const int tw = tiles_[0].cols, th = tiles_[0].rows, pad = 6, legend = 30;
    cv::Mat sheet(legend + rows * (th + pad), cols * (tw + pad), CV_8UC3,
                  cv::Scalar(255, 255, 255));
    for (std::size_t i = 0; i < tiles_.size(); ++i) {
      const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
      cv::Mat t = tiles_[i];
      if (t.size() != tiles_[0].size()) cv::resize(t, t, tiles_[0].size());
      t.copyTo(sheet(cv::Rect(c * (tw + pad), legend + r * (th + pad), tw, th)));
    }
    const auto labels = split_list(opt_.labels);
    common::TextPainter text;
    int x = 8;
    for (std::size_t i = 0; i < 3 && i < labels.size(); ++i) {
      if (!ctx.has_input(std::string(1, static_cast<char>('a' + i)))) continue;
      cv::line(sheet, {x, 15}, {x + 24, 15}, palette()[i], 3);
      text.put(sheet, labels[i], {x + 30, 20}, 15, {0, 0, 0});
      x += 40 + text.size(labels[i], 15).width;
    }
    const auto path = ctx.artifacts_dir() / opt_.file;
    write_png(path, sheet);
    ctx.out<std::string>("png", path.string());
  }

 private:
  TrajectoryFigureOptions opt_;
  std::vector<cv::Mat> tiles_;
};

struct VerdictGalleryOptions {
  std::string file = "verdicts.png";
  int height = 360;
};

}  // namespace

// One picture of each verdict: of a stream of episodes and their pictures (the execute nodes'
// `picture` port, drawn with render: true), the first episode of each verdict, side by side
// under its verdict and tick.
class VerdictGallery : public Node {
 public:
  static Contract contract() {
    return Contract("eval.VerdictGallery",
                    "One picture of each verdict: the first episode of each, side by side")
        .input("outcome", "Outcome", Port::kStream, "executed episodes")
        .input("picture", "String", Port::kStream,
               "their pictures (an execute node's picture port; empty: not drawn)")
        .output("png", "String", Port::kValue, "path of the PNG")
        .param("file", &VerdictGalleryOptions::file, "file name in the node's artifacts")
        .output_file()
        .param("height", &VerdictGalleryOptions::height, 64, 4096, "height of each panel (px)")
        .version(2);  // 2: the captions drawn by cmpflow_draw
  }
  void open(Context& ctx) override { opt_ = ctx.options<VerdictGalleryOptions>(); }
  void process(Context& ctx) override {
    const auto& o = ctx.in<common::Outcome>("outcome");
    const auto& file = ctx.in<std::string>("picture");
    ++episodes_;
    if (file.empty()) return;
    ++drawn_;
    const int v = static_cast<int>(o.verdict);
    if (!panels_[v].empty()) return;
    cv::Mat img = cv::imread(file, cv::IMREAD_COLOR);
    if (img.empty()) {
      throw Error("cannot read the picture " + file + " of episode " + std::to_string(o.episode));
    }
    const int h = opt_.height;
    cv::resize(img, panels_[v], {std::max(1, img.cols * h / img.rows), h}, 0, 0, cv::INTER_AREA);
    captions_[v] =
        std::string(common::to_string(o.verdict)) + " (episode " + std::to_string(o.episode) + ")";
  }
  void close(Context& ctx) override {
    if (drawn_ == 0) {
      throw Error("none of the " + std::to_string(episodes_) +
                  " episodes came with a picture; set render: true on the execute node");
    }
    const int h = opt_.height;
    int w = 0;
    for (const auto& p : panels_) w += p.cols;
    cv::Mat img(h + 36, w, CV_8UC3, cv::Scalar(255, 255, 255));
    common::TextPainter text;
    int x = 0;
    for (std::size_t v = 0; v < panels_.size(); ++v) {
      if (panels_[v].empty()) continue;
      panels_[v].copyTo(img(cv::Rect(x, 36, panels_[v].cols, h)));
      text.put(img, captions_[v], {x + 10, 24}, 18, {0, 0, 0});
      x += panels_[v].cols;
    }
    const auto path = ctx.artifacts_dir() / opt_.file;
    write_png(path, img);
    ctx.out<std::string>("png", path.string());
  }

 private:
  VerdictGalleryOptions opt_;
  std::array<cv::Mat, 3> panels_;  // by Verdict: success, unfeasible, wrong
  std::array<std::string, 3> captions_;
  long episodes_ = 0, drawn_ = 0;
};

void register_figures(Registrar& r) {
  r.add_node<BarChart>();
  r.add_node<TrajectoryFigure>();
  r.add_node<VerdictGallery>();
}

}  // namespace cmpflow::eval
