// What a model scores on a split: the likelihoods of the weights (validation, the CLL of
// Table 1), the LN's goal pixels (validation, the localization error) and the yaw model's yaw
// errors.
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <initializer_list>
#include <numeric>

#include "cmpflow/learning/environment.hpp"
#include "training_internal.hpp"

namespace cmpflow::learning {
using namespace detail;

namespace detail {

torch::Tensor weights_tensor(const Eigen::MatrixXf& w) {
  // Eigen is column-major: its data is W × N row-major.
  return torch::from_blob(const_cast<float*>(w.data()), {w.cols(), w.rows()}, torch::kFloat32)
      .t()
      .contiguous();
}

torch::Tensor range_index(std::int64_t begin, std::int64_t end) {
  return torch::arange(begin, end, torch::kInt64);
}

// Per-demonstration log p(w | c, t) in w-space (cmp: importance sampling; nn: its Gaussian).
std::vector<double> log_likelihoods(Network& net, const ContextInputs& in, int samples,
                                    std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  net.module().eval();
  const Examples& data = in.data();
  const auto w_all = weights_tensor(data.weights);
  auto gen = at::detail::createCPUGenerator(seed);
  std::vector<double> out;
  out.reserve(data.size());
  for (std::int64_t b = 0; b < data.size(); b += kEvalBatch) {
    const auto idx = range_index(b, std::min(data.size(), b + kEvalBatch));
    const auto input = in.input(idx);
    const auto onehot = one_hot(data.tasks, idx, net.config.num_classes);
    torch::Tensor ll;
    if (net.cmp) {
      const auto w = normalize_weights(w_all.index_select(0, idx), net.cmp->w_mean, net.cmp->w_std,
                                       net.cmp->w_metric);
      const auto h = in.cmp_embedding(input, onehot);
      ll = cmp_log_likelihood(net.cmp, h, w, samples, gen) -
           weight_log_jacobian(net.cmp->w_std, net.cmp->w_metric);
    } else {
      const auto w = normalize_weights(w_all.index_select(0, idx), net.nn->w_mean, net.nn->w_std,
                                       net.nn->w_metric);
      const auto mean = in.nn_weights(input, onehot);
      ll = gaussian_log_density(w, mean, (2.0 * net.nn->log_sigma).expand_as(mean)) -
           weight_log_jacobian(net.nn->w_std, net.nn->w_metric);
    }
    const auto c = ll.to(torch::kFloat64).contiguous();
    out.insert(out.end(), c.data_ptr<double>(), c.data_ptr<double>() + c.numel());
  }
  net.module().train();
  return out;
}

// NN: σ per dimension = the RMS residual on the split (normalised space), stored in the network.
void fit_nn_sigma(Network& net, const ContextInputs& in) {
  torch::NoGradGuard no_grad;
  net.module().eval();
  const Examples& data = in.data();
  const auto w_all = normalize_weights(weights_tensor(data.weights), net.nn->w_mean, net.nn->w_std,
                                       net.nn->w_metric);
  auto sq = torch::zeros({net.config.weight_dim}, torch::kFloat64);
  for (std::int64_t b = 0; b < data.size(); b += kEvalBatch) {
    const auto idx = range_index(b, std::min(data.size(), b + kEvalBatch));
    const auto pred =
        in.nn_weights(in.input(idx), one_hot(data.tasks, idx, net.config.num_classes));
    sq += (pred - w_all.index_select(0, idx)).pow(2).sum(0).to(torch::kFloat64);
  }
  const auto var = (sq / static_cast<double>(data.size())).clamp_min(1e-10);
  net.nn->log_sigma.copy_((0.5 * var.log()).to(torch::kFloat32));
  net.module().train();
}

// LN: the pixel (source image) the goal is read from: the camera's projection of the
// demonstration's grasp point (not the box centre, which for a solid seen at an angle is up to a
// centimetre off the grasp point's ray; docs/learning.md, "Goal from the LN").
Eigen::Vector2d goal_pixel(const Examples& data, std::int64_t i) {
  return data.camera.project(data.goals.row(i).transpose());
}

// LN: goal_pixel of each demonstration in the network's [-1, 1] coordinates.
torch::Tensor goal_coordinates(const Examples& data) {
  auto c = torch::empty({data.size(), 2}, torch::kFloat32);
  auto a = c.accessor<float, 2>();
  for (std::int64_t i = 0; i < data.size(); ++i) {
    const Eigen::Vector2d px = goal_pixel(data, i);
    const double u = (px.x() + 0.5) * data.width / data.source_width - 0.5;
    const double v = (px.y() + 0.5) * data.height / data.source_height - 0.5;
    a[i][0] = static_cast<float>(data.width > 1 ? 2.0 * u / (data.width - 1) - 1.0 : 0.0);
    a[i][1] = static_cast<float>(data.height > 1 ? 2.0 * v / (data.height - 1) - 1.0 : 0.0);
  }
  return c;
}

}  // namespace detail

Eigen::Vector2d to_source_pixel(double x, double y, int width, int height, int source_width,
                                int source_height) {
  const double u = width > 1 ? 0.5 * (x + 1.0) * (width - 1) : 0.0;
  const double v = height > 1 ? 0.5 * (y + 1.0) * (height - 1) : 0.0;
  return {(u + 0.5) * source_width / width - 0.5, (v + 0.5) * source_height / height - 0.5};
}

namespace detail {

// LN: goal pixels (source pixels) of every demonstration.
Eigen::MatrixX2d ln_pixels(Network& net, const Examples& data) {
  torch::NoGradGuard no_grad;
  net.module().eval();
  Eigen::MatrixX2d px(data.size(), 2);
  for (std::int64_t b = 0; b < data.size(); b += kEvalBatch) {
    const auto idx = range_index(b, std::min(data.size(), b + kEvalBatch));
    const auto loc = net.ln->locate(
        net.ln->forward(image_batch(data, idx), one_hot(data.tasks, idx, net.config.num_classes)));
    const auto a = loc.accessor<float, 2>();
    for (std::int64_t i = 0; i < loc.size(0); ++i) {
      px.row(b + i) = to_source_pixel(a[i][0], a[i][1], data.width, data.height, data.source_width,
                                      data.source_height)
                          .transpose();
    }
  }
  net.module().train();
  return px;
}

Eigen::MatrixX2d yaw_predictions(Network& net, const Examples& data) {
  torch::NoGradGuard no_grad;
  net.module().eval();
  Eigen::MatrixX2d out(data.size(), 2);
  for (std::int64_t b = 0; b < data.size(); b += kEvalBatch) {
    const auto idx = range_index(b, std::min(data.size(), b + kEvalBatch));
    const auto y =
        net.yaw->forward(image_batch(data, idx), one_hot(data.tasks, idx, net.config.num_classes));
    const auto a = y.accessor<float, 2>();
    for (std::int64_t i = 0; i < y.size(0); ++i) out.row(b + i) << a[i][0], a[i][1];
  }
  net.module().train();
  return out;
}

std::vector<double> yaw_errors(Network& net, const Examples& data) {
  const Eigen::MatrixX2d pred = yaw_predictions(net, data);
  std::vector<double> errors(data.size());
  for (std::int64_t i = 0; i < data.size(); ++i) {
    const int k = data.yaw_order.at(i);
    // The label is (cos kθ, sin kθ): θ = its angle / k (any θ of the class θ + 360°/k).
    const double yaw = k > 0 ? std::atan2(data.yaw_labels(i, 1), data.yaw_labels(i, 0)) / k : 0.0;
    errors[i] = yaw_error_deg(pred(i, 0), pred(i, 1), yaw, k);
  }
  return errors;
}

double mean_pixel_error(const Eigen::MatrixX2d& px, const Examples& data) {
  double sum = 0;
  for (std::int64_t i = 0; i < data.size(); ++i)
    sum += (px.row(i).transpose() - goal_pixel(data, i)).norm();
  return sum / static_cast<double>(std::max<std::int64_t>(1, data.size()));
}

}  // namespace detail

namespace {
std::pair<double, double> mean_se(const std::vector<double>& v) {
  const double n = static_cast<double>(v.size());
  if (v.empty()) return {0, 0};
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, v.size() > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0};
}

// The checkpoint of `model`, which must hold a model of one of `kinds`.
Network load_for(const common::Model& model, std::initializer_list<Kind> kinds,
                 std::map<std::string, std::string>* config) {
  Network n = load_checkpoint(model.path, config);  // its kind is one of the three
  if (std::find(kinds.begin(), kinds.end(), kind_of(n.config.kind)) == kinds.end()) {
    std::string expected;
    for (const Kind k : kinds) expected += (expected.empty() ? "" : " or ") + std::string(name(k));
    throw Error("checkpoint " + model.path.string() + " is a '" + n.config.kind +
                "' model; expected " + expected);
  }
  return n;
}
}  // namespace

