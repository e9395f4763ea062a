// The objectives: what each kind of model is trained to minimise (CMP: the negative ELBO with
// the GSNN term; NN: the MSE; LN: the box mask's BCE and the soft-argmax error), and how each is
// validated; Yaw: the squared error of (cos kθ, sin kθ).
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <numeric>
#include <optional>
#include <random>

#include "training_internal.hpp"

namespace cmpflow::learning::detail {

Kind kind_of(const std::string& kind) {
  if (kind == "cmp") return Kind::kCmp;
  if (kind == "nn") return Kind::kNn;
  if (kind == "ln") return Kind::kLn;
  if (kind == "perception") return Kind::kPerception;
  if (kind == "yaw") return Kind::kYaw;
  throw Error("unknown model kind '" + kind + "'; expected one of: cmp, nn, ln, perception, yaw");
}

const char* name(Kind kind) {
  switch (kind) {
    case Kind::kCmp:
      return "cmp";
    case Kind::kNn:
      return "nn";
    case Kind::kPerception:
      return "perception";
    case Kind::kYaw:
      return "yaw";
    case Kind::kLn:
      break;
  }
  return "ln";
}

namespace {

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
    const auto eps = b.global_rows ? sample_normal(b, q.mean.size(1), o_.seed, kPosteriorNoise)
                                   : torch::randn(q.mean.sizes(), gen_, q.mean.options());
    const auto z = q.mean + (0.5 * q.logvar).exp() * eps;
    const auto dec = n_.cmp->decode(h, z);
    BatchLoss out;
    if (b.global_rows) {
      out.stats = (w - dec).pow(2).sum(0).detach();  // the σ is set from the whole batch's
    } else {
      track_decoder_sigma(w, dec);
    }
    // In the loss the decoder σ is one fixed train_sigma for every dimension (docs/learning.md,
    // "Posterior collapse"); the tracked maximum-likelihood σ is the likelihoods'.
    const auto logvar = torch::full_like(dec, 2.0 * std::log(o_.train_sigma));
    const auto nll = -gaussian_log_density(w, dec, logvar);
    torch::Tensor kl = gaussian_kl(q, n_.cmp->prior(h));
    const double beta = o_.kl_warmup > 0 ? std::min(1.0, b.progress / o_.kl_warmup) : 1.0;
    torch::Tensor loss = batch_mean(nll + beta * kl, b) / weight_dim_;
    if (o_.gsnn_weight > 0) {
      const Gaussian p = n_.cmp->prior(h);
      const auto eps_p = b.global_rows ? sample_normal(b, p.mean.size(1), o_.seed, kPriorNoise)
                                       : torch::randn(p.mean.sizes(), gen_, p.mean.options());
      const auto dec_p = n_.cmp->decode(h, p.mean + (0.5 * p.logvar).exp() * eps_p);
      const auto nll_p = -gaussian_log_density(w, dec_p, logvar);
      loss = (1.0 - o_.gsnn_weight) * loss + o_.gsnn_weight * batch_mean(nll_p, b) / weight_dim_;
    }
    out.loss = loss;
    out.kl = batch_mean(kl, b) / weight_dim_;
    return out;
  }

