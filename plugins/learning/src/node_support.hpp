// Between the plugin's two node files: nodes.cpp (training, the evaluations' numbers, sampling,
// localization) and eval_nodes.cpp (the evaluation nodes, which output report Tables).
#pragma once

#include <cmpflow/plugin.hpp>
#include <cmpflow/seed.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/types/model.hpp"

namespace cmpflow::learning {

// What learning.hpp's evaluations report, repeated here without its dataset include.
struct CllSummary {
  std::string split, dataset, space, kind;
  bool learned_prior = true, spatial_softmax = true;
  int samples = 0;
  std::vector<int> tasks;
  double mean = 0, stderr_ = 0, mean_per_dim = 0, stderr_per_dim = 0;
  int dims = 0;
  std::vector<double> per_demo;
};
struct LocalizationStats {  // LocalizationResult's statistics
  std::size_t n = 0;
  double mean_cm = 0, stderr_cm = 0, median_cm = 0, p90_cm = 0, over_2cm = 0, mean_px = 0;
};
struct LocalizationSummary {
  std::string split, dataset;
  LocalizationStats all;  // every example of the split
  // by_class: one per target class present (class name, statistics), in class order.
  std::vector<std::pair<std::string, LocalizationStats>> classes;
};

// The evaluation nodes' settings (learning.EvaluateCLL, learning.EvaluateLocalization).
struct CllOptions {
  std::string split = "test";
  int samples = 100;  // importance samples per demonstration (cmp)
  std::string label;  // row label; empty: from the model
};
struct LocalizationOptions {
  std::string split = "test";
  bool by_class = false;  // also a row per target class
};

// Read the node's "model" and "dataset" inputs and score them.
CllSummary run_cll(Context& ctx, const CllOptions& options);
LocalizationSummary run_localization(Context& ctx, const LocalizationOptions& options);

struct TrainCallbacks;  // learning.hpp
// A training's progress, log and stop request, through the node's context.
TrainCallbacks training_callbacks(Context& ctx);

// The seed a training draws from: the node's, or for replicate n > 0 the node's mixed with n
// (TrainOptions::replicate), so that a graph trains a network several times on the same data.
inline std::uint64_t training_seed(const Context& ctx, int replicate) {
  return replicate == 0 ? ctx.seed()
                        : splitmix64_mix(ctx.seed() ^ splitmix64(static_cast<std::uint64_t>(replicate)));
}

void register_evaluation_nodes(Registrar& r);
void register_export_nodes(Registrar& r);           // export_node.cpp
void register_perception_evaluation(Registrar& r);  // perception_eval.cpp
void register_yaw_nodes(Registrar& r);              // yaw_nodes.cpp

}  // namespace cmpflow::learning
