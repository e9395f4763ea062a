// The learning_draws plugin: learning.DrawWeights, several draws of a CMP's weights per tick, for
// an executor that chooses among samples ("CMP, best of S": docs/baxter.md, "Choosing among
// samples"). It is a plugin of its own, beside the learning plugin, because a plugin's file is
// part of every cache key of its nodes (docs/framework.md, "Cache keys"): the training nodes' keys
// do not change when a deployment-time node is added or changed here.
#include <cmath>
#include <cmpflow/error.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/model.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/weight_set.hpp>
#include <string>

#include "cmpflow/learning/environment.hpp"
#include "cmpflow/learning/learning.hpp"

namespace cmpflow::learning {
namespace {

// A number of the model's config (the basis travels with the model), or `fallback` when absent.
double model_number(const common::Model& m, const std::string& key, double fallback) {
  const auto it = m.config.find(key);
  if (it == m.config.end()) return fallback;
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    throw Error("model " + m.path.string() + ": malformed " + key + " '" + it->second + "'");
  }
}

// The Weights every draw of `m` fills in: its basis, space and the force space's gains.
common::Weights weights_template(const common::Model& m) {
  common::Weights w;
  w.basis.kernels = static_cast<int>(model_number(m, "basis_kernels", w.basis.kernels));
  w.basis.width = model_number(m, "basis_width", w.basis.width);
  w.basis.dims = static_cast<int>(model_number(m, "basis_dims", w.basis.dims));
  w.space = m.get("space") == "force" ? common::Space::kForce : common::Space::kPosition;
  w.stiffness = model_number(m, "basis_stiffness", 0);
  w.damping = model_number(m, "basis_damping", 0);
  w.min_jerk_reference = model_number(m, "basis_min_jerk_reference", 0) != 0;
  return w;
}

struct DrawOptions {
  int samples = 7;
};

class DrawWeights : public Node {
 public:
  static Contract contract() {
    return Contract("learning.DrawWeights",
                    "Several draws of a CMP's weights for an image and a task, z ~ p(z | c, t) "
                    "each, seeded by the tick: the alternatives an executor may choose among "
                    "(primitives.MakePolicy's `alternatives`)")
        .input("image", "Image", Port::kStream, "the scene image")
        .input("task", "Task", Port::kStream, "the target")
        .input("model", "Model", Port::kValue, "a cmp model (side input)")
        .output("draws", "WeightSet", Port::kStream, "`samples` weight vectors in the model's space")
        .param("samples", &DrawOptions::samples, 1, 1000, "draws per tick")
        .reentrant()
        .version(1);
  }

  void open(Context& ctx) override {
    const common::Model& m = ctx.in<common::Model>("model");
    if (m.kind != "cmp") {
      throw Error("needs a cmp model (its draws differ; an nn model predicts one mean); got a '" +
                  m.kind + "' model");
    }
    predictor_ = Predictor::load(m);
    template_ = weights_template(m);
    samples_ = ctx.options<DrawOptions>().samples;
  }

  void process(Context& ctx) override {
    const auto& image = ctx.in<common::Image>("image");
    const auto& task = ctx.in<common::Task>("task");
    const NetConfig& c = predictor_->config();
    if (task.num_classes != c.num_classes || task.target_class < 0 ||
        task.target_class >= c.num_classes) {
      throw Error("task: class " + std::to_string(task.target_class) + " of " +
                  std::to_string(task.num_classes) + " classes, but the model was trained on " +
                  std::to_string(c.num_classes) + " classes");
    }
    // One intra-op thread, as every inference node: the same rounding on whichever thread runs.
    set_compute_threads(1);
    const Eigen::MatrixXd w =
        predictor_->sample({image.rgb}, {task.target_class}, samples_, false, ctx.seed());
    common::WeightSet out;
    for (Eigen::Index i = 0; i < w.rows(); ++i) {
      common::Weights d = template_;
      d.w = w.row(i).transpose();
      out.draws.push_back(std::move(d));
    }
    ctx.out<common::WeightSet>("draws", std::move(out));
  }

 private:
  std::shared_ptr<const Predictor> predictor_;
  common::Weights template_;
  int samples_ = 1;
};

}  // namespace
}  // namespace cmpflow::learning

CMPFLOW_PLUGIN("learning_draws", "0.1.0", r) { r.add_node<cmpflow::learning::DrawWeights>(); }
