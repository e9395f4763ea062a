#include "scheduler.hpp"

#include <algorithm>

#include "cache.hpp"
#include "cmpflow/comm.hpp"
#include "cmpflow/thread_name.hpp"
#include "node_context.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

Scheduler::Scheduler(const ResolvedGraph& graph, const Registry& registry,
                     const RunOptions& options)
    : g_(graph), reg_(registry), opt_(options), st_(graph.nodes.size()) {
  threads_ = opt_.threads > 0 ? opt_.threads
                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  budget_.emplace(threads_);
  if (opt_.comm != nullptr && opt_.comm->size() > 1) {
    comm_ = opt_.comm;
    rank_ = comm_->rank();
    size_ = comm_->size();
  }
}

// Each node's run state, and one array of output slots for all of them (one allocation per
// run, not per node), each with its port's registered type looked up once.
void Scheduler::prepare_states() {
  std::size_t total = 0;
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    st_[i].first_output = total;
    total += g_.nodes[i].contract().outputs().size();
  }
  outputs_.resize(total);
  // Nodes of one type share their ports' types: looked up for the first, copied for the rest.
  std::vector<std::pair<const Contract*, std::size_t>> typed;  // contract, its first node
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    const ResolvedNode& n = g_.nodes[i];
    NodeState& s = st_[i];
    for (const auto& in : n.inputs) {
      if (in.out_port->kind == Port::kStream) s.stream_fed.push_back(&in);
    }
    s.per_tick = n.contract().has_stream_output() || n.contract().has_stream_input();
    const auto& ports = n.contract().outputs();
    const auto seen = std::find_if(typed.begin(), typed.end(),
                                   [&](const auto& t) { return t.first == &n.contract(); });
    for (std::size_t k = 0; k < ports.size(); ++k) {
      slot(i, k).type =
          seen != typed.end() ? slot(seen->second, k).type : reg_.find_type(ports[k].type);
    }
    if (seen == typed.end()) typed.emplace_back(&n.contract(), i);
    if (!s.per_tick) {  // distinct producers (a node has a few inputs)
      int distinct = 0;
      for (std::size_t k = 0; k < n.inputs.size(); ++k) {
        bool seen = false;
        for (std::size_t j = 0; j < k; ++j) seen = seen || n.inputs[j].producer == n.inputs[k].producer;
        distinct += seen ? 0 : 1;
      }
      s.pending = distinct;
    }
  }
}

// ---- tasks ----

void Scheduler::post(std::size_t i, TaskKind kind, std::int64_t tick) {
  active_.fetch_add(1);
  const Task task{static_cast<std::uint32_t>(i), kind, tick};
  if (g_.nodes[i].contract().needs_own_thread()) {
    std::lock_guard<std::mutex> l(own_threads_m_);
    own_threads_.emplace_back([this, task] {
      name_this_thread("cmpflow-own");
      run_task(task);
    });
  } else {
    pool_->post(task);
  }
}

// A node's first task (kSingle or kOpen): posted now, or when its threads fit in the budget.
void Scheduler::launch(std::size_t i, TaskKind kind) {
  if (everywhere(i) && !take_turn(i)) return;  // started by end_turn when its turn comes
  if (!g_.nodes[i].uses_threads()) {
    post(i, kind);
    return;
  }
  start_admitted(budget_->request(i, threads_of(i)));
}

// Nodes the budget let in: started, unless the run is stopping (then their cores go back).
void Scheduler::start_admitted(const std::vector<std::size_t>& nodes) {
  for (std::size_t i : nodes) {
    if (stop_requested()) {
      release_cores(i);
    } else {
      post(i, st_[i].per_tick ? kOpen : kSingle);
    }
  }
}

void Scheduler::release_cores(std::size_t i) {
  if (g_.nodes[i].uses_threads()) start_admitted(budget_->release(i));
}

namespace {
// The node the running task made ready and will run next itself, without queueing it (a chain
// then costs no queue round trip per node). Only tasks on pool workers keep one.
thread_local std::optional<std::size_t> next_here;
thread_local bool may_keep_next = false;
}  // namespace

