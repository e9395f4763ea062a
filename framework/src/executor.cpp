#include "cmpflow/executor.hpp"

#include "scheduler.hpp"

namespace cmpflow {

const char* to_string(NodeReport::Status s) {
  switch (s) {
    case NodeReport::kRan: return "ran";
    case NodeReport::kRestored: return "restored";
    case NodeReport::kSkipped: return "skipped";
    case NodeReport::kFailed: return "failed";
    case NodeReport::kCancelled: return "cancelled";
    case NodeReport::kNotRun: return "not run";
  }
  return "?";
}

const NodeReport* RunResult::report(const std::string& id) const {
  for (const auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}

RunResult run_graph(const ResolvedGraph& graph, const Registry& registry, const RunOptions& options) {
  detail::Scheduler run(graph, registry, options);
  return run.execute();
}

}  // namespace cmpflow
