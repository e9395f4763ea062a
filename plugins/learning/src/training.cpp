// Training loops (CMP, NN, LN), validation, and the CLL / localization evaluations.
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cmpflow/error.hpp>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>

#include "cmpflow/learning/networks.hpp"

namespace cmpflow::learning {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// Parameter initialisation draws from torch's global generator: seed it and build the network
// under one lock, so two trainings running in parallel nodes still start from their own seeds.
std::mutex& init_mutex() {
  static std::mutex m;
  return m;
}

torch::Tensor weights_tensor(const Eigen::MatrixXf& w) {
  // Eigen is column-major: its data is W × N row-major.
  return torch::from_blob(const_cast<float*>(w.data()), {w.cols(), w.rows()}, torch::kFloat32)
      .t()
      .contiguous();
}

torch::Tensor range_index(std::int64_t begin, std::int64_t end) {
  return torch::arange(begin, end, torch::kInt64);
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << v;
  return s.str();
}

std::string duration(double seconds) {
  const auto s = static_cast<long>(std::lround(std::max(0.0, seconds)));
  if (s >= 3600) return std::to_string(s / 3600) + "h" + std::to_string((s % 3600) / 60) + "m";
  if (s >= 60) return std::to_string(s / 60) + "m" + std::to_string(s % 60) + "s";
  return std::to_string(s) + "s";
}

constexpr std::int64_t kEvalBatch = 64;

// Per-demonstration log p(w | c, t) in w-space (cmp: importance sampling; nn: its Gaussian).
std::vector<double> log_likelihoods(Network& net, const Examples& data, int samples,
                                    std::uint64_t seed) {
  torch::NoGradGuard no_grad;
  net.module().eval();
  const auto w_all = weights_tensor(data.weights);
  auto gen = at::detail::createCPUGenerator(seed);
  std::vector<double> out;
  out.reserve(data.size());
  for (std::int64_t b = 0; b < data.size(); b += kEvalBatch) {
    const auto idx = range_index(b, std::min(data.size(), b + kEvalBatch));
    const auto images = image_batch(data, idx);
    const auto onehot = one_hot(data.tasks, idx, net.config.num_classes);
    torch::Tensor ll;
    if (net.cmp) {
      const auto w = normalize_weights(w_all.index_select(0, idx), net.cmp->w_mean,
                                       net.cmp->w_std, net.cmp->w_metric);
      const auto h = net.cmp->embed(images, onehot);
      ll = cmp_log_likelihood(net.cmp, h, w, samples, gen) -
           weight_log_jacobian(net.cmp->w_std, net.cmp->w_metric);
    } else {
      const auto w = normalize_weights(w_all.index_select(0, idx), net.nn->w_mean, net.nn->w_std,
                                       net.nn->w_metric);
      const auto mean = net.nn->forward(images, onehot);
      ll = gaussian_log_density(w, mean, (2.0 * net.nn->log_sigma).expand_as(mean)) -
           weight_log_jacobian(net.nn->w_std, net.nn->w_metric);
    }
    const auto c = ll.to(torch::kFloat64).contiguous();
    out.insert(out.end(), c.data_ptr<double>(), c.data_ptr<double>() + c.numel());
  }
  net.module().train();
  return out;
}

// NN: σ per dimension = the RMS residual on `data` (normalised space), stored in the network.
void fit_nn_sigma(Network& net, const Examples& data) {
  torch::NoGradGuard no_grad;
  net.module().eval();
  const auto w_all =
      normalize_weights(weights_tensor(data.weights), net.nn->w_mean, net.nn->w_std, net.nn->w_metric);
  auto sq = torch::zeros({net.config.weight_dim}, torch::kFloat64);
  for (std::int64_t b = 0; b < data.size(); b += kEvalBatch) {
    const auto idx = range_index(b, std::min(data.size(), b + kEvalBatch));
    const auto pred = net.nn->forward(image_batch(data, idx), one_hot(data.tasks, idx, net.config.num_classes));
    sq += (pred - w_all.index_select(0, idx)).pow(2).sum(0).to(torch::kFloat64);
  }
  const auto var = (sq / static_cast<double>(data.size())).clamp_min(1e-10);
  net.nn->log_sigma.copy_((0.5 * var.log()).to(torch::kFloat32));
  net.module().train();
}

// LN: the pixel (source image) the goal is read from: the camera's projection of the
// demonstration's grasp point. Not the box centre: the camera looks down at an angle, so a box
// around the solid's silhouette (top and visible sides) is centred up to a centimetre away from
// the grasp point's ray, and lifting that pixel to the grasp height carried the offset into the
// goal (docs/learning.md, "Localization").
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

}  // namespace

