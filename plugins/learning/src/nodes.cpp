// The learning plugin's nodes: train CMP / NN / LN, evaluate CLL and localization, sample
// weights, localize goals. Torch stays in the library behind learning.hpp.
#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/model.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/weights.hpp>

#include "cmpflow/learning/environment.hpp"
#include "cmpflow/learning/learning.hpp"
#include "node_support.hpp"

namespace cmpflow::learning {

TrainCallbacks training_callbacks(Context& ctx) {
  TrainCallbacks cb;
  cb.progress = [&ctx](double d, double t, const std::string& m) { ctx.progress(d, t, m); };
  cb.log = [&ctx](const std::string& m) { ctx.log(m); };
  cb.stop = [&ctx] { return ctx.stop_requested(); };
  return cb;
}

namespace {

using common::Dataset;
using common::Model;

enum class Prior { kLearned, kStandardNormal };

// A training node's settings: the network's shape and the training options are the library's
// own structs (their defaults are the params' defaults); the rest is the node's.
struct WeightTrainingOptions {  // learning.TrainCMP, learning.TrainNN
  int image_size = 64;
  std::string val_split = "val";
  common::Space space = common::Space::kPosition;
  Prior prior = Prior::kLearned;
  NetConfig net;
  TrainOptions train;
};

struct LnTrainingOptions {  // learning.TrainLN
  int image_size = 64;
  std::string val_split = "val";
  NetConfig net;
  TrainOptions train = [] {
    TrainOptions o;
    o.epochs = 40;
    return o;
  }();
};

// Params every training node shares.
template <class O>
Contract& training_params(Contract& c) {
  const auto train = [](auto member) { return field(&O::train, member); };
  return c
      .param("image_size", &O::image_size, 16, 512, "network input width in pixels (aspect kept)")
      .param("channels", field(&O::net, &NetConfig::channels), 4, 256,
             "feature maps of every convolution")
      .param("epochs", train(&TrainOptions::epochs), 1, 100000, "maximum epochs")
      .param("batch", train(&TrainOptions::batch), 1, 4096, "minibatch size")
      .param("lr", train(&TrainOptions::lr), 1e-7, 1.0, "Adam learning rate")
      .param("weight_decay", train(&TrainOptions::weight_decay), 0.0, 1.0, "Adam weight decay")
      .param("patience", train(&TrainOptions::patience), 1, 100000,
             "early stopping: epochs without a better validation score")
      .param("lr_drop", train(&TrainOptions::lr_drop), 1e-3, 1.0,
             "multiply the learning rate by this after lr_patience epochs without a better "
             "validation score (1: constant)")
      .param("lr_patience", train(&TrainOptions::lr_patience), 1, 100000,
             "epochs on a plateau before a learning-rate drop")
      .param("val_split", &O::val_split, "split validated on every epoch")
      .param("replicate", train(&TrainOptions::replicate), 0, 1000000,
             "which training of several on the same data (0: the node's seed; n: that seed mixed "
             "with n)")
      .own_thread()
      .depends_on_threads();
}

// TrainCMP, TrainNN, TrainLN: one model trained over every rank of a run (docs/learning.md,
// "Data-parallel training"); off, the node runs on one rank as any other.
template <class O>
Contract& data_parallel_param(Contract& c) {
  return c
      .param("data_parallel", field(&O::train, &TrainOptions::data_parallel),
             "in a run over several ranks, train on all of them: each computes a shard of every "
             "batch, the gradients are summed (the same batch and learning rate as one process)")
      .data_parallel([](const Params& p) { return p.get_bool("data_parallel"); });
}

// What the two weight models (TrainCMP, TrainNN) share: the weight space and the context
// network's options.
Contract& context_params(Contract& c) {
  using O = WeightTrainingOptions;
  const auto net = [](auto member) { return field(&O::net, member); };
  return c
      .param("space", &O::space,
             {{"position", common::Space::kPosition}, {"force", common::Space::kForce}},
             "which weights are learned")
      .param("spatial_softmax", net(&NetConfig::spatial_softmax),
             "spatial soft-argmax features (false: flattened feature map, the ablation '- SAS')")
      .param("hidden", net(&NetConfig::hidden), 8, 4096, "width of the MLP layers")
      .optional_input("trunk", "Model", Port::kValue,
                      "a localization network (learning.TrainLN) whose first convolutions "
                      "initialise the context network's (the layers the method shares)")
      .param("freeze_trunk", field(&O::train, &TrainOptions::freeze_trunk),
             "with a trunk input: keep those layers fixed")
      .param("sas_temperature", net(&NetConfig::sas_temperature), 1e-4, 100.0,
             "initial temperature of the context network's soft-argmax (learned)")
      .param("task_fusion", net(&NetConfig::task_fusion), {"early", "late"},
             "the task also tiled into the convolutions after the trunk (early), or only "
             "concatenated to the image features before the MLP (late, the paper's)");
}

// Trains `net` on the dataset input's train split (space: the weights', "" for ln).
void run_training(Context& ctx, const NetConfig& net, TrainOptions o, int image_size,
                  const std::string& val_split, const std::string& space) {
  const Dataset& d = ctx.in<Dataset>("dataset");
  const Examples train = load_examples(d, "train", image_size, space);
  const Examples val = load_examples(d, val_split, image_size, space);
  o.threads = ctx.threads();
  o.seed = training_seed(ctx, o.replicate);
  if (ctx.has_input("trunk")) o.trunk_from = ctx.in<Model>("trunk").path;
  if (o.data_parallel) o.comm = &ctx.communicator();
  ctx.log("training " + net.kind + " on " + d.summary() + ", " + std::to_string(o.threads) +
          " threads");
  TrainReport r = learning::train(net, train, val, o, ctx.artifacts_dir(), training_callbacks(ctx));
  ctx.log("best epoch " + std::to_string(r.best_epoch) + " of " + std::to_string(r.curve.size()) +
          ", " + std::to_string(r.examples_per_second) + " demonstrations/s; " + r.model.summary());
  ctx.log("time: " + phases_summary(r));
  ctx.out<Model>("model", r.model);
}

void run_weight_training(Context& ctx, const std::string& kind) {
  auto opt = ctx.options<WeightTrainingOptions>();
  opt.net.kind = kind;
  opt.net.learned_prior = opt.prior == Prior::kLearned;
  run_training(ctx, opt.net, opt.train, opt.image_size, opt.val_split,
               common::to_string(opt.space));
}

// ---------------------------------------------------------------------------------------------
class TrainCMP : public Node {
 public:
  static Contract contract() {
    using O = WeightTrainingOptions;
    Contract c("learning.TrainCMP",
               "Train the CMP conditional VAE p(w | c, t) on a dataset's train split (negative "
               "ELBO, Adam, early stopping on the validation CLL, best checkpoint kept)");
    c.input("dataset", "Dataset", Port::kValue, "demonstrations with images and fitted weights")
        .output("model", "Model", Port::kValue, "the best checkpoint (kind cmp)")
        .param("latent", field(&O::net, &NetConfig::latent), 1, 256, "dimension of z")
        .param("prior", &O::prior,
               {{"learned", Prior::kLearned}, {"standard_normal", Prior::kStandardNormal}},
               "p(z | c, t) from the prior network, or fixed to N(0, I)")
        .param("val_samples", field(&O::train, &TrainOptions::val_samples), 1, 10000,
               "importance samples per validation demonstration")
        .param("kl_warmup", field(&O::train, &TrainOptions::kl_warmup), 0, 10000,
               "epochs over which the KL weight rises to 1")
        .param("gsnn_weight", field(&O::train, &TrainOptions::gsnn_weight), 0.0, 1.0,
               "weight of the GSNN term of Sohn et al. 2015's hybrid objective (w "
               "reconstructed from a prior sample too); 0: the ELBO alone")
        .version(1);
    return data_parallel_param<O>(training_params<O>(context_params(c)));
  }

