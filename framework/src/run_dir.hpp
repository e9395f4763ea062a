// A run's directory (internal): runs/<graph name>/<UTC time>/ with the resolved graph
// (graph.yaml), manifest.yaml (graph hash, args, seeds, plugins, git revision, machine, status,
// per-node outcome), log.txt, timings.csv; each node's artifacts go in <id>/ beneath it.
// Every file but the log is written atomically (the manifest durably).
#pragma once

#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/executor.hpp"
#include "machine.hpp"

namespace cmpflow::detail {

class RunDirectory {
 public:
  // `path` empty: a fresh <runs_root>/<graph name>/<UTC time>[-k].
  RunDirectory(const ResolvedGraph& graph, const Registry& registry, const RunOptions& options,
               int threads, const std::vector<PluginEnvironment>& environment);
  const std::filesystem::path& path() const { return path_; }

  // Creates the directory, writes graph.yaml and the manifest with status "running".
  void begin();
  void log(const std::string& node, const std::string& message);
  // timings.csv and the final manifest ("ok", "failed" or "interrupted").
  void finish(const RunResult& result);

 struct Machine {
    std::string host, system, cpu, instruction_set;
    unsigned cores = 0;
  };


 private:
  void write_manifest(const std::string& status, const RunResult* result) const;

  const ResolvedGraph& g_;
  const Registry& reg_;
  const RunOptions& opt_;
  int threads_;
  std::filesystem::path path_;
  std::string git_revision_;  // of the graph file's checkout, found once
  std::string graph_hash_;    // of the resolved graph's YAML, made once
  Machine machine_;
  const std::vector<PluginEnvironment>& environment_;
  std::mutex log_m_;
  std::ofstream log_;
};

}  // namespace cmpflow::detail
