// eval.TrainingCurves: a model's training curves (the curves.csv its training wrote beside the
// checkpoint) drawn as two plots with labelled axes and numbered ticks: the training loss and
// the validation score against the epoch.
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/types/model.hpp"
#include "eval.hpp"
#include "plot.hpp"

namespace cmpflow::eval {
namespace {

namespace fs = std::filesystem;

// The columns of a curves.csv: epoch, then one series per other column.
struct Curves {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name, const fs::path& file) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return i;
    throw Error(file.string() + ": no column '" + name + "'");
  }
};

Curves read_curves(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read the training curves " + file.string());
  Curves c;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (c.columns.empty()) {
      c.columns = cells;
      if (c.columns.size() < 4 || c.columns[0] != "epoch" || c.columns[1] != "train_loss") {
        throw Error(file.string() + ":1: expected the header 'epoch,train_loss,train_kl,<score>" +
                    ",...' of a training's curves.csv, found '" + line + "'");
      }
      continue;
    }
    if (cells.size() != c.columns.size()) {
      throw Error(file.string() + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
                  " cells, the header has " + std::to_string(c.columns.size()));
    }
    std::vector<double> row;
    for (const auto& cell : cells) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0') {
        throw Error(file.string() + ":" + std::to_string(n) + ": '" + cell + "' is not a number");
      }
      row.push_back(v);
    }
    c.rows.push_back(std::move(row));
  }
  if (c.rows.empty()) throw Error(file.string() + " has no epochs");
  return c;
}

// The score column's axis label.
std::string score_label(const std::string& column) {
  if (column == "val_cll_per_dim") return "validation CLL per dim (w-space)";
  if (column == "val_error_px") return "validation goal error (px)";
  return column;
}

class TrainingCurves : public Node {
 public:
  static Contract contract() {
    return Contract("eval.TrainingCurves",
                    "Draws a model's training curves (training loss, validation score) against "
                    "the epoch, with labelled axes and numbered ticks")
        .input("model", "Model", Port::kValue,
               "a model of learning.TrainCMP, TrainNN or TrainLN (its curves.csv beside it)")
        .output("png", "String", Port::kValue, "path of curves.png")
        .version(1);
  }
  void process(Context& ctx) override {
    const auto& m = ctx.in<common::Model>("model");
    const fs::path csv = m.path.parent_path() / "curves.csv";
    if (!fs::exists(csv)) {
      throw Error("the model " + m.path.string() +
                  " has no curves.csv beside it (written by learning.TrainCMP, TrainNN, TrainLN; "
                  "a model cached by an older build has none: rerun its training node with "
                  "--rerun <id>)");
    }
    const Curves c = read_curves(csv);
    const std::size_t epoch = 0, loss = c.column("train_loss", csv), score = 3;
    cv::Mat img(kPlotHeight, 2 * kPlotWidth, CV_8UC3, cv::Scalar(255, 255, 255));
    auto series = [&](std::size_t col) {
      std::vector<cv::Point2d> pts;
      for (const auto& r : c.rows) pts.emplace_back(r[epoch], r[col]);
      return pts;
    };
    draw_plot(img, {0, 0}, m.kind + ": training loss", "epoch", "training loss per dim",
              series(loss), cv::Scalar(200, 80, 30));
    draw_plot(img, {kPlotWidth, 0}, m.kind + ": validation", "epoch", score_label(c.columns[score]),
              series(score), cv::Scalar(30, 140, 30));
    const fs::path path = ctx.artifacts_dir() / "curves.png";
    write_atomic(path, [&](const fs::path& tmp) {
      if (!cv::imwrite(tmp.string(), img)) throw Error("cannot write " + path.string());
    });
    ctx.out<std::string>("png", path.string());
  }
};

}  // namespace

void register_curves(Registrar& r) { r.add_node<TrainingCurves>(); }

}  // namespace cmpflow::eval
