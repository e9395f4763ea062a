// The sampling plugin (plugins/sampling/CMakeLists.txt says why it is its own): a CMP drawn
// several times per episode (sampling.DrawWeights) and the draws packaged as candidate policies
// (sampling.MakePolicies), for an executor that chooses among samples ("CMP, best of S";
// docs/baxter.md, "Choosing among samples").
#include <cmath>
#include <cmpflow/error.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/policy/policy_set.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/model.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/weight_set.hpp>
#include <string>

#include "cmpflow/learning/environment.hpp"
#include "cmpflow/learning/learning.hpp"
#include "cmpflow/primitives/policies.hpp"

namespace cmpflow::sampling {
namespace {

using learning::Predictor;

struct DrawOptions {
  int samples = 7;
};

class DrawWeights : public Node {
 public:
  static Contract contract() {
    return Contract("sampling.DrawWeights",
                    "Several draws of a CMP's weights for an image and a task, z ~ p(z | c, t) "
                    "each, seeded by the tick: the alternatives an executor may choose among "
                    "(sampling.MakePolicies)")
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
    template_ = learning::model_weights(m);
    samples_ = ctx.options<DrawOptions>().samples;
  }

  void process(Context& ctx) override {
    const auto& image = ctx.in<common::Image>("image");
    const auto& task = ctx.in<common::Task>("task");
    learning::check_task(task, predictor_->config());
    // One intra-op thread, as every inference node: the same rounding on whichever thread runs.
    learning::set_compute_threads(1);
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

// Draws -> candidate policies, each as primitives.MakePolicy makes it (its default rollout).
class MakePolicies : public Node {
 public:
  static Contract contract() {
    return Contract("sampling.MakePolicies",
                    "Package several draws of weights as policies (each as primitives.MakePolicy "
                    "with its default rollout): the alternatives baxter.ExecutePolicy may choose "
                    "among")
        .input("weights", "WeightSet", Port::kStream, "the draws, of one basis and space")
        .optional_input("goal", "Goal", Port::kStream,
                        "default goal of the force-space policies (as MakePolicy's)")
        .output("policies", "PolicySet", Port::kStream, "one policy per draw (never cached)")
        .reentrant()
        .version(1);
  }

  void process(Context& ctx) override {
    const auto& set = ctx.in<common::WeightSet>("weights");
    Eigen::VectorXd goal;
    if (ctx.has_input("goal")) goal = ctx.in<common::Goal>("goal").position;
    common::PolicySet out;
    for (std::size_t i = 0; i < set.draws.size(); ++i) {
      const common::Weights& w = set.draws[i];
      const common::Weights& first = set.draws.front();
      primitives::check_weights(w);
      if (w.space != first.space || !(w.basis == first.basis)) {
        throw Error("draw " + std::to_string(i) + " is in " + common::to_string(w.space) +
                    " space with " + std::to_string(w.basis.size()) + " weights, draw 0 in " +
                    common::to_string(first.space) + " with " + std::to_string(first.basis.size()) +
                    ": draw them from one model");
      }
      if (goal.size() != 0 && goal.size() != w.basis.dims) {
        throw Error("goal has " + std::to_string(goal.size()) + " coordinates, the weights have " +
                    std::to_string(w.basis.dims) + " dims");
      }
      out.policies.push_back(primitives::make_policy(w, {}, goal));
    }
    ctx.out<common::PolicySet>("policies", std::move(out));
  }
};

}  // namespace
}  // namespace cmpflow::sampling

CMPFLOW_PLUGIN("sampling", "0.1.0", r) {
  r.add_node<cmpflow::sampling::DrawWeights>();
  r.add_node<cmpflow::sampling::MakePolicies>();
}