  void process(Context& ctx) override { run_weight_training(ctx, "cmp"); }
};

class TrainNN : public Node {
 public:
  static Contract contract() {
    Contract c("learning.TrainNN",
               "Train the NN baseline: the context network regresses w (MSE); its Gaussian's σ "
               "per dimension is fitted on the validation split");
    c.input("dataset", "Dataset", Port::kValue, "demonstrations with images and fitted weights")
        .output("model", "Model", Port::kValue, "the best checkpoint (kind nn)")
        .version(1);
    return data_parallel_param<WeightTrainingOptions>(
        training_params<WeightTrainingOptions>(context_params(c)));
  }

  void process(Context& ctx) override { run_weight_training(ctx, "nn"); }
};

class TrainLN : public Node {
 public:
  static Contract contract() {
    Contract c("learning.TrainLN",
               "Train the localization network: a task-conditioned objectness map (per-pixel BCE "
               "against the target's box mask) whose spatial soft-argmax is the goal pixel");
    c.input("dataset", "Dataset", Port::kValue, "demonstrations with images and target boxes")
        .output("model", "Model", Port::kValue, "the best checkpoint (kind ln)")
        .param("coord_weight", field(&LnTrainingOptions::train, &TrainOptions::coord_weight), 0.0,
               10000.0,
               "weight of the squared soft-argmax error to the grasp point's pixel "
               "([-1, 1] units; at 1 the box's BCE outweighs a 3-px error, "
               "docs/learning.md)")
        .version(2);
    return data_parallel_param<LnTrainingOptions>(training_params<LnTrainingOptions>(c));
  }

