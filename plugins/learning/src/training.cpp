// Training loops (CMP, NN, LN), validation, and the CLL / localization evaluations.
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cmpflow/error.hpp>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>

#include "cmpflow/learning/environment.hpp"
#include "cmpflow/learning/networks.hpp"
#include "context_inputs.hpp"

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

constexpr std::int64_t kEvalBatch = 64;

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
    const auto pred = in.nn_weights(in.input(idx), one_hot(data.tasks, idx, net.config.num_classes));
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
      px.row(b + i) = to_source_pixel(a[i][0], a[i][1], data.width, data.height, data.source_width,
                                      data.source_height)
                          .transpose();
    }
  }
  net.module().train();
  return px;
}

double mean_pixel_error(const Eigen::MatrixX2d& px, const Examples& data) {
  double sum = 0;
  for (std::int64_t i = 0; i < data.size(); ++i)
    sum += (px.row(i).transpose() - goal_pixel(data, i)).norm();
  return sum / static_cast<double>(std::max<std::int64_t>(1, data.size()));
}

// The three kinds of model, as NetConfig::kind names them.
enum class Kind { kCmp, kNn, kLn };

Kind kind_of(const std::string& kind) {
  if (kind == "cmp") return Kind::kCmp;
  if (kind == "nn") return Kind::kNn;
  if (kind == "ln") return Kind::kLn;
  throw Error("unknown model kind '" + kind + "'; expected one of: cmp, nn, ln");
}

const char* name(Kind kind) {
  switch (kind) {
    case Kind::kCmp:
      return "cmp";
    case Kind::kNn:
      return "nn";
    case Kind::kLn:
      break;
  }
  return "ln";
}

void check_examples(Kind kind, const Examples& data, const char* split) {
  if (data.size() == 0) throw Error(std::string("the ") + split + " split is empty");
  if (kind != Kind::kLn && data.weights.rows() != data.size()) {
    throw Error(std::string("the ") + split + " split has no weights to train on");
  }
}

// Copies the first convolutions of an LN checkpoint into the context network of `n` (the layers
// the method shares between the localization and the context networks), frozen or not.
void share_trunk(Network& n, Kind kind, const NetConfig& net, const fs::path& from, bool freeze) {
  if (kind == Kind::kLn) throw Error("trunk_from is for cmp and nn models, not ln");
  std::map<std::string, std::string> meta;
  Network src = load_checkpoint(from, &meta);
  if (!src.ln) {
    throw Error("the trunk is taken from a localization network; " + from.string() + " is a '" +
                src.config.kind + "' model");
  }
  const NetConfig& c = src.config;
  if (c.channels != net.channels || c.width != net.width || c.height != net.height) {
    throw Error("the localization network " + from.string() + " has " + std::to_string(c.channels) +
                " channels at " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                " px; this model needs " + std::to_string(net.channels) + " channels at " +
                std::to_string(net.width) + "x" + std::to_string(net.height) +
                " px (set the same image_size and channels)");
  }
  ConvTrunk& to = n.cmp ? n.cmp->embedding->trunk() : n.nn->embedding->trunk();
  torch::NoGradGuard g;
  auto dst = to->named_parameters();
  for (const auto& p : src.ln->trunk->named_parameters()) {
    dst[p.key()].copy_(p.value());
    if (freeze) dst[p.key()].set_requires_grad(false);
  }
}

// A new network of `net`, its parameters drawn from torch's generator seeded with `seed`.
Network initialised_network(const NetConfig& net, std::uint64_t seed) {
  std::lock_guard<std::mutex> lock(init_mutex());
  torch::manual_seed(seed);
  return make_network(net);
}

// The weight normalisation of a cmp or nn network, from the train split: centred, in the
// trajectory metric R of the basis (trajectory_metric()), then scaled by one std per spatial
// dimension (per weight without a basis, R = I), so that the losses weigh what the weights do to
// the path, not each weight alike. Stores mean, std, R and R⁻¹ in the network and returns the
// train split's weights normalised.
torch::Tensor normalise_train_weights(Network& n, const Examples& train, int weight_dim) {
  const torch::Tensor w_train = weights_tensor(train.weights);
  const auto mean = w_train.mean(0);
  const Eigen::MatrixXd r = trajectory_metric(train.basis, weight_dim);
  const Eigen::MatrixXd r_inv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(weight_dim, weight_dim));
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
    std = rotated.reshape({rotated.size(0), -1, k})
              .pow(2)
              .mean(std::vector<std::int64_t>{0, 2})
              .sqrt()
              .clamp_min(1e-9)
              .repeat_interleave(k);
  } else {
    std = w_train.std(0, /*unbiased=*/false).clamp_min(1e-6);
  }
  torch::NoGradGuard g;
  (n.cmp ? n.cmp->w_mean : n.nn->w_mean).copy_(mean);
  (n.cmp ? n.cmp->w_std : n.nn->w_std).copy_(std);
  (n.cmp ? n.cmp->w_metric : n.nn->w_metric).copy_(metric);
  (n.cmp ? n.cmp->w_metric_inv : n.nn->w_metric_inv).copy_(metric_inv);
  return rotated / std;
}