Eigen::Vector2d to_source_pixel(double x, double y, int width, int height, int source_width,
                                int source_height) {
  const double u = width > 1 ? 0.5 * (x + 1.0) * (width - 1) : 0.0;
  const double v = height > 1 ? 0.5 * (y + 1.0) * (height - 1) : 0.0;
  return {(u + 0.5) * source_width / width - 0.5, (v + 0.5) * source_height / height - 0.5};
}

namespace {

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
      px.row(b + i) = to_source_pixel(a[i][0], a[i][1], data.width, data.height,
                                      data.source_width, data.source_height)
                          .transpose();
    }
  }
  net.module().train();
  return px;
}

double mean_pixel_error(const Eigen::MatrixX2d& px, const Examples& data) {
  double sum = 0;
  for (std::int64_t i = 0; i < data.size(); ++i) sum += (px.row(i).transpose() - goal_pixel(data, i)).norm();
  return sum / static_cast<double>(std::max<std::int64_t>(1, data.size()));
}

void check_examples(const NetConfig& net, const Examples& data, const char* split) {
  if (data.size() == 0) throw Error(std::string("the ") + split + " split is empty");
  if (net.kind != "ln" && data.weights.rows() != data.size()) {
    throw Error(std::string("the ") + split + " split has no weights to train on");
  }
}

// Copies the first convolutions of an LN checkpoint into the context network of `n` (the layers
// the method shares between the localization and the context networks), frozen or not.
void share_trunk(Network& n, const NetConfig& net, const fs::path& from, bool freeze) {
  if (net.kind == "ln") throw Error("trunk_from is for cmp and nn models, not ln");
  std::map<std::string, std::string> meta;
  Network src = load_checkpoint(from, &meta);
  if (!src.ln) {
    throw Error("the trunk is taken from a localization network; " + from.string() + " is a '" +
                src.config.kind + "' model");
  }
  const NetConfig& c = src.config;
  if (c.channels != net.channels || c.width != net.width || c.height != net.height) {
    throw Error("the localization network " + from.string() + " has " +
                std::to_string(c.channels) + " channels at " + std::to_string(c.width) + "x" +
                std::to_string(c.height) + " px; this model needs " +
                std::to_string(net.channels) + " channels at " + std::to_string(net.width) + "x" +
                std::to_string(net.height) + " px (set the same image_size and channels)");
  }
  ConvTrunk& to = n.cmp ? n.cmp->embedding->trunk() : n.nn->embedding->trunk();
  torch::NoGradGuard g;
  auto dst = to->named_parameters();
  for (const auto& p : src.ln->trunk->named_parameters()) {
    dst[p.key()].copy_(p.value());
    if (freeze) dst[p.key()].set_requires_grad(false);
  }
}

}  // namespace

