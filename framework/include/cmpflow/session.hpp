// A Session does in-process what the CLI does: load plugins, check graphs, run them. For tests,
// benchmarks and programs that embed cmpflow.
//
//   cmpflow::Session s;                       // plugins from $CMPFLOW_PLUGIN_PATH and the build tree
//   auto g = s.check_text(R"(cmpflow: 1 ...)"); // throws GraphError with file:line:column
//   auto r = s.run(g);                         // RunResult: ok, error, outputs, per-node reports
//   r.outputs["sum"].value.get<std::int64_t>();
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cmpflow/executor.hpp"
#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow {

class Session {
 public:
  // Loads plugins from `plugin_dirs`, then (when `defaults`) $CMPFLOW_PLUGIN_PATH and
  // $CMPFLOW_BUILD_DIR/lib/cmpflow (CTest sets CMPFLOW_BUILD_DIR for the project's tests).
  explicit Session(std::vector<std::filesystem::path> plugin_dirs = {}, bool defaults = true);

  Registry& registry() { return registry_; }

  ResolvedGraph check_text(const std::string& yaml, const std::vector<Override>& sets = {},
                           const std::string& file = "<graph>",
                           const std::filesystem::path& base_dir = {}) const;
  ResolvedGraph check_file(const std::filesystem::path& file,
                           const std::vector<Override>& sets = {}) const;

  // Runs without a run directory or cache unless `options` asks for them; threads default 2.
  RunResult run(const ResolvedGraph& graph, RunOptions options = {}) const;

 private:
  Registry registry_;
};

}  // namespace cmpflow