// LN: the grasp height per class (mean goal z over the train split), the plane the goal pixel is
// lifted to, as the checkpoint's "grasp_height" entry. A class absent from the split gets the
// overall mean.
std::string grasp_heights(const Examples& train, int num_classes) {
  std::vector<double> sum(num_classes, 0.0), count(num_classes, 0.0);
  for (std::int64_t i = 0; i < train.size(); ++i) {
    sum[train.tasks[i]] += train.goals(i, 2);
    count[train.tasks[i]] += 1;
  }
  const double overall = train.goals.col(2).mean();
  std::string heights;
  for (int k = 0; k < num_classes; ++k) {
    std::ostringstream s;
    s.precision(17);
    s << (count[k] > 0 ? sum[k] / count[k] : overall);
    heights += (k ? "," : "") + s.str();
  }
  return heights;
}

// ---- objectives: what each kind of model is trained to minimise, and how it is validated ----

// One minibatch of the train split: its rows, what the network reads for them (Objective::input)
// and their tasks.
struct Batch {
  torch::Tensor idx, input, onehot;
  double progress = 0;  // epochs done, fractional: epoch - 1 + step / steps per epoch
};

struct BatchLoss {
  torch::Tensor loss;  // what is minimised
  torch::Tensor kl;    // cmp: the KL per dimension; undefined for the others
};

class Objective {
 public:
  virtual ~Objective() = default;
  // What the network reads for rows `idx` of the train split (images, or a frozen trunk's
  // features: ContextInputs).
  virtual torch::Tensor input(const torch::Tensor& idx) = 0;
  virtual BatchLoss loss(const Batch& b) = 0;
  virtual bool trunk_cached() const { return false; }
  // cmp, nn: the validation CLL per dimension (higher is better); ln: the goal error in pixels.
  virtual double validate(const Examples& val) = 0;
};

// CMP: the negative ELBO (with the GSNN term when gsnn_weight > 0), one z sample per
// demonstration, the KL weight rising over kl_warmup epochs.
class CmpObjective : public Objective {
 public:
  CmpObjective(Network& n, const Examples& train, torch::Tensor w_train, const TrainOptions& o,
               int weight_dim)
      : n_(n),
        train_(n, train, o.cache_trunk),
        w_train_(std::move(w_train)),
        o_(o),
        weight_dim_(weight_dim),
        gen_(at::detail::createCPUGenerator(o.seed ^ 0x5bd1e9955bd1e995ULL)) {}

  torch::Tensor input(const torch::Tensor& idx) override { return train_.input(idx); }
  bool trunk_cached() const override { return train_.cached(); }

  BatchLoss loss(const Batch& b) override {
    const auto w = w_train_.index_select(0, b.idx);
    const auto h = train_.cmp_embedding(b.input, b.onehot);
    const auto q = n_.cmp->posterior(h, w);
    const auto eps = torch::randn(q.mean.sizes(), gen_, q.mean.options());
    const auto z = q.mean + (0.5 * q.logvar).exp() * eps;
    const auto dec = n_.cmp->decode(h, z);
    track_decoder_sigma(w, dec);
    // In the loss the decoder σ is one fixed train_sigma for every dimension (docs/learning.md,
    // "Posterior collapse"); the tracked maximum-likelihood σ is the likelihoods'.
    const auto logvar = torch::full_like(dec, 2.0 * std::log(o_.train_sigma));
    const auto nll = -gaussian_log_density(w, dec, logvar);
    torch::Tensor kl = gaussian_kl(q, n_.cmp->prior(h));
    const double beta = o_.kl_warmup > 0 ? std::min(1.0, b.progress / o_.kl_warmup) : 1.0;
    torch::Tensor loss = (nll + beta * kl).mean() / weight_dim_;
    if (o_.gsnn_weight > 0) {
      const Gaussian p = n_.cmp->prior(h);
      const auto eps_p = torch::randn(p.mean.sizes(), gen_, p.mean.options());
      const auto dec_p = n_.cmp->decode(h, p.mean + (0.5 * p.logvar).exp() * eps_p);
      const auto nll_p = -gaussian_log_density(w, dec_p, logvar);
      loss = (1.0 - o_.gsnn_weight) * loss + o_.gsnn_weight * nll_p.mean() / weight_dim_;
    }
    return {loss, kl.mean() / weight_dim_};
  }