void Scheduler::run_task(const Task& first) {
  static const char* const kNames[] = {"node", "open", "tick", "close", "restore"};
  may_keep_next = !g_.nodes[first.node].contract().needs_own_thread();
  Task task = first;
  for (;;) {
    const auto start = trace_ ? Clock::now() : Clock::time_point();
    if (opt_.on_activity) {
      const auto& n = g_.nodes[task.node];
      opt_.on_activity("node '" + n.id + "' (" + n.contract().type() + ", " +
                       (task.tick >= 0 ? "tick " + std::to_string(task.tick) : kNames[task.kind]) +
                       ")");
    }
    switch (task.kind) {
      case kSingle: do_single(task.node); break;
      case kOpen: do_open(task.node); break;
      case kTick: do_tick(task.node, task.tick); break;
      case kClose: do_close(task.node); break;
      case kRestore: do_restore(task.node); break;
    }
    if (trace_) {
      std::string name = g_.nodes[task.node].id;
      if (task.tick >= 0) name += " #" + std::to_string(task.tick);
      trace_->record(std::move(name), kNames[task.kind], start, Clock::now());
    }
    if (!next_here) break;
    task = Task{static_cast<std::uint32_t>(*next_here), kSingle, -1};
    next_here.reset();
    if (stop_requested()) {  // started nowhere else: count it as cancelled
      fail(task.node, "cancelled", true);
      break;
    }
  }
  may_keep_next = false;
  if (active_.fetch_sub(1) == 1 || stop_) {
    std::lock_guard<std::mutex> l(m_);
    cv_.notify_all();
  }
}

bool Scheduler::stop_requested() const {
  return stop_.load() || (opt_.interrupt != nullptr && opt_.interrupt->load());
}

std::string Scheduler::where(std::size_t i) const {
  const ResolvedNode& n = g_.nodes[i];
  const std::string w = n.where.str();
  return "node '" + n.id + "' (" + n.contract().type() + (w.empty() ? "" : ", " + w) + ")";
}

void Scheduler::fail_locked(std::size_t i, const std::string& message, bool cancelled) {
  st_[i].phase = NodeState::kFailed;
  reports_[i].status = cancelled ? NodeReport::kCancelled : NodeReport::kFailed;
  if (!cancelled && error_.empty()) error_ = where(i) + " failed: " + message;
  stop_ = true;
  if (everywhere(i)) end_turn(i);  // nothing more starts: the turn only moves on
  release_cores(i);
  cv_.notify_all();
}

void Scheduler::fail(std::size_t i, const std::string& message, bool cancelled) {
  std::lock_guard<std::mutex> l(m_);
  fail_locked(i, message, cancelled);
}

// Called under m_ whenever something a stream node waits for changed. Nodes without streams are
// started by node_done's countdown instead.
void Scheduler::advance(std::size_t i) {
  NodeState& s = st_[i];
  if (!s.per_tick || stop_requested() || remote(i)) return;
  const ResolvedNode& n = g_.nodes[i];
  if (s.phase == NodeState::kWaiting) {
    if (!s.run) return;
    for (const auto& in : n.inputs) {
      const NodeState& p = st_[in.producer];
      if (in.out_port->kind == Port::kStream ? !p.opened : p.phase != NodeState::kDone) return;
    }
    s.phase = NodeState::kBusy;
    launch(i, kOpen);
    return;
  }
  if (s.phase != NodeState::kOpen) return;
  const bool reentrant = n.contract().is_reentrant();
  while (s.next < s.ticks && (reentrant || s.running == 0)) {
    const std::int64_t t = s.next;
    if (!mine(i, t)) {  // another rank runs it
      ++s.next;
      continue;
    }
    for (const ResolvedInput* in : s.stream_fed) {
      if (!st_[in->producer].tick_ready[static_cast<std::size_t>(t)]) return;
    }
    ++s.next;
    ++s.running;
    post(i, kTick, t);
    if (reentrant && s.running >= 2 * threads_) break;  // keep the queue short; more on completion
  }
  if (s.finished == s.ticks && s.running == 0) {
    s.phase = NodeState::kBusy;
    post(i, kClose);
  }
}

// Node i's outputs are complete: count its consumers down, or let them advance.
void Scheduler::node_done(std::size_t i) {
  st_[i].phase = NodeState::kDone;
  done_count_.fetch_add(1);
  bool streams = false;
  for (std::size_t c : g_.nodes[i].consumers) {
    NodeState& sc = st_[c];
    if (sc.per_tick) {
      streams = true;
    } else if (sc.run && !remote(c) && sc.pending.fetch_sub(1) == 1 && !stop_requested()) {
      sc.phase = NodeState::kBusy;
      if (may_keep_next && !next_here && !g_.nodes[c].uses_threads() && !everywhere(c)) {
        next_here = c;  // this thread runs it next (run_task)
      } else {
        launch(c, kSingle);
      }
    }
  }
  if (!streams) return;
  std::lock_guard<std::mutex> l(m_);
  for (std::size_t c : g_.nodes[i].consumers) advance(c);
}