CllResult evaluate_cll(const common::Model& model, const Examples& data, int samples,
                       std::uint64_t seed, int threads) {
  set_compute_threads(threads);
  Network n = load_for(model, {Kind::kCmp, Kind::kNn}, nullptr);
  if (data.weights.cols() != n.config.weight_dim || data.weights.rows() != data.size()) {
    throw Error("the data have " + std::to_string(data.weights.cols()) +
                "-dimensional weights; the model " + model.path.string() + " was trained on " +
                std::to_string(n.config.weight_dim));
  }
  if (data.width != n.config.width || data.height != n.config.height) {
    throw Error("the data's images are " + std::to_string(data.width) + "x" +
                std::to_string(data.height) + "; the model takes " +
                std::to_string(n.config.width) + "x" + std::to_string(n.config.height));
  }
  CllResult r;
  r.per_demo = log_likelihoods(n, ContextInputs(n, data, false), std::max(1, samples), seed);
  r.dims = n.config.weight_dim;
  std::tie(r.mean, r.stderr_) = mean_se(r.per_demo);
  r.mean_per_dim = r.mean / r.dims;
  r.stderr_per_dim = r.stderr_ / r.dims;
  return r;
}

LocalizationResult evaluate_localization(const common::Model& model, const Examples& data) {
  std::map<std::string, std::string> config;
  Network n = load_for(model, {Kind::kLn}, &config);
  const auto heights = parse_heights(config, model.path.string(), n.config.num_classes);
  const auto px = ln_pixels(n, data);
  LocalizationResult r;
  for (std::int64_t i = 0; i < data.size(); ++i) {
    r.error_px.push_back((px.row(i).transpose() - goal_pixel(data, i)).norm());
    const Eigen::Vector3d g = data.camera.unproject(px.row(i).transpose(), heights[data.tasks[i]]);
    r.error_m.push_back((g - data.goals.row(i).transpose()).norm());
  }
  summarise_localization(r);
  return r;
}