  double validate(const Examples& val) override {
    if (!val_) val_.emplace(n_, val, o_.cache_trunk);
    const auto ll = log_likelihoods(n_, *val_, o_.val_samples, o_.seed + 17);
    return std::accumulate(ll.begin(), ll.end(), 0.0) / ll.size() / weight_dim_;
  }

 private:
  // The maximum-likelihood decoder σ per dimension: the running average of the batch RMS
  // residual (log σ), kept in the network for validation, the CLL and inference.
  void track_decoder_sigma(const torch::Tensor& w, const torch::Tensor& dec) {
    const auto sq = (w - dec).pow(2).mean(0).detach().clamp_min(1e-6);
    torch::NoGradGuard g;
    const auto log_sigma = 0.5 * sq.log();
    if (first_step_) {
      n_.cmp->dec_log_sigma.copy_(log_sigma);
    } else {
      n_.cmp->dec_log_sigma.mul_(0.9).add_(0.1 * log_sigma);
    }
    first_step_ = false;
  }

  Network& n_;
  ContextInputs train_;
  std::optional<ContextInputs> val_;  // made on the first validation
  torch::Tensor w_train_;
  const TrainOptions& o_;
  int weight_dim_;
  at::Generator gen_;  // the reparameterisation noise
  bool first_step_ = true;
};

// NN: the MSE of the regressed weights; σ per dimension fitted on the validation split.
class NnObjective : public Objective {
 public:
  NnObjective(Network& n, const Examples& train, torch::Tensor w_train, const TrainOptions& o,
              int weight_dim)
      : n_(n),
        train_(n, train, o.cache_trunk),
        cache_trunk_(o.cache_trunk),
        w_train_(std::move(w_train)),
        weight_dim_(weight_dim) {}

  torch::Tensor input(const torch::Tensor& idx) override { return train_.input(idx); }
  bool trunk_cached() const override { return train_.cached(); }

  BatchLoss loss(const Batch& b) override {
    const auto w = w_train_.index_select(0, b.idx);
    return {(train_.nn_weights(b.input, b.onehot) - w).pow(2).mean(), {}};
  }

  double validate(const Examples& val) override {
    if (!val_) val_.emplace(n_, val, cache_trunk_);
    fit_nn_sigma(n_, *val_);
    const auto ll = log_likelihoods(n_, *val_, 1, 0);
    return std::accumulate(ll.begin(), ll.end(), 0.0) / ll.size() / weight_dim_;
  }

 private:
  Network& n_;
  ContextInputs train_;
  std::optional<ContextInputs> val_;  // made on the first validation
  bool cache_trunk_;
  torch::Tensor w_train_;
  int weight_dim_;
};

// LN: per-pixel BCE against the target's box mask (positives weighted by the box's rarity), plus
// coord_weight times the squared soft-argmax error to the grasp point's pixel.
class LnObjective : public Objective {
 public:
  LnObjective(Network& n, const Examples& train, double coord_weight)
      : n_(n), train_(train), coord_weight_(coord_weight) {
    masks_ = torch::from_blob(const_cast<std::uint8_t*>(train.masks.data()),
                              {train.size(), 1, train.height, train.width}, torch::kUInt8)
                 .to(torch::kFloat32)
                 .div_(255.0);
    centres_ = goal_coordinates(train);
    const double p = masks_.mean().item<double>();
    pos_weight_ = torch::full({1}, std::clamp((1.0 - p) / std::max(p, 1e-6), 1.0, 100.0));
  }

  torch::Tensor input(const torch::Tensor& idx) override { return image_batch(train_, idx); }