void Scheduler::do_restore(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  const auto start = Clock::now();
  std::vector<cache::Output> outs(n.contract().outputs().size());
  for (std::size_t k = 0; k < outs.size(); ++k) outs[k].port = &n.contract().outputs()[k];
  try {
    const std::int64_t ticks =
        cache::read_entry(opt_.cache_dir, keys_[i], reg_, n.id, outs);
    NodeState& s = st_[i];
    {
      std::lock_guard<std::mutex> l(m_);
      s.ticks = ticks;
      for (std::size_t k = 0; k < outs.size(); ++k) {
        slot(i, k).value = std::move(outs[k].value);
        slot(i, k).packets = std::move(outs[k].packets);
      }
      s.tick_ready.assign(static_cast<std::size_t>(std::max<std::int64_t>(ticks, 0)), 1);
      s.opened = true;
    }
    if (distributed()) {  // to the ranks that need it, before its consumers here may start
      if (s.per_tick) publish_ticks(i);
      for (std::int64_t t = 0; s.per_tick && t < ticks; ++t) publish_tick(i, t);
      publish_done(i);
    }
    s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    reports_[i].status = NodeReport::kRestored;
    reports_[i].ticks = ticks;
    reports_[i].seconds = s.seconds;
    node_done(i);
  } catch (const std::exception& e) {
    fail(i, e.what(), false);
  }
}

void Scheduler::check_outputs(std::size_t i, std::int64_t tick) const {
  const Contract& c = g_.nodes[i].contract();
  for (std::size_t k = 0; k < c.outputs().size(); ++k) {
    const Port& p = c.outputs()[k];
    const OutputSlot& out = slot(i, k);
    if (tick >= 0 && p.kind == Port::kStream &&
        out.packets[static_cast<std::size_t>(tick)].empty()) {
      throw Error("emitted no packet on stream output '" + p.name + "' for tick " +
                  std::to_string(tick) + " (each tick must emit one)");
    }
    if (tick < 0 && p.kind == Port::kValue && out.value.empty()) {
      throw Error("finished without setting its value output '" + p.name + "'");
    }
  }
}