  std::int64_t stats_size() const override { return w_train_.size(1); }
  void reduced(const torch::Tensor& stats, std::int64_t rows) override {
    set_decoder_sigma((stats / static_cast<double>(rows)).clamp_min(1e-6));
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
    set_decoder_sigma((w - dec).pow(2).mean(0).detach().clamp_min(1e-6));
  }
  // sq: the batch's mean squared residual per dimension.
  void set_decoder_sigma(const torch::Tensor& sq) {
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
  at::Generator gen_;  // the reparameterisation noise (one process)
  // Data-parallel: the streams of sample_normal.
  static constexpr std::uint64_t kPosteriorNoise = 1, kPriorNoise = 2;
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
    return {batch_mean((train_.nn_weights(b.input, b.onehot) - w).pow(2), b), {}, {}};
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
    auto bce = F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(pos_weight_);
    torch::Tensor loss = b.global_rows
                             ? batch_mean(F::binary_cross_entropy_with_logits(
                                              logits, target, bce.reduction(torch::kNone)),
                                          b)
                             : F::binary_cross_entropy_with_logits(logits, target, bce);
    if (coord_weight_ > 0) {
      const auto loc = n_.ln->locate(logits);
      loss = loss +
             coord_weight_ * batch_mean((loc - centres_.index_select(0, b.idx)).pow(2).sum(1), b);
    }
    return {loss, {}, {}};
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

// Perception: the LN's terms on the objectness map, plus yaw_weight times the squared error of the
// attended (cos kθ, sin kθ) where the target has a yaw (k > 0), plus the neighbours' per-pixel BCE
// against their silhouettes (positives weighted by their rarity).
class PerceptionObjective : public Objective {
 public:
  PerceptionObjective(Network& n, const Examples& train, const TrainOptions& o)
      : n_(n), train_(train), o_(o), labels_(labels(train)) {}

  torch::Tensor input(const torch::Tensor& idx) override { return image_batch(train_, idx); }

  BatchLoss loss(const Batch& b) override {
    return {loss_of(n_.perception->forward(b.input, b.onehot), labels_, b.idx), {}, {}};
  }

  double validate(const Examples& val) override {
    if (!val_labels_) val_labels_ = labels(val);
    torch::NoGradGuard no_grad;
    double sum = 0;
    for (std::int64_t i = 0; i < val.size(); i += kEvalBatch) {
      const auto idx = range_index(i, std::min(val.size(), i + kEvalBatch));
      const auto maps =
          n_.perception->forward(image_batch(val, idx), one_hot(val.tasks, idx, val.num_classes));
      sum += loss_of(maps, *val_labels_, idx).item<double>() * idx.size(0);
    }
    return sum / static_cast<double>(val.size());
  }

 private:
  struct Labels {
    torch::Tensor masks, centres, pos_weight, yaw, has_yaw, neighbours, neighbour_weight;
  };

  static Labels labels(const Examples& e) {
    Labels l;
    auto maps = [&](const std::vector<std::uint8_t>& v) {
      return torch::from_blob(const_cast<std::uint8_t*>(v.data()), {e.size(), 1, e.height, e.width},
                              torch::kUInt8)
          .to(torch::kFloat32)
          .div_(255.0);
    };
    auto rarity = [](const torch::Tensor& m) {
      const double p = m.mean().item<double>();
      return torch::full({1}, std::clamp((1.0 - p) / std::max(p, 1e-6), 1.0, 100.0));
    };
    l.masks = maps(e.masks);
    l.neighbours = maps(e.neighbour_masks);
    l.pos_weight = rarity(l.masks);
    l.neighbour_weight = rarity(l.neighbours);
    l.centres = goal_coordinates(e);
    l.yaw = weights_tensor(e.yaw_labels);
    std::vector<float> has(e.yaw_order.size());
    for (std::size_t i = 0; i < has.size(); ++i) has[i] = e.yaw_order[i] > 0 ? 1.f : 0.f;
    l.has_yaw = torch::tensor(has, torch::kFloat32);
    return l;
  }

  torch::Tensor loss_of(const torch::Tensor& maps, const Labels& l, const torch::Tensor& idx) {
    namespace F = torch::nn::functional;
    auto bce = [](const torch::Tensor& logits, const torch::Tensor& target,
                  const torch::Tensor& weight) {
      return F::binary_cross_entropy_with_logits(
          logits, target, F::BinaryCrossEntropyWithLogitsFuncOptions().pos_weight(weight));
    };
    torch::Tensor loss =
        bce(maps.narrow(1, 0, 1), l.masks.index_select(0, idx), l.pos_weight) +
        bce(maps.narrow(1, 3, 1), l.neighbours.index_select(0, idx), l.neighbour_weight);
    if (o_.coord_weight > 0) {
      const auto loc = n_.perception->locate(maps);
      loss = loss + o_.coord_weight * (loc - l.centres.index_select(0, idx)).pow(2).sum(1).mean();
    }
    const auto has = l.has_yaw.index_select(0, idx);
    const auto err = (PerceptionNetImpl::yaw(maps) - l.yaw.index_select(0, idx)).pow(2).sum(1);
    return loss + o_.yaw_weight * (err * has).sum() / has.sum().clamp_min(1.0);
  }

  Network& n_;
  const Examples& train_;
  const TrainOptions& o_;
  Labels labels_;
  std::optional<Labels> val_labels_;
};

// Yaw: the squared distance of the predicted (cos kθ, sin kθ) to the label, averaged over the
// batch's rows whose target has a yaw (k > 0; a round target's rows weigh nothing); validated by
// the median yaw error in degrees. The views may be augmented by the symmetries of the square
// that the top view is (TrainOptions::augment).
class YawObjective : public Objective {
 public:
  YawObjective(Network& n, const Examples& train, const TrainOptions& o)
      : n_(n),
        train_(train),
        labels_(weights_tensor(train.yaw_labels)),
        has_(has_yaw(train)),
        augment_(o.augment),
        rng_(o.seed ^ 0x9e3779b97f4a7c15ULL) {}

  // The views of rows `idx`; with augment, each mirrored and turned at random (the batch's
  // labels, turned with them, are kept for loss()).
  torch::Tensor input(const torch::Tensor& idx) override {
    auto views = image_batch(train_, idx);
    if (!augment_) return views;
    const auto rows = idx.contiguous();
    const auto* p = rows.data_ptr<std::int64_t>();
    batch_labels_ = torch::empty({rows.numel(), 2}, torch::kFloat32);
    auto labels = batch_labels_.accessor<float, 2>();
    for (std::int64_t i = 0; i < rows.numel(); ++i) {
      const bool mirror = (rng_() & 1U) != 0;
      const int turns = static_cast<int>(rng_() % 4);
      auto v = views[i];
      if (mirror) v = v.flip({2});                        // the columns: y -> -y, so θ -> -θ
      if (turns > 0) v = torch::rot90(v, turns, {1, 2});  // counter-clockwise: θ -> θ + 90°·turns
      if (mirror || turns > 0) views[i].copy_(v);
      // The label's angle kθ, mirrored then turned.
      const double a = std::atan2(train_.yaw_labels(p[i], 1), train_.yaw_labels(p[i], 0));
      const double b = (mirror ? -a : a) + train_.yaw_order[p[i]] * turns * 0.5 * M_PI;
      labels[i][0] = static_cast<float>(std::cos(b));
      labels[i][1] = static_cast<float>(std::sin(b));
    }
    return views;
  }

  BatchLoss loss(const Batch& b) override {
    const auto target = augment_ ? batch_labels_ : labels_.index_select(0, b.idx);
    const auto err = (n_.yaw->forward(b.input, b.onehot) - target).pow(2).sum(1);
    const auto has = has_.index_select(0, b.idx);
    return {(err * has).sum() / has.sum().clamp_min(1.0), {}, {}};
  }

  double validate(const Examples& val) override { return median_finite(yaw_errors(n_, val)); }

 private:
  static torch::Tensor has_yaw(const Examples& e) {
    std::vector<float> has(e.yaw_order.size());
    for (std::size_t i = 0; i < has.size(); ++i) has[i] = e.yaw_order[i] > 0 ? 1.f : 0.f;
    return torch::tensor(has, torch::kFloat32);
  }

  Network& n_;
  const Examples& train_;
  torch::Tensor labels_, has_;
  bool augment_;
  std::mt19937_64 rng_;         // augment: the mirrors and turns
  torch::Tensor batch_labels_;  // augment: the labels of the last input() batch
};

}  // namespace

std::unique_ptr<Objective> make_objective(Kind kind, Network& n, const Examples& train,
                                          const TrainOptions& o, int weight_dim) {
  switch (kind) {
    case Kind::kCmp:
      return std::make_unique<CmpObjective>(n, train, normalise_train_weights(n, train, weight_dim),
                                            o, weight_dim);
    case Kind::kNn:
      return std::make_unique<NnObjective>(n, train, normalise_train_weights(n, train, weight_dim),
                                           o, weight_dim);
    case Kind::kPerception:
      return std::make_unique<PerceptionObjective>(n, train, o);
    case Kind::kYaw:
      return std::make_unique<YawObjective>(n, train, o);
    case Kind::kLn:
      break;
  }
  return std::make_unique<LnObjective>(n, train, o.coord_weight);
}

}  // namespace cmpflow::learning::detail