  BatchLoss loss(const Batch& b) override {
    const auto logits = n_.ln->forward(b.input, b.onehot);
    const auto target = masks_.index_select(0, b.idx);
    namespace F = torch::nn::functional;
    torch::Tensor loss = F::binary_cross_entropy_with_logits(
        logits, target, F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(pos_weight_));
    if (coord_weight_ > 0) {
      const auto loc = n_.ln->locate(logits);
      loss = loss + coord_weight_ * (loc - centres_.index_select(0, b.idx)).pow(2).sum(1).mean();
    }
    return {loss, {}};
  }

  double validate(const Examples& val) override {
    return mean_pixel_error(ln_pixels(n_, val), val);
  }

 private:
  Network& n_;
  const Examples& train_;
  double coord_weight_;
  torch::Tensor masks_, centres_, pos_weight_;
};

std::unique_ptr<Objective> make_objective(Kind kind, Network& n, const Examples& train,
                                          const TrainOptions& o, int weight_dim) {
  switch (kind) {
    case Kind::kCmp:
      return std::make_unique<CmpObjective>(n, train, normalise_train_weights(n, train, weight_dim),
                                            o, weight_dim);
    case Kind::kNn:
      return std::make_unique<NnObjective>(n, train, normalise_train_weights(n, train, weight_dim),
                                           o, weight_dim);
    case Kind::kLn:
      break;
  }
  return std::make_unique<LnObjective>(n, train, o.coord_weight);
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// ---- the epoch loop: minibatch Adam, validation, the best checkpoint, early stopping ----
class TrainingLoop {
 public:
  TrainingLoop(Kind kind, const NetConfig& net, Network& n, Objective& objective,
               const Examples& train, const Examples& val, const TrainOptions& o,
               const fs::path& out_dir, const TrainCallbacks& cb,
               std::map<std::string, std::string> meta)
      : kind_(kind),
        net_(net),
        n_(n),
        objective_(objective),
        train_(train),
        val_(val),
        o_(o),
        out_dir_(out_dir),
        cb_(cb),
        meta_(std::move(meta)),
        optimizer_(n.module().parameters(),
                   torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay)),
        ckpt_(out_dir / "model.pt"),
        lr_(o.lr),
        steps_per_epoch_((train.size() + o.batch - 1) / o.batch),
        order_(train.size()),
        shuffle_rng_(o.seed) {
    fs::create_directories(out_dir);
    std::iota(order_.begin(), order_.end(), 0);
  }

  // setup_seconds: the time the objective took to make (counted as training time).
  TrainReport run(double setup_seconds) {
    t_start_ = Clock::now();
    report_.phases.setup = setup_seconds;
    report_.trunk_cached = objective_.trunk_cached();
    if (report_.trunk_cached) log("the frozen trunk's features: computed once per split");
    train_seconds_ = setup_seconds;
    // The measured work starts here (the data are ready): the progress line's pace starts too.
    if (cb_.progress) cb_.progress(0, o_.epochs, "epoch 1/" + std::to_string(o_.epochs));
    for (int epoch = 1; epoch <= o_.epochs; ++epoch) {
      const auto t_epoch = Clock::now();
      const EpochSums sums = train_epoch(epoch);
      train_seconds_ += seconds_since(t_epoch);
      trained_examples_ += sums.seen;
      const auto t_val = Clock::now();
      const double score = objective_.validate(val_);
      report_.phases.validation += seconds_since(t_val);
      EpochRecord r;
      r.epoch = epoch;
      r.train_loss = sums.loss / std::max<std::int64_t>(1, sums.seen);
      r.train_kl = sums.kl / std::max<std::int64_t>(1, sums.seen);
      r.val_score = score;
      r.seconds = seconds_since(t_epoch);
      report_.curve.push_back(r);
      if (!std::isfinite(score)) {
        finish_curves();
        throw Error("training " + net_.kind + ": the validation score became " +
                    std::to_string(score) + " at epoch " + std::to_string(epoch));
      }
      const auto t_save = Clock::now();
      keep_if_better(epoch, score);
      finish_curves();
      report_.phases.checkpoint += seconds_since(t_save);
      announce(r);
      if (o_.max_steps > 0 && report_.steps >= o_.max_steps) break;
      if (epoch - report_.best_epoch >= o_.patience) {
        log("early stop: no better validation score for " + std::to_string(o_.patience) +
            " epochs; best epoch " + std::to_string(report_.best_epoch));
        break;
      }
      drop_lr_on_plateau(epoch);
    }
    return finish();
  }

 private:
  struct EpochSums {
    double loss = 0, kl = 0;  // summed over the demonstrations
    std::int64_t seen = 0;
  };

  EpochSums train_epoch(int epoch) {
    std::shuffle(order_.begin(), order_.end(), shuffle_rng_);
    const auto perm = torch::tensor(order_, torch::kInt64);
    EpochSums sums;
    for (std::int64_t step = 0; step < steps_per_epoch_; ++step) {
      if (cb_.stop && cb_.stop()) {
        finish_curves();
        log("stopped at epoch " + std::to_string(epoch) + "; the best checkpoint (epoch " +
            std::to_string(report_.best_epoch) + ") is kept at " + ckpt_.string());
        throw Cancelled();
      }
      const auto t_data = Clock::now();
      const auto b0 = step * o_.batch, b1 = std::min(train_.size(), b0 + o_.batch);
      Batch b;
      b.idx = perm.slice(0, b0, b1);
      b.input = objective_.input(b.idx);
      b.onehot = one_hot(train_.tasks, b.idx, net_.num_classes);
      b.progress = (epoch - 1) + double(step) / steps_per_epoch_;
      const auto t_forward = Clock::now();
      report_.phases.data += seconds_between(t_data, t_forward);
      const BatchLoss l = objective_.loss(b);
      const double lv = l.loss.item<double>();
      const auto t_zero = Clock::now();
      report_.phases.forward += seconds_between(t_forward, t_zero);
      if (!std::isfinite(lv)) {
        finish_curves();
        throw Error("training " + net_.kind + ": the loss became " + std::to_string(lv) +
                    " at epoch " + std::to_string(epoch) + ", step " + std::to_string(step + 1) +
                    " of " + std::to_string(steps_per_epoch_) + "; lower lr (now " +
                    std::to_string(o_.lr) + ") or check the data");
      }
      optimizer_.zero_grad();
      const auto t_backward = Clock::now();
      l.loss.backward();
      const auto t_step = Clock::now();
      report_.phases.backward += seconds_between(t_backward, t_step);
      optimizer_.step();
      report_.phases.optimizer += seconds_between(t_zero, t_backward) + seconds_since(t_step);
      const auto bs = b1 - b0;
      report_.step_losses.push_back(lv);
      sums.loss += lv * bs;
      if (l.kl.defined()) sums.kl += l.kl.item<double>() * bs;
      sums.seen += bs;
      ++report_.steps;
      if (o_.max_steps > 0 && report_.steps >= o_.max_steps) break;
    }
    return sums;
  }

  // Saves the checkpoint when `score` is the best so far.
  void keep_if_better(int epoch, double score) {
    const bool lower_is_better = kind_ == Kind::kLn;
    const bool better = report_.best_epoch < 0 ||
                        (lower_is_better ? score < report_.best_score : score > report_.best_score);
    if (!better) return;
    report_.best_epoch = epoch;
    report_.best_score = score;
    auto cfg = meta_;
    cfg["best_epoch"] = std::to_string(epoch);
    cfg[kind_ == Kind::kLn ? "val_error_px" : "val_cll_per_dim"] = fmt(score, 6);
    save_checkpoint(ckpt_, n_, cfg);
  }

  // The epoch's line: "epoch 3/100 loss … kl … val CLL … best …@2, early stop after 4 more
  // without a better one". The remaining time is the progress line's: the pace of the epochs so
  // far times the epochs left to the cap (the whole work; an early stop ends sooner).
  void announce(const EpochRecord& r) {
    const int epoch = r.epoch;
    const int patience_left = o_.patience - (epoch - report_.best_epoch);
    const bool ln = kind_ == Kind::kLn;
    const std::string score_name = ln ? "val err " : "val CLL ";
    const std::string msg = "epoch " + std::to_string(epoch) + "/" + std::to_string(o_.epochs) +
                            " loss " + fmt(r.train_loss) +
                            (kind_ == Kind::kCmp ? " kl " + fmt(r.train_kl) : std::string()) + " " +
                            score_name + fmt(r.val_score) + (ln ? " px" : "") + " best " +
                            fmt(report_.best_score) + "@" + std::to_string(report_.best_epoch) +
                            (epoch < o_.epochs && patience_left < o_.epochs - epoch
                                 ? ", early stop after " + std::to_string(patience_left) +
                                       " more without a better one"
                                 : std::string());
    if (cb_.progress) cb_.progress(epoch, o_.epochs, msg);
    log(msg);
  }

  void drop_lr_on_plateau(int epoch) {
    if (!(o_.lr_drop < 1.0 && epoch - std::max(report_.best_epoch, last_drop_) >= o_.lr_patience)) {
      return;
    }
    lr_ *= o_.lr_drop;
    last_drop_ = epoch;
    for (auto& group : optimizer_.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr_);
    }
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.3g", lr_);
    log(std::string("learning rate now ") + rate + " (no better validation score for " +
        std::to_string(o_.lr_patience) + " epochs)");
  }

  TrainReport finish() {
    report_.seconds = seconds_since(t_start_) + report_.phases.setup;
    report_.examples_per_second = train_seconds_ > 0 ? trained_examples_ / train_seconds_ : 0;
    std::map<std::string, std::string> config;
    load_checkpoint(ckpt_, &config);  // what was written, read back (and checked)
    report_.model.path = ckpt_;
    report_.model.kind = net_.kind;
    report_.model.format_version = kCheckpointVersion;
    report_.model.config = config;
    return report_;
  }

  void finish_curves() {
    write_curves(report_.curve, net_.kind, out_dir_ / "curves.csv", out_dir_ / "curves.png");
  }
  void log(const std::string& m) {
    if (cb_.log) cb_.log(m);
  }

  const Kind kind_;
  const NetConfig& net_;
  Network& n_;
  Objective& objective_;
  const Examples& train_;
  const Examples& val_;
  const TrainOptions& o_;
  const fs::path out_dir_;
  const TrainCallbacks& cb_;
  const std::map<std::string, std::string> meta_;  // kept in the checkpoint and the Model
  torch::optim::Adam optimizer_;
  const fs::path ckpt_;
  double lr_;
  int last_drop_ = 0;  // epoch of the last learning-rate drop
  const std::int64_t steps_per_epoch_;
  std::vector<std::int64_t> order_;
  std::mt19937_64 shuffle_rng_;  // the minibatch order
  Clock::time_point t_start_;
  double train_seconds_ = 0;
  std::int64_t trained_examples_ = 0;
  TrainReport report_;
};

}  // namespace