  void process(Context& ctx) override {
    auto opt = ctx.options<LnTrainingOptions>();
    opt.net.kind = "ln";
    run_training(ctx, opt.net, opt.train, opt.image_size, opt.val_split, "");
  }
};

class TrainPerception : public Node {
 public:
  static Contract contract() {
    Contract c("learning.TrainPerception",
               "Train the grasp perception: the LN's task-conditioned maps plus the target's yaw "
               "modulo its symmetry and the neighbours' silhouettes, from the datasets' scenes");
    c.input("dataset", "Dataset", Port::kValue, "demonstrations with images and their scenes")
        .output("model", "Model", Port::kValue, "the best checkpoint (kind perception)")
        .param("coord_weight", field(&LnTrainingOptions::train, &TrainOptions::coord_weight), 0.0,
               10000.0, "weight of the squared soft-argmax error to the grasp point's pixel")
        .param("yaw_weight", field(&LnTrainingOptions::train, &TrainOptions::yaw_weight), 0.0,
               10000.0, "weight of the yaw term (squared error of (cos kθ, sin kθ))")
        .version(1);
    return training_params<LnTrainingOptions>(c);
  }

  void process(Context& ctx) override {
    auto opt = ctx.options<LnTrainingOptions>();
    opt.net.kind = "perception";
    run_training(ctx, opt.net, opt.train, opt.image_size, opt.val_split, "perception");
  }
};

// ---------------------------------------------------------------------------------------------
// Evaluation: the numbers here; the nodes that make Tables of them are in eval_nodes.cpp.
int image_width_of(const Model& m) {
  try {
    return std::stoi(m.get("width"));
  } catch (const std::invalid_argument&) {
    throw Error("model " + m.path.string() + " has a malformed width '" + m.get("width") + "'");
  }
}

}  // namespace

CllSummary run_cll(Context& ctx, const CllOptions& opt) {
  const Model& m = ctx.in<Model>("model");
  const Dataset& d = ctx.in<Dataset>("dataset");
  if (m.kind != "cmp" && m.kind != "nn") {
    throw Error("this node scores cmp or nn models; got a '" + m.kind +
                "' model (use learning.EvaluateLocalization for ln)");
  }
  CllSummary s;
  s.split = opt.split;
  const Examples data = load_examples(d, s.split, image_width_of(m), m.get("space"));
  s.samples = m.kind == "cmp" ? opt.samples : 1;
  ctx.progress(0, 1, "scoring " + std::to_string(data.size()) + " demonstrations");
  const CllResult r = evaluate_cll(m, data, s.samples, ctx.seed(), ctx.threads());
  if (!std::isfinite(r.mean) || !std::isfinite(r.stderr_)) {  // a result, never a NaN
    std::size_t bad = 0;
    for (double v : r.per_demo) bad += std::isfinite(v) ? 0 : 1;
    throw Error("the CLL is " + std::to_string(r.mean) + " (" + std::to_string(bad) + " of " +
                std::to_string(r.per_demo.size()) +
                " demonstrations scored non-finite): the model or the split is broken");
  }
  s.mean = r.mean;
  s.stderr_ = r.stderr_;
  s.mean_per_dim = r.mean_per_dim;
  s.stderr_per_dim = r.stderr_per_dim;
  s.dims = r.dims;
  s.per_demo = r.per_demo;
  s.tasks = data.tasks;
  s.dataset = d.object_set + "-" + std::to_string(d.count("train"));
  s.space = m.get("space");
  s.kind = m.kind;
  const auto lp = m.config.find("learned_prior");
  s.learned_prior = lp == m.config.end() || lp->second == "true";
  const auto sas = m.config.find("spatial_softmax");
  s.spatial_softmax = sas == m.config.end() || sas->second == "true";
  ctx.progress(1, 1, "CLL per dim " + std::to_string(s.mean_per_dim));
  return s;
}

LocalizationSummary run_localization(Context& ctx, const LocalizationOptions& opt) {
  const Model& m = ctx.in<Model>("model");
  const Dataset& d = ctx.in<Dataset>("dataset");
  LocalizationSummary s;
  s.split = opt.split;
  const common::DatasetSplit split = common::read_split(d.path, s.split);
  const common::Camera camera =
      split.scenes.empty() ? common::Camera{} : split.scenes.front().camera;
  const Examples data = make_examples(split, camera, d.num_classes, image_width_of(m), "");
  set_compute_threads(ctx.threads());
  const LocalizationResult all = evaluate_localization(m, data);
  auto stats = [](const LocalizationResult& r) {
    return LocalizationStats{r.error_m.size(), r.mean_cm,  r.stderr_cm, r.median_cm,
                             r.p90_cm,         r.over_2cm, r.mean_px};
  };
  s.all = stats(all);
  s.dataset = d.object_set + "-" + std::to_string(d.count("train"));
  if (opt.by_class) {
    std::vector<LocalizationResult> per(d.num_classes);
    std::vector<std::string> names(d.num_classes);
    for (std::int64_t i = 0; i < data.size(); ++i) {
      const int k = data.tasks[i];
      per[k].error_m.push_back(all.error_m[i]);
      per[k].error_px.push_back(all.error_px[i]);
      if (names[k].empty() && i < static_cast<std::int64_t>(split.scenes.size())) {
        const common::SceneObject* o = split.scenes[i].find_class(k);
        if (o != nullptr) names[k] = o->class_name;
      }
    }
    for (int k = 0; k < d.num_classes; ++k) {
      if (per[k].error_m.empty()) continue;
      summarise_localization(per[k]);
      s.classes.emplace_back(names[k].empty() ? "class " + std::to_string(k) : names[k],
                             stats(per[k]));
    }
  }
  return s;
}

namespace {

// The inference nodes' intra-op threads, set on whichever pool thread runs a tick: torch's thread
// count is per OpenMP thread and a new thread starts from the last count any node set, so a tick
// that did not set its own would compute with whatever ran before it (and round differently).
constexpr int kInferenceThreads = 1;

enum class Draw { kSample, kMean };
struct SampleOptions {
  Draw mode = Draw::kSample;
};

class SampleWeights : public Node {
 public:
  static Contract contract() {
    return Contract("learning.SampleWeights",
                    "Weights for an image and a task from a CMP (z from the prior, or its mean) "
                    "or NN model; one draw per tick, seeded by the tick")
        .input("image", "Image", Port::kStream, "the scene image")
        .input("task", "Task", Port::kStream, "the target")
        .input("model", "Model", Port::kValue, "a cmp or nn model (side input)")
        .output("weights", "Weights", Port::kStream, "w in the model's space, with its basis")
        .param("mode", &SampleOptions::mode, {{"sample", Draw::kSample}, {"mean", Draw::kMean}},
               "z ~ p(z | c, t), or z = its mean (cmp; nn always predicts its mean)")
        .reentrant()
        .version(1);
  }

