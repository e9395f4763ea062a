// The yaw from a crop (docs/learning.md, "The yaw from a crop"): learning.TrainYaw trains the
// yaw model on the top views of a dataset's crops, learning.RefineYaw replaces a perception's yaw
// with the one read from a crop around its grasp point, learning.EvaluateYaw scores the model
// on a split against the scenes' yaws.
#include <algorithm>
#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/report/table.hpp>
#include <cmpflow/types/crop.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/model.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/task.hpp>
#include <map>

#include "cmpflow/learning/environment.hpp"
#include "cmpflow/learning/learning.hpp"
#include "node_support.hpp"

namespace cmpflow::learning {
namespace {

using common::Cell;

struct YawTrainingOptions {
  int view_size = 32;
  NetConfig net = [] {
    NetConfig c;
    c.kind = "yaw";
    c.channels = 16;  // 3 -> 16 -> 32 -> 32 maps (docs/learning.md, "The yaw from a crop")
    c.hidden = 128;
    return c;
  }();
  TrainOptions train = [] {
    TrainOptions o;
    o.epochs = 40;
    o.patience = 8;
    return o;
  }();
};

class TrainYaw : public Node {
 public:
  using O = YawTrainingOptions;
  static Contract contract() {
    const auto train = [](auto member) { return field(&O::train, member); };
    const auto net = [](auto member) { return field(&O::net, member); };
    return Contract("learning.TrainYaw",
                    "Train the yaw model: (cos kθ, sin kθ) of the target's yaw read from the top "
                    "view of a crop around it (Adam, early stopping on the validation split's "
                    "median yaw error, best checkpoint kept)")
        .input("dataset", "Dataset", Port::kValue,
               "demonstrations with their scenes (splits train and val)")
        .input("crops", "CropSet", Port::kValue,
               "one crop per demonstration of train and val (scene.RenderCrops)")
        .output("model", "Model", Port::kValue, "the best checkpoint (kind yaw)")
        .param("view_size", &O::view_size, 8, 256, "side of the crop's top view in pixels")
        .param("channels", net(&NetConfig::channels), 4, 256,
               "feature maps of the first convolution (the next two have twice as many)")
        .param("hidden", net(&NetConfig::hidden), 8, 4096, "width of the hidden layer")
        .param("epochs", train(&TrainOptions::epochs), 1, 100000, "maximum epochs")
        .param("patience", train(&TrainOptions::patience), 1, 100000,
               "early stopping: epochs without a lower validation yaw error")
        .param("batch", train(&TrainOptions::batch), 1, 4096, "minibatch size")
        .param("lr", train(&TrainOptions::lr), 1e-7, 1.0, "Adam learning rate")
        .param("augment", train(&TrainOptions::augment),
               "mirror each training view and turn it by a multiple of 90 degrees at random, its "
               "label with it")
        .param("replicate", train(&TrainOptions::replicate), 0, 1000000,
               "which training of several on the same data (0: the node's seed; n: that seed "
               "mixed with n)")
        .own_thread()
        .depends_on_threads()
        .version(1);
  }

  void process(Context& ctx) override {
    auto opt = ctx.options<O>();
    const auto& d = ctx.in<common::Dataset>("dataset");
    const auto& crops = ctx.in<common::CropSet>("crops");
    const Examples train = load_yaw_examples(d, crops, "train", opt.view_size);
    const Examples val = load_yaw_examples(d, crops, "val", opt.view_size);
    opt.train.threads = ctx.threads();
    opt.train.seed = training_seed(ctx, opt.train.replicate);
    ctx.log("training yaw on " + std::to_string(train.size()) + " crops of " + d.summary() + ", " +
            std::to_string(opt.train.threads) + " threads");
    const TrainReport r = learning::train(opt.net, train, val, opt.train, ctx.artifacts_dir(),
                                          training_callbacks(ctx));
    ctx.log("best epoch " + std::to_string(r.best_epoch) + " of " + std::to_string(r.curve.size()) +
            ", validation yaw error median " + std::to_string(r.best_score) + " deg; " +
            r.model.summary());
    ctx.log("time: " + phases_summary(r));
    ctx.out<common::Model>("model", r.model);
  }
};

// One tick's intra-op threads, set on whichever pool thread runs it (see nodes.cpp).
constexpr int kInferenceThreads = 1;

class RefineYaw : public Node {
 public:
  static Contract contract() {
    return Contract("learning.RefineYaw",
                    "The perception with the target's yaw read from a crop around its grasp point "
                    "(learning.TrainYaw's model); passed through unchanged when no target was "
                    "found, the crop is empty or the target is round")
        .input("perception", "Perception", Port::kStream, "the actor's perception")
        .input("crop", "Image", Port::kStream,
               "a crop around the perception's grasp point (scene.RenderCrop; empty when the "
               "target was not found)")
        .input("task", "Task", Port::kStream, "the target (the model is task-conditioned)")
        .input("model", "Model", Port::kValue, "a yaw model (side input)")
        .output("perception", "Perception", Port::kStream,
                "the same perception, its target's yaw from the crop")
        .reentrant()
        .version(1);
  }

  void open(Context& ctx) override {
    predictor_ = Predictor::load(ctx.in<common::Model>("model"), "yaw");
  }

