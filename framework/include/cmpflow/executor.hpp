// The executor: runs a resolved graph on a thread pool. Independent nodes run in parallel; ticks
// of reentrant stream nodes run in parallel; a stream consumer starts on tick i as soon as its
// producers have emitted tick i. The first error (or SIGINT, via `interrupt`) stops the run:
// running nodes see stop_requested(), nothing more is started, and no cache entry is written for
// a node that did not finish. Cached outputs (see cache.hpp) are restored instead of re-run.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "cmpflow/graph.hpp"

namespace cmpflow {

class Communicator;  // cmpflow/comm.hpp

// Where progress and log lines go. The default draws bars on a terminal, plain lines otherwise.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void progress(const std::string& node, double done, double total,
                        const std::string& message) = 0;
  virtual void log(const std::string& node, const std::string& message) = 0;
  virtual void finish() {}
};
// Terminal (bar redrawn in place) when `tty`, else plain lines at most every `interval_s` per node.
// Each line of a node with a known total says how long the rest takes at the pace since its
// first report: "12/20 (60%) ~6m40s left" (a node reports done = 0 when its measured work
// starts, so that set-up is not counted as pace). `clock` (seconds, any origin) is for tests.
std::unique_ptr<ProgressSink> make_console_progress(std::ostream& out, bool tty,
                                                    double interval_s = 2.0,
                                                    std::function<double()> clock = {});
// "45s", "6m40s", "2h05m": a remaining time as progress lines print it.
std::string format_remaining(double seconds);
std::unique_ptr<ProgressSink> make_silent_progress();

struct RunOptions {
  int threads = 0;                     // 0: the machine's cores
  std::filesystem::path run_dir;       // empty: <runs_root>/<graph name>/<UTC time>
  std::filesystem::path runs_root = "runs";
  std::filesystem::path cache_dir;     // empty: no cache
  bool use_cache = true;               // --no-cache: run everything, write nothing to the cache
  std::vector<std::string> rerun;      // --rerun ID: run these even when cached
  std::filesystem::path trace_file;    // --trace FILE: Chrome/Perfetto trace JSON
  const std::atomic<bool>* interrupt = nullptr;  // set by a SIGINT or SIGTERM handler
  const std::atomic<int>* interrupt_signal = nullptr;  // which signal set it (for the message)
  ProgressSink* progress = nullptr;    // null: silent
  bool write_run_dir = true;           // false: no run directory (in-process tests, benchmarks)
  std::vector<std::pair<std::string, std::string>> manifest_extra;  // e.g. plugin list, command
  // Called (from the worker thread) as each task starts: "node 'train' (learning.TrainCMP,
  // node)", "node 'sim' (baxter.Execute, tick 3)". Must be cheap and thread-safe. A run
  // over many ranks gives it to Communicator::set_current_activity, so that a lost rank is
  // reported with what it was running.
  std::function<void(const std::string& activity)> on_activity;
  // A run over many ranks (docs/distributed.md): every rank calls run_graph with the same graph
  // and --threads and its own communicator. Rank 0 owns the cache and the run directory; the
  // others run what the plan gives them in a scratch directory and send rank 0 what it keeps.
  // Null (or a communicator of size 1): one process.
  Communicator* comm = nullptr;
};

struct NodeReport {
  std::string id, type;
  enum Status { kRan, kRestored, kSkipped, kFailed, kCancelled, kNotRun } status = kNotRun;
  std::string reason;  // why it ran or was restored (run --explain)
  std::string key;     // cache key ("" when not cacheable)
  double seconds = 0;  // wall time in open + process + close (or restore)
  std::int64_t ticks = -1;
  // Where it ran: a rank, or -1 when its ticks were shared by every rank (a run over many ranks).
  int rank = 0;
};
const char* to_string(NodeReport::Status s);

// One output of a node after the run: a value, or the packets of a stream.
struct OutputData {
  bool stream = false;
  Value value;
  std::vector<Value> packets;
};

struct RunResult {
  bool ok = false;
  bool interrupted = false;
  std::string error;  // "node 'x' (type, file:line:col) failed: cause"
  std::filesystem::path run_dir;
  std::vector<NodeReport> nodes;                // graph order
  std::map<std::string, OutputData> outputs;    // the graph's `outputs:`
  const NodeReport* report(const std::string& id) const;
};

RunResult run_graph(const ResolvedGraph& graph, const Registry& registry, const RunOptions& options);

// The cache key of every node (Merkle: type, version, params, seed, producers' keys), in graph
// order; "" for nodes that cannot be cached (uncacheable contract, unserializable output type, or
// an uncacheable producer upstream).
// `threads` is the run's: a node whose contract says depends_on_threads() has the count it sees
// in its key (min of its `threads:` and the run's), so runs that give it the same count share it.
// `ranks` is the run's world size: a data-parallel node's key records it when above 1.
std::vector<std::string> cache_keys(const ResolvedGraph& graph, int threads = 1, int ranks = 1);

}  // namespace cmpflow