YawResult evaluate_yaw(const common::Model& model, const Examples& data) {
  Network n = load_for(model, {Kind::kYaw}, nullptr);
  if (data.width != n.config.width || data.height != n.config.height ||
      data.num_classes != n.config.num_classes) {
    throw Error("the yaw examples are " + std::to_string(data.width) + " px top views of " +
                std::to_string(data.num_classes) + " classes; the model " + model.path.string() +
                " reads " + std::to_string(n.config.width) + " px views of " +
                std::to_string(n.config.num_classes) + " classes");
  }
  if (data.yaw_order.size() != static_cast<std::size_t>(data.size())) {
    throw Error("the examples have no yaw labels (make them with make_yaw_examples)");
  }
  YawResult r;
  r.error_deg = yaw_errors(n, data);
  r.order = data.yaw_order;
  r.tasks = data.tasks;
  return r;
}

void summarise_localization(LocalizationResult& r) {
  std::vector<double> cm(r.error_m.size());
  std::transform(r.error_m.begin(), r.error_m.end(), cm.begin(), [](double m) { return 100 * m; });
  std::tie(r.mean_cm, r.stderr_cm) = mean_se(cm);
  r.mean_px = mean_se(r.error_px).first;
  r.median_cm = r.p90_cm = r.over_2cm = 0;
  if (cm.empty()) return;
  std::sort(cm.begin(), cm.end());
  r.median_cm = cm[cm.size() / 2];
  r.p90_cm = cm[std::min(cm.size() - 1, cm.size() * 9 / 10)];
  r.over_2cm = double(cm.end() - std::upper_bound(cm.begin(), cm.end(), 2.0)) / cm.size();
}

}  // namespace cmpflow::learning