  void open(Context& ctx) override {
    const Model& m = ctx.in<Model>("model");
    if (m.kind != "cmp" && m.kind != "nn") {
      throw Error("needs a cmp or nn model; got a '" + m.kind + "' model");
    }
    predictor_ = Predictor::load(m);
    mean_ = ctx.options<SampleOptions>().mode == Draw::kMean;
    template_ = model_weights(m);
  }

  void process(Context& ctx) override {
    const auto& image = ctx.in<common::Image>("image");
    const auto& task = ctx.in<common::Task>("task");
    check_task(task, predictor_->config());
    set_compute_threads(kInferenceThreads);
    const Eigen::MatrixXd w =
        predictor_->sample({image.rgb}, {task.target_class}, 1, mean_, ctx.seed());
    common::Weights out = template_;
    out.w = w.row(0).transpose();
    ctx.out<common::Weights>("weights", std::move(out));
  }

 private:
  std::shared_ptr<const Predictor> predictor_;
  bool mean_ = false;
  common::Weights template_;  // the model's basis, space and gains; w filled per draw
};

class Localize : public Node {
 public:
  static Contract contract() {
    return Contract("learning.Localize",
                    "The goal from the localization network: soft-argmax pixel of the objectness "
                    "map, lifted through the image's camera to the class's grasp height")
        .input("image", "Image", Port::kStream, "the scene image (with its camera)")
        .input("task", "Task", Port::kStream, "the target")
        .input("model", "Model", Port::kValue, "an ln model (side input)")
        .output("goal", "Goal", Port::kStream,
                "grasp point in the base frame (source: "
                "localization)")
        .reentrant()
        .version(1);
  }

