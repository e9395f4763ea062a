// The run as a whole: its set-up and ending around the nodes, its start, the wait for its end,
// and the result collected from the nodes' states.
#include <unistd.h>

#include <csignal>
#include <map>

#include "cache.hpp"
#include "scheduler.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

void Scheduler::start() {
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (st_[i].phase == NodeState::kSkipped) done_count_.fetch_add(1);
  }
  std::lock_guard<std::mutex> l(m_);
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    NodeState& s = st_[i];
    if (s.phase != NodeState::kWaiting || remote(i)) continue;
    if (s.restore) {
      s.phase = NodeState::kBusy;
      post(i, kRestore);
    } else if (s.run && !s.per_tick && g_.nodes[i].inputs.empty()) {
      // Only nodes without producers start here: the others are started by their producers'
      // countdown, which may already be running on a worker (testing the live count here could
      // start a node twice).
      s.phase = NodeState::kBusy;
      launch(i, kSingle);
    } else {
      advance(i);
    }
  }
}

void Scheduler::wait() {
  std::unique_lock<std::mutex> l(m_);
  for (;;) {
    if (opt_.interrupt && opt_.interrupt->load()) {
      interrupted_ = true;  // nodes may have seen the flag and stopped before this loop did
      stop_ = true;
    }
    // Over many ranks a node may wait for another rank's messages with no task running here.
    if (active_ == 0 && (!distributed() || stop_ || done_count_ == g_.nodes.size())) break;
    cv_.wait_for(l, std::chrono::milliseconds(50));
  }
  if (opt_.interrupt && opt_.interrupt->load()) interrupted_ = true;
}

RunResult Scheduler::collect() {
  RunResult result;
  result.interrupted = interrupted_;
  if (!error_.empty()) {
    result.error = error_;
  } else if (interrupted_) {
    result.error = std::string("interrupted (") +
                   (opt_.interrupt_signal && *opt_.interrupt_signal == SIGTERM ? "SIGTERM" : "SIGINT") +
                   "): stopped cleanly; nodes that finished before it are cached";
  } else if (done_count_ != g_.nodes.size()) {
    result.error = "internal error: the run stalled with nodes left to run";
  } else if (budget_->free() != threads_) {
    result.error = "internal error: the run ended holding cores of its budget";
  }
  result.ok = result.error.empty();
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (reports_[i].status == NodeReport::kNotRun && st_[i].phase == NodeState::kDone) {
      reports_[i].status = NodeReport::kRan;
    }
  }
  if (result.ok) {
    for (const auto& o : g_.outputs) {
      const OutputSlot& out = slot(o.node, o.out_index);
      OutputData d;
      d.stream = g_.nodes[o.node].contract().outputs()[o.out_index].kind == Port::kStream;
      if (d.stream) {
        d.packets = out.packets;
      } else {
        d.value = out.value;
      }
      result.outputs[o.name] = std::move(d);
    }
  }
  result.nodes = std::move(reports_);
  return result;
}

RunResult Scheduler::execute() {
  const auto t0 = Clock::now();
  environment_ = probe_environment(reg_);
  made_on_ = made_on(environment_);
  try {
    plan();
    if (comm_ != nullptr) dist_setup();
  } catch (const std::exception& e) {
    RunResult result;
    result.nodes = reports_;
    result.error = e.what();
    return result;
  }
  begin_run(t0);
  prepare_states();
  try {
    pool_ = std::make_unique<Pool>(threads_, [this](const Task& t) { run_task(t); });
  } catch (const std::exception& e) {
    error_ = e.what();  // e.g. the threads could not start: nothing ran
  }
  if (pool_) {
    if (distributed()) dist_start();
    start();
    wait();
    if (distributed()) dist_finish();
  }
  for (auto& t : own_threads_) t.join();
  pool_.reset();
  RunResult result = collect();
  end_run(result);
  return result;
}

// What the run has besides its nodes: the trace, the run directory (rank 0) or this rank's
// scratch, the cache's stale temporaries removed, the plugins' warnings logged.
void Scheduler::begin_run(Clock::time_point t0) {
  if (!opt_.trace_file.empty()) {
    trace_.emplace(t0);
    if (distributed()) {
      trace_->set_origin(origin_);
      trace_->set_ranks(size_);
    }
  }
  if (opt_.write_run_dir && rank_ == 0) {
    run_dir_.emplace(g_, reg_, opt_, threads_, environment_);
    run_dir_->begin();
    run_dir_path_ = run_dir_->path();
  } else {
    // Another rank's scratch: what its nodes write before it goes to rank 0, removed at the end.
    run_dir_path_ = fs::temp_directory_path() /
                    ((rank_ != 0 ? "cmpflow-rank" + std::to_string(rank_) + "-" : "cmpflow-") +
                     std::to_string(getpid()));
  }
  if (use_cache()) cache::clean_stale_temps(opt_.cache_dir);
  for (const auto& e : environment_) {
    for (const auto& f : e.facts) {
      if (!f.warning.empty()) log("run", "warning: " + e.plugin + ": " + f.warning);
    }
  }
}

// The nodes' times recorded (for placing them in a run over many ranks), the scratch removed,
// the run directory finished, the trace written.
void Scheduler::end_run(RunResult& result) {
  if (use_cache()) {
    std::map<std::string, double> seconds;
    for (const auto& r : result.nodes) {
      if (r.status == NodeReport::kRan) seconds[r.id] = r.seconds;
    }
    try {
      record_costs(opt_.cache_dir, g_.name, seconds);
    } catch (const std::exception& e) {
      log("run", std::string("warning: the nodes' times were not recorded: ") + e.what());
    }
  }
  if (rank_ != 0) {
    std::error_code ec;
    fs::remove_all(run_dir_path_, ec);
  }
  if (run_dir_) {
    result.run_dir = run_dir_->path();
    run_dir_->finish(result);
  }
  if (trace_ && rank_ == 0) trace_->write(opt_.trace_file);
  if (opt_.progress) opt_.progress->finish();
}

}  // namespace cmpflow::detail