TrainReport train(NetConfig net, const Examples& train, const Examples& val,
                  const TrainOptions& o, const fs::path& out_dir, const TrainCallbacks& cb) {
  check_examples(net, train, "train");
  check_examples(net, val, "validation");
  if (val.width != train.width || val.height != train.height ||
      val.num_classes != train.num_classes) {
    throw Error("the train and validation splits differ in image size or classes");
  }
  net.width = train.width;
  net.height = train.height;
  net.num_classes = train.num_classes;
  net.weight_dim = net.kind == "ln" ? 0 : static_cast<int>(train.weights.cols());
  if (net.kind != "ln" && net.weight_dim == 0) throw Error("the weights have no dimensions");

  if (net.kind == "cmp" && !(o.train_sigma > 0 && std::isfinite(o.train_sigma))) {
    throw Error("train_sigma must be a positive number, got " + std::to_string(o.train_sigma));
  }
  torch::set_num_threads(std::max(1, o.threads));
  at::globalContext().setDeterministicAlgorithms(true, false);
  Network n;
  {
    std::lock_guard<std::mutex> lock(init_mutex());
    torch::manual_seed(o.seed);
    n = make_network(net);
  }
  if (!o.trunk_from.empty()) share_trunk(n, net, o.trunk_from, o.freeze_trunk);
  auto gen = at::detail::createCPUGenerator(o.seed ^ 0x5bd1e9955bd1e995ULL);
  std::mt19937_64 shuffle_rng(o.seed);

  // Metadata kept in the checkpoint and in the Model value.
  std::map<std::string, std::string> meta = train.basis;
  torch::Tensor w_train;
  if (net.kind != "ln") {
    // The normalisation: centred, in the trajectory metric R of the basis (trajectory_metric()),
    // then scaled by one std per spatial dimension (per weight without a basis, R = I), so that
    // the losses weigh what the weights do to the path, not each weight alike.
    w_train = weights_tensor(train.weights);
    const auto mean = w_train.mean(0);
    const Eigen::MatrixXd r = trajectory_metric(train.basis, net.weight_dim);
    const Eigen::MatrixXd r_inv = r.triangularView<Eigen::Upper>().solve(
        Eigen::MatrixXd::Identity(net.weight_dim, net.weight_dim));
    auto to_tensor = [](const Eigen::MatrixXd& m) {
      const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> f = m.cast<float>();
      return torch::from_blob(const_cast<float*>(f.data()), {f.rows(), f.cols()}, torch::kFloat32)
          .clone();
    };
    const auto metric = to_tensor(r), metric_inv = to_tensor(r_inv);
    const auto rotated = torch::matmul(w_train - mean, metric.t());
    torch::Tensor std;
    const auto kernels = train.basis.find("basis_kernels");
    if (kernels != train.basis.end() && !r.isIdentity()) {
      const std::int64_t k = std::stoll(kernels->second);
      std = rotated.reshape({rotated.size(0), -1, k}).pow(2).mean(std::vector<std::int64_t>{0, 2}).sqrt()
                .clamp_min(1e-9).repeat_interleave(k);
    } else {
      std = w_train.std(0, /*unbiased=*/false).clamp_min(1e-6);
    }
    torch::NoGradGuard g;
    (n.cmp ? n.cmp->w_mean : n.nn->w_mean).copy_(mean);
    (n.cmp ? n.cmp->w_std : n.nn->w_std).copy_(std);
    (n.cmp ? n.cmp->w_metric : n.nn->w_metric).copy_(metric);
    (n.cmp ? n.cmp->w_metric_inv : n.nn->w_metric_inv).copy_(metric_inv);
    w_train = rotated / std;
  } else {
    // Grasp height per class (mean goal z over the train split): the plane the goal pixel is
    // lifted to. A class absent from the split gets the overall mean.
    std::vector<double> sum(net.num_classes, 0.0), count(net.num_classes, 0.0);
    for (std::int64_t i = 0; i < train.size(); ++i) {
      sum[train.tasks[i]] += train.goals(i, 2);
      count[train.tasks[i]] += 1;
    }
    const double overall = train.goals.col(2).mean();
    std::string heights;
    for (int k = 0; k < net.num_classes; ++k) {
      std::ostringstream s;
      s.precision(17);
      s << (count[k] > 0 ? sum[k] / count[k] : overall);
      heights += (k ? "," : "") + s.str();
    }
    meta["grasp_height"] = heights;
  }
  torch::Tensor masks, centres;
  double pos_weight = 1.0;
  if (net.kind == "ln") {
    masks = torch::from_blob(const_cast<std::uint8_t*>(train.masks.data()),
                             {train.size(), 1, train.height, train.width}, torch::kUInt8)
                .to(torch::kFloat32)
                .div_(255.0);
    centres = goal_coordinates(train);
    const double p = masks.mean().item<double>();
    pos_weight = std::clamp((1.0 - p) / std::max(p, 1e-6), 1.0, 100.0);
  }
  const auto pos_weight_t = torch::full({1}, pos_weight);

  torch::optim::Adam optimizer(n.module().parameters(),
                               torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));
  const fs::path ckpt = out_dir / "model.pt";
  fs::create_directories(out_dir);

  TrainReport report;
  double lr = o.lr;
  int last_drop = 0;  // epoch of the last learning-rate drop
  const std::int64_t steps_per_epoch = (train.size() + o.batch - 1) / o.batch;
  std::vector<std::int64_t> order(train.size());
  std::iota(order.begin(), order.end(), 0);
  const auto t_start = Clock::now();
  double train_seconds = 0;
  std::int64_t trained_examples = 0;
  bool better_lower = net.kind == "ln";
  auto log = [&](const std::string& m) {
    if (cb.log) cb.log(m);
  };
  auto finish_curves = [&] {
    write_curves(report.curve, net.kind, out_dir / "curves.csv", out_dir / "curves.png");
  };

  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    const auto t_epoch = Clock::now();
    std::shuffle(order.begin(), order.end(), shuffle_rng);
    const auto perm = torch::tensor(order, torch::kInt64);
    double loss_sum = 0, kl_sum = 0;
    std::int64_t seen = 0;
    for (std::int64_t step = 0; step < steps_per_epoch; ++step) {
      if (cb.stop && cb.stop()) {
        finish_curves();
        log("stopped at epoch " + std::to_string(epoch) + "; the best checkpoint (epoch " +
            std::to_string(report.best_epoch) + ") is kept at " + ckpt.string());
        throw Cancelled();
      }
      const auto b0 = step * o.batch, b1 = std::min(train.size(), b0 + o.batch);
      const auto idx = perm.slice(0, b0, b1);
      const auto images = image_batch(train, idx);
      const auto onehot = one_hot(train.tasks, idx, net.num_classes);
      torch::Tensor loss, kl;
      if (n.cmp) {
        const auto w = w_train.index_select(0, idx);
        const auto h = n.cmp->embed(images, onehot);
        const auto q = n.cmp->posterior(h, w);
        const auto eps = torch::randn(q.mean.sizes(), gen, q.mean.options());
        const auto z = q.mean + (0.5 * q.logvar).exp() * eps;
        const auto dec = n.cmp->decode(h, z);
        // The decoder σ in the loss is one fixed σ_train for every dimension (normalised
        // w-space). It used to be calibrated per dimension to the batch MSE (σ-VAE), floored at
        // 0.1, and that is what made the posterior collapse (docs/learning.md, "Posterior
        // collapse"): dimensions the context already predicts got weight 1/0.1² = 100, the
        // multimodal ones that only z can explain got 1/MSE ≈ 1, so the still-noisy z only
        // hurt the heavy dimensions and the decoder learned to ignore it, even at KL weight 0;
        // and a calibrated σ of an unexplained dimension pays ≈ 1 nat per nat of KL, so nothing
        // pulls the encoder out. The maximum-likelihood σ (the running average of the batch
        // RMS residual) is still kept, for validation, the CLL and inference.
        const auto sq = (w - dec).pow(2).mean(0).detach().clamp_min(1e-6);
        {
          torch::NoGradGuard g;
          const auto log_sigma = 0.5 * sq.log();
          if (report.steps == 0) {
            n.cmp->dec_log_sigma.copy_(log_sigma);
          } else {
            n.cmp->dec_log_sigma.mul_(0.9).add_(0.1 * log_sigma);
          }
        }
        const auto logvar = torch::full_like(dec, 2.0 * std::log(o.train_sigma));
        const auto nll = -gaussian_log_density(w, dec, logvar);
        kl = gaussian_kl(q, n.cmp->prior(h));
        const double progress = (epoch - 1) + double(step) / steps_per_epoch;
        const double beta = o.kl_warmup > 0 ? std::min(1.0, progress / o.kl_warmup) : 1.0;
        loss = (nll + beta * kl).mean() / net.weight_dim;
        if (o.gsnn_weight > 0) {
          const Gaussian p = n.cmp->prior(h);
          const auto eps_p = torch::randn(p.mean.sizes(), gen, p.mean.options());
          const auto dec_p = n.cmp->decode(h, p.mean + (0.5 * p.logvar).exp() * eps_p);
          const auto nll_p = -gaussian_log_density(w, dec_p, logvar);
          loss = (1.0 - o.gsnn_weight) * loss + o.gsnn_weight * nll_p.mean() / net.weight_dim;
        }
        kl = kl.mean() / net.weight_dim;
      } else if (n.nn) {
        const auto w = w_train.index_select(0, idx);
        loss = (n.nn->forward(images, onehot) - w).pow(2).mean();
      } else {
        const auto logits = n.ln->forward(images, onehot);
        const auto target = masks.index_select(0, idx);
        namespace F = torch::nn::functional;
        loss = F::binary_cross_entropy_with_logits(
            logits, target, F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(pos_weight_t));
        if (o.coord_weight > 0) {
          const auto loc = n.ln->locate(logits);
          loss = loss + o.coord_weight * (loc - centres.index_select(0, idx)).pow(2).sum(1).mean();
        }
      }
      const double lv = loss.item<double>();
      if (!std::isfinite(lv)) {
        finish_curves();
        throw Error("training " + net.kind + ": the loss became " + std::to_string(lv) +
                    " at epoch " + std::to_string(epoch) + ", step " + std::to_string(step + 1) +
                    " of " + std::to_string(steps_per_epoch) +
                    "; lower lr (now " + std::to_string(o.lr) + ") or check the data");
      }
      optimizer.zero_grad();
      loss.backward();
      optimizer.step();
      const auto bs = b1 - b0;
      loss_sum += lv * bs;
      if (kl.defined()) kl_sum += kl.item<double>() * bs;
      seen += bs;
      ++report.steps;
      if (o.max_steps > 0 && report.steps >= o.max_steps) break;
    }
    const double epoch_train = std::chrono::duration<double>(Clock::now() - t_epoch).count();
    train_seconds += epoch_train;
    trained_examples += seen;

    // Validation.
    double score = 0;
    if (n.cmp) {
      const auto ll = log_likelihoods(n, val, o.val_samples, o.seed + 17);
      score = std::accumulate(ll.begin(), ll.end(), 0.0) / ll.size() / net.weight_dim;
    } else if (n.nn) {
      fit_nn_sigma(n, val);
      const auto ll = log_likelihoods(n, val, 1, 0);
      score = std::accumulate(ll.begin(), ll.end(), 0.0) / ll.size() / net.weight_dim;
    } else {
      score = mean_pixel_error(ln_pixels(n, val), val);
    }
    EpochRecord r;
    r.epoch = epoch;
    r.train_loss = loss_sum / std::max<std::int64_t>(1, seen);
    r.train_kl = kl_sum / std::max<std::int64_t>(1, seen);
    r.val_score = score;
    r.seconds = std::chrono::duration<double>(Clock::now() - t_epoch).count();
    report.curve.push_back(r);
    if (!std::isfinite(score)) {
      finish_curves();
      throw Error("training " + net.kind + ": the validation score became " +
                  std::to_string(score) + " at epoch " + std::to_string(epoch));
    }
    const bool better = report.best_epoch < 0 ||
                        (better_lower ? score < report.best_score : score > report.best_score);
    if (better) {
      report.best_epoch = epoch;
      report.best_score = score;
      auto cfg = meta;
      cfg["best_epoch"] = std::to_string(epoch);
      cfg[net.kind == "ln" ? "val_error_px" : "val_cll_per_dim"] = fmt(score, 6);
      save_checkpoint(ckpt, n, cfg);
    }
    finish_curves();
    const double elapsed = std::chrono::duration<double>(Clock::now() - t_start).count();
    const int left = std::min(o.epochs - epoch, o.patience - (epoch - report.best_epoch));
    const std::string score_name = net.kind == "ln" ? "val err " : "val CLL ";
    const std::string msg = "epoch " + std::to_string(epoch) + "/" + std::to_string(o.epochs) +
                            " loss " + fmt(r.train_loss) +
                            (n.cmp ? " kl " + fmt(r.train_kl) : std::string()) + " " +
                            score_name + fmt(score) + (net.kind == "ln" ? " px" : "") +
                            " best " + fmt(report.best_score) + "@" +
                            std::to_string(report.best_epoch) + ", <= " +
                            duration(elapsed / epoch * std::max(0, left)) + " left";
    if (cb.progress) cb.progress(epoch, o.epochs, msg);
    log(msg);
    if (o.max_steps > 0 && report.steps >= o.max_steps) break;
    if (epoch - report.best_epoch >= o.patience) {
      log("early stop: no better validation score for " + std::to_string(o.patience) +
          " epochs; best epoch " + std::to_string(report.best_epoch));
      break;
    }
    if (o.lr_drop < 1.0 && epoch - std::max(report.best_epoch, last_drop) >= o.lr_patience) {
      lr *= o.lr_drop;
      last_drop = epoch;
      for (auto& group : optimizer.param_groups()) {
        static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
      }
      char rate[32];
      std::snprintf(rate, sizeof rate, "%.3g", lr);
      log(std::string("learning rate now ") + rate + " (no better validation score for " +
          std::to_string(o.lr_patience) + " epochs)");
    }
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  report.examples_per_second = train_seconds > 0 ? trained_examples / train_seconds : 0;
  std::map<std::string, std::string> config;
  load_checkpoint(ckpt, &config);  // what was written, read back (and checked)
  report.model.path = ckpt;
  report.model.kind = net.kind;
  report.model.format_version = kCheckpointVersion;
  report.model.config = config;
  return report;
}