  void open(Context& ctx) override { predictor_ = Predictor::load(ctx.in<Model>("model"), "ln"); }

  void process(Context& ctx) override {
    const auto& image = ctx.in<common::Image>("image");
    const auto& task = ctx.in<common::Task>("task");
    check_task(task, predictor_->config());
    set_compute_threads(kInferenceThreads);
    common::Goal g;
    g.position = predictor_->localize(image.rgb, image.camera, task.target_class);
    g.source = common::GoalSource::kLocalization;
    ctx.out<common::Goal>("goal", std::move(g));
  }

 private:
  std::shared_ptr<const Predictor> predictor_;
};

class Perceive : public Node {
 public:
  static Contract contract() {
    return Contract("learning.Perceive",
                    "What the image shows for the task (learning.TrainPerception's model): the "
                    "target's place, yaw modulo its symmetry and grasp point, the neighbours' "
                    "footprints on the table — the actor's perception, from the image alone")
        .input("image", "Image", Port::kStream, "the scene image (with its camera)")
        .input("task", "Task", Port::kStream, "the target")
        .input("model", "Model", Port::kValue, "a perception model (side input)")
        .output("perception", "Perception", Port::kStream,
                "the target and its neighbours (found = false when the target is not seen)")
        .reentrant()
        .version(1);
  }

  void open(Context& ctx) override {
    predictor_ = Predictor::load(ctx.in<Model>("model"), "perception");
  }

  void process(Context& ctx) override {
    const auto& image = ctx.in<common::Image>("image");
    const auto& task = ctx.in<common::Task>("task");
    check_task(task, predictor_->config());
    set_compute_threads(kInferenceThreads);
    ctx.out<common::Perception>("perception",
                                predictor_->perceive(image.rgb, image.camera, task.target_class));
  }

 private:
  std::shared_ptr<const Predictor> predictor_;
};

}  // namespace
}  // namespace cmpflow::learning

CMPFLOW_PLUGIN("learning", "0.1.0", r) {
  using namespace cmpflow::learning;
  r.add_node<TrainCMP>();
  r.add_node<TrainNN>();
  r.add_node<TrainLN>();
  r.add_node<TrainPerception>();
  register_evaluation_nodes(r);
  register_perception_evaluation(r);
  register_yaw_nodes(r);
  register_export_nodes(r);
  r.add_node<SampleWeights>();
  r.add_node<Localize>();
  r.add_node<Perceive>();
  r.add_environment(torch_environment);
}
