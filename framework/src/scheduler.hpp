// The scheduler (internal): runs one resolved graph. It decides what runs and what is restored
// from the cache (plan), then starts each node as soon as its inputs allow: a node without
// streams when its producers are done (counted down without a lock), a stream node's open when
// its stream producers know their tick counts, tick t when its producers have emitted tick t,
// close after the last tick. A node whose threads are counted starts only when its thread count
// fits in the run's core budget (core_budget.hpp). The first error (or an interrupt) stops it:
// nothing more starts, running nodes see stop_requested(), and no cache entry is written for an
// unfinished node.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cache.hpp"
#include "core_budget.hpp"
#include "dist_plan.hpp"
#include "machine.hpp"
#include "cmpflow/executor.hpp"
#include "cmpflow/node.hpp"
#include "pool.hpp"
#include "run_dir.hpp"
#include "trace.hpp"

namespace cmpflow::detail {

using Clock = std::chrono::steady_clock;

// One output port of one node in a run: what the node wrote to it. The run holds every node's
// outputs in one array (a node's are contiguous from NodeState::first_output), made once per run.
struct OutputSlot {
  Value value;                     // a value port's value
  std::vector<Value> packets;      // a stream port's packets, by tick
  const TypeInfo* type = nullptr;  // the port's registered type; null for "Any" (or unknown)
};

struct NodeState {
  enum Phase { kWaiting, kBusy, kOpen, kDone, kSkipped, kFailed };
  std::atomic<int> phase{kWaiting};
  bool run = false;      // execute (not cached)
  bool restore = false;  // restore from the cache
  bool per_tick = false;  // process() once per tick (a stream port)
  std::atomic<int> pending{0};  // nodes without streams: producers not done yet
  std::size_t first_output = 0;  // this node's output k is the run's outputs_[first_output + k]
  std::unique_ptr<Node> node;
  std::int64_t ticks = -1;
  std::int64_t next = 0, running = 0, finished = 0;
  std::int64_t own_finished = 0;  // ticks this rank ran (progress)
  std::vector<char> tick_ready;
  std::vector<const ResolvedInput*> stream_fed;
  bool opened = false;  // ticks known and packet slots allocated (consumers may open)
  Clock::time_point started;
  double seconds = 0;
  double last_progress_s = 0;
};

class Scheduler {
 public:
  Scheduler(const ResolvedGraph& graph, const Registry& registry, const RunOptions& options);
  RunResult execute();

  // ---- what a node's context reads and writes (node_context.cpp) ----
  const ResolvedGraph& graph() const { return g_; }
  const Registry& registry() const { return reg_; }
  const Value& value_of(const ResolvedInput& in) const;
  const Value& packet_of(const ResolvedInput& in, std::int64_t tick) const;
  // The registered type of node's output `out` (null for "Any"), found once per run.
  const TypeInfo* output_type(std::size_t node, std::size_t out) const {
    return outputs_[st_[node].first_output + out].type;
  }
  void set_value(std::size_t node, std::size_t out, Value value, const std::string& port);
  void set_packet(std::size_t node, std::size_t out, std::int64_t tick, Value value,
                  const std::string& port);
  void set_ticks(std::size_t node, std::int64_t caller_tick, std::int64_t n);
  std::int64_t ticks(std::size_t node) const { return st_[node].ticks; }
  const std::filesystem::path& run_dir() const { return run_dir_path_; }
  int threads() const { return threads_; }
  int threads_of(std::size_t node) const { return g_.nodes[node].threads_in(threads_); }
  void progress(std::size_t node, double done, double total, const std::string& message);
  void log(const std::string& node, const std::string& message);
  bool stop_requested() const;

 private:
  enum TaskKind : std::uint32_t { kSingle, kOpen, kTick, kClose, kRestore };

