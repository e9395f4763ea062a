// The training loop (minibatch Adam, validation every epoch, the best checkpoint, early stopping,
// the learning-rate drop) and train(); the objectives are in objectives.cpp, the scores in
// evaluation.cpp.
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cmpflow/error.hpp>
#include <initializer_list>
#include <memory>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>

#include "cmpflow/learning/environment.hpp"
#include "data_parallel.hpp"
#include "training_internal.hpp"

namespace cmpflow::learning {
namespace fs = std::filesystem;
using namespace detail;

namespace {

using Clock = std::chrono::steady_clock;

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << std::fixed << v;
  return s.str();
}

void check_examples(Kind kind, const Examples& data, const char* split) {
  if (data.size() == 0) throw Error(std::string("the ") + split + " split is empty");
  if (learns_weights(kind) && data.weights.rows() != data.size()) {
    throw Error(std::string("the ") + split + " split has no weights to train on");
  }
}

// Copies the first convolutions of an LN checkpoint into the context network of `n` (the layers
// the method shares between the localization and the context networks), frozen or not.
void share_trunk(Network& n, Kind kind, const NetConfig& net, const fs::path& from, bool freeze) {
  if (!learns_weights(kind)) {
    throw Error(std::string("trunk_from is for cmp and nn models, not ") + name(kind));
  }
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

// Perception: what the Predictor needs beyond the network — each class's shape and size (the
// object catalogue the perceived target is described with; "-" for a class the split lacks) and
// the table's top, where the neighbours' silhouettes are lifted to.
std::string class_shapes(const Examples& train) {
  std::string shapes;
  for (std::size_t k = 0; k < train.class_shapes.size(); ++k) {
    shapes += (k ? ";" : "") + (train.class_shapes[k].empty() ? "-" : train.class_shapes[k]);
  }
  return shapes;
}
std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
void add_perception_meta(const Examples& train, std::map<std::string, std::string>& meta) {
  meta["class_shapes"] = class_shapes(train);
  meta["table_z"] = exact(train.table_z);
}
// Yaw: the class shapes (k per class at inference) and the crops' geometry the top views were
// made with (view_size = the network's width).
void add_yaw_meta(const Examples& train, std::map<std::string, std::string>& meta) {
  meta["class_shapes"] = class_shapes(train);
  meta["view_size"] = std::to_string(train.width);
  meta["window"] = exact(train.crop.window);
  meta["factor"] = exact(train.crop.factor);
}

// Yaw: both splits hold yaw labels, the validation split some target with a yaw (its score is
// the median error over those), and they were cut with the same crops.
void check_yaw_examples(const Examples& train, const Examples& val, const TrainOptions& o) {
  for (const auto* e : {&train, &val}) {
    if (e->yaw_order.size() != static_cast<std::size_t>(e->size())) {
      throw Error(std::string("the ") + (e == &train ? "train" : "validation") +
                  " split has no yaw labels (make it with make_yaw_examples)");
    }
  }
  if (std::none_of(val.yaw_order.begin(), val.yaw_order.end(), [](int k) { return k > 0; })) {
    throw Error("the validation split has no target with a yaw (all round): nothing to score");
  }
  if (train.width != train.height) throw Error("the yaw's top views must be square");
  if (train.crop.window != val.crop.window) {
    throw Error("the train and validation crops cover different windows (" +
                exact(train.crop.window) + " and " + exact(val.crop.window) + " m)");
  }
  if (o.data_parallel) throw Error("data-parallel training is not available for yaw models");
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
    if (o.data_parallel) reducer_.emplace(n.module().parameters(), *o.comm);
  }

  // setup_seconds: the time the objective took to make (counted as training time).
  TrainReport run(double setup_seconds) {
    t_start_ = Clock::now();
    report_.phases.setup = setup_seconds;
    report_.trunk_cached = objective_.trunk_cached();
    if (report_.trunk_cached) log("the frozen trunk's features: computed once per split");
    train_seconds_ = setup_seconds;
    if (reducer_) announce_data_parallel();
    // The measured work starts here (the data are ready): the progress line's pace starts too.
    if (cb_.progress) cb_.progress(0, o_.epochs, "epoch 1/" + std::to_string(o_.epochs));
    for (int epoch = 1; epoch <= o_.epochs; ++epoch) {
      const auto t_epoch = Clock::now();
      const EpochSums sums = train_epoch(epoch);
      train_seconds_ += seconds_since(t_epoch);
      trained_examples_ += sums.seen;
      const auto t_val = Clock::now();
      const double score = validate();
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
      if (reducer_) {
        data_parallel_step(epoch, step, perm, sums);
        if (o_.max_steps > 0 && report_.steps >= o_.max_steps) break;
        continue;
      }
      if (cb_.stop && cb_.stop()) cancel(epoch);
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
      if (!std::isfinite(lv)) bad_loss(lv, epoch, step);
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

  // Data-parallel: one optimiser step on the global batch `step` of `perm`, this rank computing
  // its shard. The gradients, the objective's statistics, the batch's loss and KL and whether any
  // rank was asked to stop travel in one all-reduce, so that every rank takes the same step (or
  // stops at the same one).
  void data_parallel_step(int epoch, std::int64_t step, const torch::Tensor& perm,
                          EpochSums& sums) {
    const bool stop = cb_.stop && cb_.stop();
    const auto t_data = Clock::now();
    const auto b0 = step * o_.batch, b1 = std::min(train_.size(), b0 + o_.batch);
    const auto [s0, s1] = shard_of(b1 - b0, o_.comm->rank(), o_.comm->size());
    const bool empty = s1 == s0;  // a last batch smaller than the world
    Batch b;
    b.idx = perm.slice(0, b0 + s0, b0 + s1);
    b.global_rows = b1 - b0;
    b.epoch = epoch;
    b.progress = (epoch - 1) + double(step) / steps_per_epoch_;
    if (!empty) {
      b.input = objective_.input(b.idx);
      b.onehot = one_hot(train_.tasks, b.idx, net_.num_classes);
    }
    const auto t_forward = Clock::now();
    report_.phases.data += seconds_between(t_data, t_forward);
    const std::int64_t n_stats = objective_.stats_size();
    auto extra = torch::zeros({n_stats + 3}, torch::kFloat32);  // stats, loss, kl, stop
    BatchLoss l;
    if (!empty) {
      l = objective_.loss(b);
      if (n_stats) extra.narrow(0, 0, n_stats).copy_(l.stats);
      extra[n_stats] = l.loss.item<float>();
      if (l.kl.defined()) extra[n_stats + 1] = l.kl.item<float>();
    }
    extra[n_stats + 2] = stop ? 1.f : 0.f;
    const auto t_zero = Clock::now();
    report_.phases.forward += seconds_between(t_forward, t_zero);
    optimizer_.zero_grad();
    const auto t_backward = Clock::now();
    if (!empty) l.loss.backward();
    const auto t_reduce = Clock::now();
    report_.phases.backward += seconds_between(t_backward, t_reduce);
    const auto summed = reducer_->sum(extra);
    const auto t_step = Clock::now();
    report_.phases.all_reduce += seconds_between(t_reduce, t_step);
    const auto s = summed.accessor<float, 1>();
    if (s[n_stats + 2] > 0) cancel(epoch);
    const double lv = s[n_stats];
    if (!std::isfinite(lv)) bad_loss(lv, epoch, step);
    if (n_stats) objective_.reduced(summed.narrow(0, 0, n_stats), b.global_rows);
    optimizer_.step();
    report_.phases.optimizer += seconds_between(t_zero, t_backward) + seconds_since(t_step);
    const auto bs = b1 - b0;
    report_.step_losses.push_back(lv);
    sums.loss += lv * bs;
    if (kind_ == Kind::kCmp) sums.kl += s[n_stats + 1] * bs;
    sums.seen += bs;
    ++report_.steps;
  }

  // The validation score; data-parallel, rank 0's, with its buffers, on every rank.
  double validate() {
    if (!reducer_) return objective_.validate(val_);
    const double score = o_.comm->rank() == 0 ? objective_.validate(val_) : 0.0;
    return share_from_rank0(score, n_.module(), *o_.comm);
  }

  void announce_data_parallel() {
    const std::int64_t floats = reducer_->floats(objective_.stats_size() + 3);
    report_.world_size = o_.comm->size();
    report_.all_reduce_floats = floats;
    log("data-parallel: " + o_.comm->describe() + ", a shard of each batch of " +
        std::to_string(o_.batch) + "; " + std::to_string(floats) + " floats (" +
        fmt(floats * 4.0 / 1024, 1) + " KiB) all-reduced per step in one buffer");
  }

  [[noreturn]] void cancel(int epoch) {
    finish_curves();
    log("stopped at epoch " + std::to_string(epoch) + "; the best checkpoint (epoch " +
        std::to_string(report_.best_epoch) + ") is kept at " + ckpt_.string());
    throw Cancelled();
  }

  [[noreturn]] void bad_loss(double lv, int epoch, std::int64_t step) {
    finish_curves();
    throw Error("training " + net_.kind + ": the loss became " + std::to_string(lv) + " at epoch " +
                std::to_string(epoch) + ", step " + std::to_string(step + 1) + " of " +
                std::to_string(steps_per_epoch_) + "; lower lr (now " + std::to_string(o_.lr) +
                ") or check the data");
  }

  // Saves the checkpoint when `score` is the best so far.
  void keep_if_better(int epoch, double score) {
    const bool lower_is_better = !learns_weights(kind_);
    const bool better = report_.best_epoch < 0 ||
                        (lower_is_better ? score < report_.best_score : score > report_.best_score);
    if (!better) return;
    report_.best_epoch = epoch;
    report_.best_score = score;
    auto cfg = meta_;
    cfg["best_epoch"] = std::to_string(epoch);
    cfg[score_entry(kind_)] = fmt(score, 6);
    save_checkpoint(ckpt_, n_, cfg);
  }

  // The epoch's line: "epoch 3/100 loss … kl … val CLL … best …@2, early stop after 4 more
  // without a better one". The remaining time is the progress line's: the pace of the epochs so
  // far times the epochs left to the cap (the whole work; an early stop ends sooner).
  void announce(const EpochRecord& r) {
    const int epoch = r.epoch;
    const int patience_left = o_.patience - (epoch - report_.best_epoch);
    const bool ln = kind_ == Kind::kLn, yaw = kind_ == Kind::kYaw;
    const std::string score_name = ln                           ? "val err "
                                   : yaw                        ? "val yaw err "
                                   : kind_ == Kind::kPerception ? "val loss "
                                                                : "val CLL ";
    const std::string msg =
        "epoch " + std::to_string(epoch) + "/" + std::to_string(o_.epochs) + " loss " +
        fmt(r.train_loss) + (kind_ == Kind::kCmp ? " kl " + fmt(r.train_kl) : std::string()) + " " +
        score_name + fmt(r.val_score) +
        (ln    ? " px"
         : yaw ? " deg"
               : "") +
        " best " + fmt(report_.best_score) + "@" + std::to_string(report_.best_epoch) +
        (epoch < o_.epochs && patience_left < o_.epochs - epoch
             ? ", early stop after " + std::to_string(patience_left) + " more without a better one"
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
    if (reducer_ && report_.steps > 0) {
      const TrainPhases& p = report_.phases;
      const double steps = p.data + p.forward + p.backward + p.all_reduce + p.optimizer;
      log("data-parallel: the all-reduce took " +
          fmt(100 * p.all_reduce / std::max(steps, 1e-12), 1) + " % of the steps' time (" +
          fmt(1e3 * p.all_reduce / report_.steps, 2) + " ms of " +
          fmt(1e3 * steps / report_.steps, 2) + " ms per step over " +
          std::to_string(report_.steps) + " steps, waiting for the other ranks included)");
      log("data-parallel: the model is the same on all " + std::to_string(o_.comm->size()) +
          " ranks (digest " + same_model_everywhere(n_.module(), *o_.comm) + ")");
    }
    report_.examples = trained_examples_;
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
  std::mt19937_64 shuffle_rng_;               // the minibatch order
  std::optional<GradientAllReduce> reducer_;  // data-parallel only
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
  net.weight_dim = learns_weights(kind) ? static_cast<int>(train.weights.cols()) : 0;
  if (learns_weights(kind) && net.weight_dim == 0) throw Error("the weights have no dimensions");
  if (kind == Kind::kPerception &&
      train.yaw_order.size() != static_cast<std::size_t>(train.size())) {
    throw Error("the train split has no perception labels (load it with space \"perception\")");
  }
  if (kind == Kind::kYaw) check_yaw_examples(train, val, o);
  if (kind == Kind::kCmp && !(o.train_sigma > 0 && std::isfinite(o.train_sigma))) {
    throw Error("train_sigma must be a positive number, got " + std::to_string(o.train_sigma));
  }
  if (o.data_parallel && o.comm == nullptr) {
    throw Error("data-parallel training needs a communicator (TrainOptions::comm)");
  }
  set_compute_threads(o.threads);
  at::globalContext().setDeterministicAlgorithms(true, false);
  Network n = make_network(net, o.seed);
  if (!o.trunk_from.empty()) share_trunk(n, kind, net, o.trunk_from, o.freeze_trunk);
  std::map<std::string, std::string> meta = train.basis;
  if (kind == Kind::kLn || kind == Kind::kPerception) {
    meta["grasp_height"] = grasp_heights(train, net.num_classes);
  }
  if (kind == Kind::kPerception) add_perception_meta(train, meta);
  if (kind == Kind::kYaw) add_yaw_meta(train, meta);
  const auto t_setup = Clock::now();
  const auto objective = make_objective(kind, n, train, o, net.weight_dim);
  return TrainingLoop(kind, net, n, *objective, train, val, o, out_dir, cb, std::move(meta))
      .run(seconds_since(t_setup));
}

std::string phases_summary(const TrainReport& r) {
  const TrainPhases& p = r.phases;
  const std::pair<const char*, double> parts[] = {
      {"setup", p.setup},           {"data", p.data},
      {"forward", p.forward},       {"backward", p.backward},
      {"optimizer", p.optimizer},   {"validation", p.validation},
      {"checkpoint", p.checkpoint}, {"all-reduce", p.all_reduce}};
  const double total = r.seconds > 0 ? r.seconds : 1;
  std::string s = fmt(r.seconds, 1) + " s:";
  for (const auto& [name, seconds] : parts) {
    if (r.world_size == 0 && name == std::string("all-reduce")) continue;
    s += std::string(s.back() == ':' ? " " : ", ") + name + " " + fmt(100 * seconds / total, 0) +
         " %";
  }
  return s;
}

}  // namespace cmpflow::learning
