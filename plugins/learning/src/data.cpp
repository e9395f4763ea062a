// Torch-free parts of the learning plugin: datasets in the networks' format, the config map,
// and the training curves (CSV and a PNG drawn with OpenCV).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cmpflow/learning/learning.hpp"
#include "perception_internal.hpp"

namespace cmpflow::learning {
namespace fs = std::filesystem;

Examples make_examples(const common::DatasetSplit& split, const common::Camera& camera,
                       int num_classes, int width, const std::string& space) {
  Examples e;
  e.source_width = split.width;
  e.source_height = split.height;
  e.width = width;
  e.height = std::max(1, static_cast<int>(std::lround(double(width) * split.height / split.width)));
  e.num_classes = num_classes;
  e.camera = camera;
  const auto n = split.size();
  const std::size_t px = static_cast<std::size_t>(e.width) * e.height;
  e.images.resize(n * px * 3);
  e.masks.resize(n * px);
  e.tasks.assign(split.tasks.data(), split.tasks.data() + n);
  for (std::int64_t i = 0; i < n; ++i) {
    cv::Mat small(e.height, e.width, CV_8UC3, e.images.data() + i * px * 3);
    cv::resize(split.image(i), small, small.size(), 0, 0, cv::INTER_AREA);
    cv::Mat box = common::box_mask(split.bboxes.row(i).transpose(), split.height, split.width);
    box.convertTo(box, CV_8UC1, 255.0);
    cv::Mat mask_small(e.height, e.width, CV_8UC1, e.masks.data() + i * px);
    cv::resize(box, mask_small, mask_small.size(), 0, 0, cv::INTER_AREA);
  }
  for (int t : e.tasks) {
    if (t < 0 || t >= num_classes) {
      throw Error("split '" + split.name + "' has task class " + std::to_string(t) +
                  " outside its " + std::to_string(num_classes) + " classes");
    }
  }
  e.goals = split.goals;
  e.boxes = split.bboxes;
  if (space == "perception") {
    add_perception_labels(split, e);
  } else if (!space.empty()) {
    const common::WeightsTable* w = nullptr;
    if (space == "position") w = &split.weights_position;
    if (space == "force") w = &split.weights_force;
    if (w == nullptr) {
      throw Error("unknown weight space '" + space + "'; expected position or force");
    }
    if (w->empty() || w->values.rows() != n) {
      throw Error("split '" + split.name + "' has no " + space +
                  "-space weights; build the dataset with scene.BuildDataset's weights_" + space +
                  " input wired (primitives.FitWeights)");
    }
    e.weights = w->values.cast<float>();
    e.basis["space"] = space;
    for (const auto& [k, v] : w->attributes) {
      std::ostringstream s;
      s.precision(17);
      s << v;
      e.basis["basis_" + k] = s.str();
    }
  }
  return e;
}

Examples load_examples(const common::Dataset& dataset, const std::string& split, int width,
                       const std::string& space) {
  const common::DatasetSplit s = common::read_split(dataset.path, split);
  const common::Camera camera = s.scenes.empty() ? common::Camera{} : s.scenes.front().camera;
  return make_examples(s, camera, dataset.num_classes, width, space);
}

// --- NetConfig ----------------------------------------------------------------------------------
std::map<std::string, std::string> NetConfig::to_map() const {
  return {{"kind", kind},
          {"width", std::to_string(width)},
          {"height", std::to_string(height)},
          {"channels", std::to_string(channels)},
          {"spatial_softmax", spatial_softmax ? "true" : "false"},
          {"task_fusion", task_fusion},
          {"hidden", std::to_string(hidden)},
          {"latent", std::to_string(latent)},
          {"learned_prior", learned_prior ? "true" : "false"},
          {"num_classes", std::to_string(num_classes)},
          {"weight_dim", std::to_string(weight_dim)}};
}

Eigen::MatrixXd trajectory_metric(const std::map<std::string, std::string>& basis, int weight_dim) {
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(weight_dim, weight_dim);
  const auto kernels_it = basis.find("basis_kernels"), width_it = basis.find("basis_width"),
             dims_it = basis.find("basis_dims");
  if (kernels_it == basis.end() || width_it == basis.end() || dims_it == basis.end()) {
    return identity;
  }
  const int kernels = std::stoi(kernels_it->second), dims = std::stoi(dims_it->second);
  const double width = std::stod(width_it->second);
  if (kernels < 2 || dims < 1 || kernels * dims != weight_dim || !(width > 0)) {
    throw Error("the weights' basis (" + std::to_string(kernels) + " kernels x " +
                std::to_string(dims) + " dims) does not match their " + std::to_string(weight_dim) +
                " entries");
  }
  const auto space = basis.find("space");
  const bool gated = space != basis.end() && space->second == "force";
  // Normalised Gaussian RBFs (common/weights.hpp, BasisSpec): centres k / (K - 1), standard
  // deviation width / (K - 1); the force space's gate 1 - s weighs the forcing term.
  const int samples = 400;
  const double sigma = width / (kernels - 1);
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(kernels, kernels);
  Eigen::VectorXd phi(kernels);
  for (int m = 0; m < samples; ++m) {
    const double s = (m + 0.5) / samples;
    double top = -1e300;
    for (int k = 0; k < kernels; ++k) {
      const double d = s - double(k) / (kernels - 1);
      phi(k) = -d * d / (2.0 * sigma * sigma);
      top = std::max(top, phi(k));
    }
    phi = (phi.array() - top).exp();
    phi /= phi.sum();
    if (gated) phi *= 1.0 - s;
    gram += phi * phi.transpose() / samples;
  }
  gram.diagonal().array() += 1e-9 * gram.diagonal().mean();
  const Eigen::MatrixXd r = gram.llt().matrixU();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(weight_dim, weight_dim);
  for (int d = 0; d < dims; ++d) out.block(d * kernels, d * kernels, kernels, kernels) = r;
  return out;
}

NetConfig NetConfig::from_map(const std::map<std::string, std::string>& m) {
  auto get = [&m](const std::string& key) -> const std::string& {
    const auto it = m.find(key);
    if (it == m.end()) throw Error("network config has no entry '" + key + "'");
    return it->second;
  };
  auto integer = [&](const std::string& key, int lo) {
    const std::string& s = get(key);
    int v = 0;
    try {
      std::size_t used = 0;
      v = std::stoi(s, &used);
      if (used != s.size()) throw std::invalid_argument(s);
    } catch (const std::exception&) {
      throw Error("network config entry " + key + "='" + s + "' is not an integer");
    }
    if (v < lo)
      throw Error("network config entry " + key + "=" + s + " is below " + std::to_string(lo));
    return v;
  };
  auto boolean = [&](const std::string& key) {
    const std::string& s = get(key);
    if (s != "true" && s != "false") {
      throw Error("network config entry " + key + "='" + s + "' is not true or false");
    }
    return s == "true";
  };
  NetConfig c;
  c.kind = get("kind");
  c.width = integer("width", 8);
  c.height = integer("height", 8);
  c.channels = integer("channels", 1);
  c.spatial_softmax = boolean("spatial_softmax");
  // Checkpoints written before the option have late fusion.
  c.task_fusion = m.count("task_fusion") ? m.at("task_fusion") : "late";
  if (c.task_fusion != "late" && c.task_fusion != "early") {
    throw Error("network config entry task_fusion='" + c.task_fusion +
                "' is not one of: late, early");
  }
  c.hidden = integer("hidden", 1);
  c.latent = integer("latent", 1);
  c.learned_prior = boolean("learned_prior");
  c.num_classes = integer("num_classes", 1);
  c.weight_dim = integer("weight_dim", 0);
  return c;
}

// --- curves -------------------------------------------------------------------------------------
void write_curves(const std::vector<EpochRecord>& curve, const std::string& kind,
                  const fs::path& csv, const fs::path& png) {
  fs::create_directories(csv.parent_path());
  {
    std::ostringstream out;
    const char* score = kind == "ln"           ? "val_error_px"
                        : kind == "perception" ? "val_loss"
                        : kind == "yaw"        ? "val_yaw_error_deg"
                                               : "val_cll_per_dim";
    out << "epoch,train_loss,train_kl," << score << ",seconds\n";
    out.precision(9);
    for (const auto& r : curve) {
      out << r.epoch << "," << r.train_loss << "," << r.train_kl << "," << r.val_score << ","
          << r.seconds << "\n";
    }
    write_file_atomic(csv, out.str());
  }
  // Two panels: training loss (left) and the validation score (right), against the epoch.
  const int pw = 420, ph = 300, margin = 48;
  cv::Mat img(ph, 2 * pw, CV_8UC3, cv::Scalar(255, 255, 255));
  auto panel = [&](int x0, const std::string& title, auto value, cv::Scalar colour) {
    double lo = 1e300, hi = -1e300;
    for (const auto& r : curve) {
      const double v = value(r);
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    if (!(hi >= lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12) hi = lo + 1;
    const int left = x0 + margin, right = x0 + pw - 12, top = 28, bottom = ph - margin + 8;
    cv::rectangle(img, {left, top}, {right, bottom}, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, title, {left, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", hi);
    cv::putText(img, buf, {x0 + 2, top + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1);
    std::snprintf(buf, sizeof buf, "%.3g", lo);
    cv::putText(img, buf, {x0 + 2, bottom}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1);
    const int n = static_cast<int>(curve.size());
    std::snprintf(buf, sizeof buf, "epoch (%d)", n);
    cv::putText(img, buf, {(left + right) / 2 - 30, ph - 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                {0, 0, 0}, 1);
    std::vector<cv::Point> pts;
    for (int i = 0; i < n; ++i) {
      const double v = value(curve[i]);
      if (!std::isfinite(v)) continue;
      const double fx = n > 1 ? double(i) / (n - 1) : 0.5;
      pts.emplace_back(left + static_cast<int>(fx * (right - left)),
                       bottom - static_cast<int>((v - lo) / (hi - lo) * (bottom - top)));
    }
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    for (const auto& p : pts) cv::circle(img, p, 2, colour, -1);
  };
  panel(
      0, kind + ": training loss per dim", [](const EpochRecord& r) { return r.train_loss; },
      cv::Scalar(200, 80, 30));
  panel(
      pw,
      kind == "ln"           ? "validation goal error (px)"
      : kind == "perception" ? "validation loss"
      : kind == "yaw"        ? "validation yaw error median (deg)"
                             : "validation CLL per dim (w-space)",
      [](const EpochRecord& r) { return r.val_score; }, cv::Scalar(30, 140, 30));
  write_atomic(png, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), img)) throw Error("cv::imwrite failed");
  });
}

}  // namespace cmpflow::learning
