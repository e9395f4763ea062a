// What a weight model's nodes share with every plugin that samples it (learning.SampleWeights,
// sampling.DrawWeights): the Weights a draw fills in, read from the model's config, and the check
// that a task fits the model.
#include <cmpflow/error.hpp>
#include <string>

#include "cmpflow/learning/learning.hpp"

namespace cmpflow::learning {
namespace {

double config_number(const common::Model& m, const std::string& key, double fallback) {
  const auto it = m.config.find(key);
  if (it == m.config.end()) return fallback;
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    throw Error("model " + m.path.string() + ": malformed " + key + " '" + it->second + "'");
  }
}

}  // namespace

common::Weights model_weights(const common::Model& m) {
  common::Weights w;
  w.basis.kernels = static_cast<int>(config_number(m, "basis_kernels", w.basis.kernels));
  w.basis.width = config_number(m, "basis_width", w.basis.width);
  w.basis.dims = static_cast<int>(config_number(m, "basis_dims", w.basis.dims));
  w.space = m.get("space") == "force" ? common::Space::kForce : common::Space::kPosition;
  w.stiffness = config_number(m, "basis_stiffness", 0);
  w.damping = config_number(m, "basis_damping", 0);
  w.min_jerk_reference = config_number(m, "basis_min_jerk_reference", 0) != 0;
  return w;
}

void check_task(const common::Task& task, const NetConfig& c) {
  if (task.num_classes != c.num_classes || task.target_class < 0 ||
      task.target_class >= c.num_classes) {
    throw Error("task: class " + std::to_string(task.target_class) + " of " +
                std::to_string(task.num_classes) + " classes, but the model was trained on " +
                std::to_string(c.num_classes) + " classes");
  }
}

}  // namespace cmpflow::learning