// --- evaluation ---------------------------------------------------------------------------------
namespace {
std::pair<double, double> mean_se(const std::vector<double>& v) {
  const double n = static_cast<double>(v.size());
  if (v.empty()) return {0, 0};
  const double m = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return {m, v.size() > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0};
}

Network load_for(const common::Model& model, const std::string& kind,
                 std::map<std::string, std::string>* config) {
  Network n = load_checkpoint(model.path, config);
  if (!kind.empty() && n.config.kind != kind && !(kind == "cll" && n.config.kind != "ln")) {
    throw Error("checkpoint " + model.path.string() + " is a '" + n.config.kind +
                "' model; expected " + (kind == "cll" ? std::string("cmp or nn") : kind));
  }
  return n;
}
}  // namespace

CllResult evaluate_cll(const common::Model& model, const Examples& data, int samples,
                       std::uint64_t seed, int threads) {
  torch::set_num_threads(std::max(1, threads));
  Network n = load_for(model, "cll", nullptr);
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
  r.per_demo = log_likelihoods(n, data, std::max(1, samples), seed);
  r.dims = n.config.weight_dim;
  std::tie(r.mean, r.stderr_) = mean_se(r.per_demo);
  r.mean_per_dim = r.mean / r.dims;
  r.stderr_per_dim = r.stderr_ / r.dims;
  return r;
}

LocalizationResult evaluate_localization(const common::Model& model, const Examples& data) {
  std::map<std::string, std::string> config;
  Network n = load_for(model, "ln", &config);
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