// A node without streams: open, process, close in one task.
void Scheduler::do_single(std::size_t i) {
  NodeState& s = st_[i];
  const auto start = Clock::now();
  try {
    if (stop_requested()) throw Cancelled();
    s.node = g_.nodes[i].type->factory();
    NodeContext ctx(*this, i, -1);
    s.node->open(ctx);
    s.node->process(ctx);
    s.node->close(ctx);
    check_outputs(i, -1);
  } catch (const Cancelled&) {
    fail(i, "cancelled", true);
    return;
  } catch (const std::exception& e) {
    fail(i, e.what(), false);
    return;
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  finish_node(i);
}

void Scheduler::do_open(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  NodeState& s = st_[i];
  s.started = Clock::now();
  try {
    {
      std::lock_guard<std::mutex> l(m_);
      std::int64_t ticks = -1;
      for (const ResolvedInput* in : s.stream_fed) {
        const std::int64_t t = st_[in->producer].ticks;
        if (ticks >= 0 && t != ticks) {
          throw Error("its stream inputs carry different numbers of ticks (" +
                      std::to_string(ticks) + " and " + std::to_string(t) + " on '" +
                      in->port->name + "')");
        }
        ticks = t;
      }
      s.ticks = ticks;
    }
    s.node = n.type->factory();
    NodeContext ctx(*this, i, -1);
    s.node->open(ctx);
    std::lock_guard<std::mutex> l(m_);
    if (s.ticks < 0) {
      if (s.stream_fed.empty() && n.contract().has_stream_output()) {
        throw Error("is a stream source but did not call ctx.set_ticks(n) in open()");
      }
      s.ticks = 1;  // stream ports fed only by side inputs: one tick
    }
    for (std::size_t k = 0; k < n.contract().outputs().size(); ++k) {
      if (n.contract().outputs()[k].kind == Port::kStream) {
        slot(i, k).packets.resize(static_cast<std::size_t>(s.ticks));
      }
    }
    s.tick_ready.assign(static_cast<std::size_t>(s.ticks), 0);
    reports_[i].ticks = s.ticks;
    s.phase = NodeState::kOpen;
    s.opened = true;
    if (distributed()) {
      if (!dist_->shared(i)) publish_ticks(i);
      dist_opened(i);
    }
    for (std::size_t c : n.consumers) advance(c);  // they may open now that ticks are known
    advance(i);
  } catch (const Cancelled&) {
    fail(i, "cancelled", true);
  } catch (const std::exception& e) {
    fail(i, std::string("in open(): ") + e.what(), false);
  }
}

void Scheduler::do_tick(std::size_t i, std::int64_t t) {
  const ResolvedNode& n = g_.nodes[i];
  NodeState& s = st_[i];
  try {
    if (stop_) throw Cancelled();
    NodeContext ctx(*this, i, t);
    s.node->process(ctx);
    check_outputs(i, t);
    if (distributed()) publish_tick(i, t);
  } catch (const Cancelled&) {
    std::lock_guard<std::mutex> l(m_);
    --s.running;
    fail_locked(i, "cancelled", true);
    return;
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(m_);
    --s.running;
    fail_locked(i, "on tick " + std::to_string(t) + ": " + e.what(), false);
    return;
  }
  std::lock_guard<std::mutex> l(m_);
  --s.running;
  ++s.finished;
  s.tick_ready[static_cast<std::size_t>(t)] = 1;
  const double elapsed = std::chrono::duration<double>(Clock::now() - s.started).count();
  // This rank's own ticks (all of them in one process; t mod size == rank when shared).
  const std::int64_t own = distributed() && dist_->shared(i)
                               ? (s.ticks + size_ - 1 - rank_) / size_
                               : s.ticks;
  ++s.own_finished;
  if (own >= 20 && (s.own_finished == own || elapsed - s.last_progress_s > 0.5)) {
    s.last_progress_s = elapsed;
    progress(i, static_cast<double>(s.own_finished), static_cast<double>(own), "ticks");
  }
  for (std::size_t c : n.consumers) advance(c);
  advance(i);
}

void Scheduler::do_close(std::size_t i) {
  NodeState& s = st_[i];
  try {
    NodeContext ctx(*this, i, -1);
    s.node->close(ctx);
    check_outputs(i, -1);
  } catch (const Cancelled&) {
    fail(i, "cancelled", true);
    return;
  } catch (const std::exception& e) {
    fail(i, std::string("in close(): ") + e.what(), false);
    return;
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - s.started).count();
  finish_node(i);
}

// Stores a finished node's outputs before anyone is told: a run stopped now keeps a complete
// entry or none.
void Scheduler::store_in_cache(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  const NodeState& s = st_[i];
  std::vector<cache::Output> outs(n.contract().outputs().size());
  for (std::size_t k = 0; k < outs.size(); ++k) {
    outs[k].port = &n.contract().outputs()[k];
    outs[k].value = slot(i, k).value;
    if (outs[k].port->kind == Port::kStream) outs[k].packets = slot(i, k).packets;
  }
  const bool rerun = std::find(opt_.rerun.begin(), opt_.rerun.end(), n.id) != opt_.rerun.end();
  cache::write_entry(opt_.cache_dir, keys_[i], n.id, n.contract(), s.per_tick ? s.ticks : -1,
                     outs, rerun, made_on_);
}

void Scheduler::finish_node(std::size_t i) {
  NodeState& s = st_[i];
  s.node.reset();
  if (!keys_[i].empty() && use_cache() && !stop_) {
    // An entry that cannot be written (a full disk, a serializer that throws) fails the node:
    // a warning would scroll by, and every later run would silently compute it again.
    try {
      store_in_cache(i);
    } catch (const std::exception& e) {
      fail(i, std::string("its outputs cannot be cached: ") + e.what(), false);
      return;
    }
  }
  if (!s.per_tick) s.ticks = -1;
  if (distributed()) {  // what other ranks need of it, and (not on rank 0) its files
    try {
      if (dist_->owner[i] >= 0) publish_done(i);  // a data-parallel node's are everywhere
      if (!dist_->everywhere(i)) ship_artifacts(i);
    } catch (const std::exception& e) {
      fail(i, std::string("sending its outputs: ") + e.what(), false);
      return;
    }
  }
  reports_[i].status = NodeReport::kRan;
  reports_[i].seconds = s.seconds;
  if (everywhere(i)) end_turn(i);
  release_cores(i);  // before its consumers are told: the nodes waiting longest go first
  node_done(i);
}

}  // namespace cmpflow::detail
