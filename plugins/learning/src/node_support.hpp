// Between the plugin's two node files: nodes.cpp (datasets, models, training, sampling) and
// eval_nodes.cpp (the nodes that output a report Table). They are apart because common's report
// Table (table.hpp) and its scene Table (scene.hpp, via dataset.hpp) share a name.
#pragma once

#include <cmpflow/plugin.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/common/model.hpp"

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

// Read the node's "model" and "dataset" inputs and "split" (and "samples") params; score.
CllSummary run_cll(Context& ctx);
LocalizationSummary run_localization(Context& ctx);

void register_evaluation_nodes(Registrar& r);

}  // namespace cmpflow::learning