TrainReport train(NetConfig net, const Examples& train, const Examples& val, const TrainOptions& o,
                  const fs::path& out_dir, const TrainCallbacks& cb) {
  const Kind kind = kind_of(net.kind);
  check_examples(kind, train, "train");
  check_examples(kind, val, "validation");
  if (val.width != train.width || val.height != train.height ||
      val.num_classes != train.num_classes) {
    throw Error("the train and validation splits differ in image size or classes");
  }
  net.width = train.width;
  net.height = train.height;
  net.num_classes = train.num_classes;
  net.weight_dim = kind == Kind::kLn ? 0 : static_cast<int>(train.weights.cols());
  if (kind != Kind::kLn && net.weight_dim == 0) throw Error("the weights have no dimensions");
  if (kind == Kind::kCmp && !(o.train_sigma > 0 && std::isfinite(o.train_sigma))) {
    throw Error("train_sigma must be a positive number, got " + std::to_string(o.train_sigma));
  }
  set_compute_threads(o.threads);
  at::globalContext().setDeterministicAlgorithms(true, false);
  Network n = initialised_network(net, o.seed);
  if (!o.trunk_from.empty()) share_trunk(n, kind, net, o.trunk_from, o.freeze_trunk);
  std::map<std::string, std::string> meta = train.basis;
  if (kind == Kind::kLn) meta["grasp_height"] = grasp_heights(train, net.num_classes);
  const auto t_setup = Clock::now();
  const auto objective = make_objective(kind, n, train, o, net.weight_dim);
  return TrainingLoop(kind, net, n, *objective, train, val, o, out_dir, cb, std::move(meta))
      .run(seconds_since(t_setup));
}

std::string phases_summary(const TrainReport& r) {
  const TrainPhases& p = r.phases;
  const std::pair<const char*, double> parts[] = {
      {"setup", p.setup},         {"data", p.data},             {"forward", p.forward},
      {"backward", p.backward},
      {"optimizer", p.optimizer}, {"validation", p.validation}, {"checkpoint", p.checkpoint}};
  const double total = r.seconds > 0 ? r.seconds : 1;
  std::string s = fmt(r.seconds, 1) + " s:";
  for (const auto& [name, seconds] : parts) {
    s += std::string(s.back() == ':' ? " " : ", ") + name + " " + fmt(100 * seconds / total, 0) + " %";
  }
  return s;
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