  void process(Context& ctx) override {
    const auto& p = ctx.in<common::Perception>("perception");
    const auto& crop = ctx.in<common::Image>("crop");
    const auto& task = ctx.in<common::Task>("task");
    const int classes = predictor_->config().num_classes;
    if (task.num_classes != classes) {
      throw Error("task: " + std::to_string(task.num_classes) +
                  " classes, but the yaw model was trained on " + std::to_string(classes));
    }
    set_compute_threads(kInferenceThreads);
    ctx.out<common::Perception>("perception", predictor_->refine_yaw(p, crop, task.target_class));
  }

 private:
  std::shared_ptr<const Predictor> predictor_;
};

struct YawEvalOptions {
  std::string split = "val";
  double tolerance = 25.0;  // degrees: docs/baxter.md, "How much yaw error the grasp tolerates"
};

int view_size_of(const common::Model& m) {
  try {
    return std::stoi(m.get("width"));
  } catch (const std::logic_error&) {
    throw Error("model " + m.path.string() + " has a malformed width '" + m.get("width") + "'");
  }
}

// A row: label, n, k, yaw error median and p90 (degrees), share beyond the tolerance (%).
void add_yaw_row(common::Table& t, const std::string& label, Cell k, std::vector<double> errors,
                 double tolerance) {
  const double n = static_cast<double>(errors.size());
  std::sort(errors.begin(), errors.end());
  const auto beyond =
      std::count_if(errors.begin(), errors.end(), [&](double e) { return e > tolerance; });
  t.add_row({Cell::text(label), Cell::num(n), std::move(k), Cell::num(errors[errors.size() / 2]),
             Cell::num(errors[std::min(errors.size() - 1, errors.size() * 9 / 10)]),
             Cell::num(100.0 * static_cast<double>(beyond) / n)});
}

class EvaluateYaw : public Node {
 public:
  using O = YawEvalOptions;
  static Contract contract() {
    return Contract("learning.EvaluateYaw",
                    "How well a yaw model reads the target's yaw from crops, on a split: the yaw "
                    "error modulo the shape's symmetry against the scenes' yaws")
        .input("dataset", "Dataset", Port::kValue, "the demonstrations and their scenes")
        .input("crops", "CropSet", Port::kValue, "one crop per demonstration of the split")
        .input("model", "Model", Port::kValue, "a yaw model (learning.TrainYaw)")
        .output("table", "Table", Port::kValue,
                "rows: every target with a yaw (all), then one per target class; columns: n, k, "
                "yaw error median and p90 (deg), beyond the tolerance %")
        .param("split", &O::split, "the split evaluated")
        .param("tolerance", &O::tolerance, 0.0, 90.0,
               "yaw error (degrees) counted as beyond what the grasp tolerates")
        .own_thread()
        .depends_on_threads()
        .version(1);
  }

  void process(Context& ctx) override {
    const O opt = ctx.options<O>();
    const auto& model = ctx.in<common::Model>("model");
    if (model.kind != "yaw") {
      throw Error("model " + model.path.string() + " is a '" + model.kind +
                  "' model; this node needs a 'yaw' model (train it with learning.TrainYaw)");
    }
    const auto& d = ctx.in<common::Dataset>("dataset");
    const common::DatasetSplit split = common::read_split(d.path, opt.split);
    const Examples data = make_yaw_examples(split, ctx.in<common::CropSet>("crops"), d.num_classes,
                                            view_size_of(model));
    set_compute_threads(ctx.threads());
    const YawResult r = evaluate_yaw(model, data);
    std::map<int, std::string> names;
    for (std::int64_t i = 0; i < split.size(); ++i) {
      names.emplace(data.tasks[i], split.scenes[i].find_class(data.tasks[i])->class_name);
    }
    common::Table t(
        "Yaw from a crop on the " + opt.split + " split",
        {"target", "n", "k", "yaw error median", "yaw error p90", "yaw beyond tolerance %"});
    std::vector<double> all;
    for (std::size_t i = 0; i < r.error_deg.size(); ++i) {
      if (r.order[i] > 0) all.push_back(r.error_deg[i]);
    }
    if (all.empty()) throw Error("split '" + opt.split + "' has no target with a yaw (all round)");
    add_yaw_row(t, "all", Cell::empty(), all, opt.tolerance);
    for (const auto& [task, name] : names) {
      std::vector<double> of;
      int k = 0;
      for (std::size_t i = 0; i < r.error_deg.size(); ++i) {
        if (r.tasks[i] == task) of.push_back(r.error_deg[i]), k = r.order[i];
      }
      if (k == 0) {
        t.add_row({Cell::text(name + " (round: no yaw)"), Cell::num(static_cast<double>(of.size())),
                   Cell::num(0), Cell::empty(), Cell::empty(), Cell::empty()});
      } else {
        add_yaw_row(t, name, Cell::num(k), of, opt.tolerance);
      }
    }
    char note[160];
    std::snprintf(note, sizeof note,
                  "yaw errors in degrees modulo 360/k (k: the shape's symmetry; round targets have "
                  "none and are not in 'all'); tolerance %g degrees",
                  opt.tolerance);
    t.set_note(note);
    ctx.out<common::Table>("table", std::move(t));
  }
};

}  // namespace

void register_yaw_nodes(Registrar& r) {
  r.add_node<TrainYaw>();
  r.add_node<RefineYaw>();
  r.add_node<EvaluateYaw>();
}

}  // namespace cmpflow::learning