  void plan();
  void explain_threads();
  void prepare_states();
  void start();
  void wait();
  RunResult collect();
  void begin_run(Clock::time_point t0);
  void end_run(RunResult& result);
  void post(std::size_t i, TaskKind kind, std::int64_t tick = -1);
  void launch(std::size_t i, TaskKind kind);  // a node's first task, through the core budget
  void start_admitted(const std::vector<std::size_t>& nodes);
  void release_cores(std::size_t i);
  void run_task(const Task& task);
  void advance(std::size_t i);  // under m_: starts what a stream node can do now
  void node_done(std::size_t i);
  void fail(std::size_t i, const std::string& message, bool cancelled);  // under m_
  void fail_locked(std::size_t i, const std::string& message, bool cancelled);
  void do_restore(std::size_t i);
  void do_single(std::size_t i);
  void do_open(std::size_t i);
  void do_tick(std::size_t i, std::int64_t tick);
  void do_close(std::size_t i);
  void finish_node(std::size_t i);
  void store_in_cache(std::size_t i);
  void check_outputs(std::size_t i, std::int64_t tick) const;
  std::string where(std::size_t i) const;
  // ---- a run over many ranks (scheduler_dist.cpp; docs/distributed.md) ----
  struct Item {  // one value or packet received, before it is stored in its slot
    std::uint32_t out = 0;
    Value value;
  };
  struct Received {  // a tick's packets that came before the node opened here
    int src = 0;
    std::int64_t tick = 0;
    std::vector<Item> items;
  };
  bool distributed() const { return dist_.has_value(); }
  // This rank does not run node i: its owner does (it arrives when this rank needs it).
  bool remote(std::size_t i) const { return distributed() && !dist_->runs_on(i, rank_); }
  bool mine(std::size_t i, std::int64_t tick) const {
    return !distributed() || dist_->tick_owner(i, tick) == rank_;
  }
  void dist_setup();   // after plan(): rank 0 places the nodes and broadcasts; others read it
  void dist_start();   // remote nodes this rank does not need are done; receivers start
  void dist_finish();  // tells every rank this one is done, waits for theirs
  void dist_opened(std::size_t i);  // under m_: counts remote ticks, applies early packets
  void publish_ticks(std::size_t i);
  void publish_tick(std::size_t i, std::int64_t tick);
  void publish_done(std::size_t i);
  void ship_artifacts(std::size_t i);
  // `batch`: a tick's packets without files may wait in the outbox (flush_loop sends it).
  void send_items(int dst, BytesWriter& header, const std::vector<std::pair<std::uint32_t,
                  const Value*>>& items, std::size_t node, bool batch);
  void flush_locked(int dst);
  void flush_all();
  void flush_loop();
  void stop_flusher();
  std::vector<Item> read_items(BytesReader& r, int src, std::size_t node, bool stream,
                               std::int64_t tick);
  struct Gate;
  void receive_from(int src, Gate& gate, Communicator& comm);
  void receive_one(int src, std::uint32_t kind, BytesReader& r, const std::string& from);
  void receive_batch(int src, BytesReader& r, std::size_t bytes, const std::string& from);
  void apply_ticks(std::size_t i, std::int64_t n);
  void apply_tick(std::size_t i, std::int64_t tick, std::vector<Item> items, int src);
  void apply_done(std::size_t i, int src, double seconds, std::int64_t ticks,
                  std::vector<Item> items);
  void receive_file(int src, const std::filesystem::path& target, std::uint64_t size);
  bool use_cache() const;
  // A data-parallel node of this run over many ranks (it runs on every rank, in turn).
  bool everywhere(std::size_t i) const { return distributed() && dist_->everywhere(i); }
  bool take_turn(std::size_t i);  // may data-parallel node i start now? else it waits its turn
  void end_turn(std::size_t i);   // it finished or failed: the next one may start
 public:
  Communicator& communicator_for(std::size_t i);
 private:

  OutputSlot& slot(std::size_t node, std::size_t out) {
    return outputs_[st_[node].first_output + out];
  }
  const OutputSlot& slot(std::size_t node, std::size_t out) const {
    return outputs_[st_[node].first_output + out];
  }

  const ResolvedGraph& g_;
  const Registry& reg_;
  const RunOptions& opt_;
  int threads_ = 1;
  std::vector<NodeState> st_;
  std::vector<OutputSlot> outputs_;  // every node's outputs, by NodeState::first_output
  std::vector<std::string> keys_;
  std::vector<cache::Lease> leases_;  // by node: on the entries this run restores
  std::vector<PluginEnvironment> environment_;  // what the plugins run on, probed once a run
  std::vector<std::pair<std::string, std::string>> made_on_;  // recorded in each cache entry
  std::vector<NodeReport> reports_;
  std::optional<RunDirectory> run_dir_;
  std::filesystem::path run_dir_path_;
  std::optional<Trace> trace_;

  std::atomic<bool> stop_{false};
  std::atomic<int> active_{0};
  std::atomic<std::size_t> done_count_{0};
  std::mutex m_;  // stream nodes' state, the first error, the main thread's wait
  std::condition_variable cv_;
  std::string error_;
  bool interrupted_ = false;
  std::mutex log_m_;
  std::unique_ptr<Pool> pool_;
  std::optional<CoreBudget> budget_;
  std::mutex own_threads_m_;
  std::vector<std::thread> own_threads_;

  Communicator* comm_ = nullptr;
  int rank_ = 0, size_ = 1;
  std::optional<DistPlan> dist_;
  std::optional<Needs> needs_;
  std::vector<std::vector<Received>> early_;  // by node: ticks received before it opened here
  std::vector<std::thread> receivers_;
  std::unique_ptr<std::mutex[]> send_m_;  // by destination: a message and its file chunks
  struct Outbox {  // by destination, under its send_m_: tick messages not sent yet
    Bytes bytes;   // the batch being built: kBatch, its count (patched when sent), then each
                   // message as a u64 length and its bytes
    std::uint64_t count = 0;
  };
  std::unique_ptr<Outbox[]> outbox_;
  std::thread flusher_;
  std::mutex flusher_m_;
  std::condition_variable flusher_cv_;
  bool flusher_stop_ = false;
  std::mutex known_m_;
  // By node: files rank 0 has already (sent with one of its values, or received from rank 0
  // with one), which ship_artifacts does not send again.
  std::vector<std::set<std::string>> known_to_0_;
  // Held by a receiver while it applies a message. A run that failed closes it, then cancels the
  // receives and joins the receivers: one that wakes with a message after that touches nothing.
  struct Gate {
    std::timed_mutex m;
    bool closed = false;
  };
  std::shared_ptr<Gate> gate_ = std::make_shared<Gate>();
  Clock::time_point origin_;  // when this rank left the plan's broadcast (the traces' origin)
  std::unique_ptr<Communicator> local_comm_;  // size 1: for every node of a one-process run
  std::vector<std::size_t> turns_;  // the data-parallel nodes that run, in graph order
  std::size_t turn_ = 0;            // turns_[turn_] may run now
  std::vector<char> parked_;        // by node: ready, waiting for its turn
  std::mutex turn_m_;
};

}  // namespace cmpflow::detail
