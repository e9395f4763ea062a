#include "cmpflow/executor.hpp"

#include <sys/utsname.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "cache.hpp"
#include "cmpflow/hash.hpp"

namespace cmpflow {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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

std::vector<std::string> cache_keys(const ResolvedGraph& g) {
  std::vector<std::string> keys(g.nodes.size());
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const ResolvedNode& n = g.nodes[i];
    const Contract& c = n.contract();
    bool cacheable = c.is_cacheable();
    for (const auto& in : n.inputs) cacheable = cacheable && !keys[in.producer].empty();
    if (!cacheable) continue;
    Sha256 h;
    h.field("cmpflow-node-key-1").field(c.type()).field(std::to_string(c.node_version()));
    h.field(n.type->plugin ? n.type->plugin->version : "");
    h.field(n.type->plugin ? n.type->plugin->build_hash : "");
    for (const auto& [k, v] : n.params.all()) h.field(k).field(to_string(v));
    h.field(std::to_string(n.seed));
    if (const auto& fingerprint = c.fingerprint_fn()) {
      std::string extra;
      try {
        extra = fingerprint(n.params);
      } catch (const std::exception& e) {
        throw Error("node '" + n.id + "' (" + c.type() + "): cannot compute its cache key: " +
                    e.what());
      }
      h.field("fingerprint").field(extra);
    }
    for (const auto& in : n.inputs) {
      h.field(in.port->name).field(keys[in.producer]).field(in.out_port->name);
    }
    keys[i] = h.hex();
  }
  return keys;
}

namespace {

// ---- a small thread pool ----
// A task posted by a worker while it runs a task is not announced at once: the worker takes the
// next task itself when it finishes, and wakes others only for the tasks beyond that one. So a
// chain of nodes runs on one warm thread, and a fan-out still spreads over all of them.
class Pool {
 public:
  explicit Pool(int n) {
    for (int i = 0; i < n; ++i) workers_.emplace_back([this] { loop(); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> l(m_);
      quit_ = true;
    }
    cv_.notify_all();
    for (auto& w : workers_) w.join();
  }
  void post(std::function<void()> f) {
    {
      std::lock_guard<std::mutex> l(m_);
      q_.push_back(std::move(f));
    }
    if (current_ == this) {
      ++posted_;
    } else {
      cv_.notify_one();
    }
  }

 private:
  void loop() {
    current_ = this;
    for (;;) {
      std::function<void()> f;
      {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait(l, [&] { return quit_ || !q_.empty(); });
        if (q_.empty()) return;
        f = std::move(q_.front());
        q_.pop_front();
      }
      posted_ = 0;
      f();
      for (int k = 1; k < posted_ && k < static_cast<int>(workers_.size()); ++k) cv_.notify_one();
    }
  }
  static thread_local Pool* current_;
  static thread_local int posted_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> q_;
  std::vector<std::thread> workers_;
  bool quit_ = false;
};
thread_local Pool* Pool::current_ = nullptr;
thread_local int Pool::posted_ = 0;

int thread_index() {
  static std::atomic<int> next{0};
  thread_local int id = next++;
  return id;
}

struct TraceEvent {
  std::string name, cat;
  double ts_us, dur_us;
  int tid;
};

std::string utc_stamp(bool compact) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, compact ? "%Y%m%dT%H%M%SZ" : "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += c;
    }
  }
  return o;
}

std::string git_revision(const std::vector<fs::path>& files) {
  if (files.empty()) return "";
  fs::path dir = files.front().parent_path();
  if (dir.empty()) dir = ".";
  const std::string cmd = "git -C '" + dir.string() + "' rev-parse HEAD 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  char buf[64] = {0};
  std::string out;
  if (std::fgets(buf, sizeof buf, p) != nullptr) out = buf;
  pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

class Run;

struct NodeState {
  enum Phase { kWaiting, kBusy, kOpen, kDone, kSkipped, kFailed };
  Phase phase = kWaiting;
  bool run = false;      // execute (not cached)
  bool restore = false;  // restore from the cache
  std::unique_ptr<Node> node;
  bool per_tick = false;  // process() once per tick
  std::int64_t ticks = -1;
  std::int64_t next = 0, running = 0, finished = 0;
  std::vector<Value> values;                 // by output index
  std::vector<std::vector<Value>> packets;   // by output index, then tick
  std::vector<char> tick_ready;
  std::vector<const ResolvedInput*> stream_fed;
  bool opened = false;  // ticks known and packet slots allocated (consumers may open)
  Clock::time_point started;
  bool started_set = false;
  double seconds = 0;
  double last_progress_s = 0;
};

class NodeContext : public Context {
 public:
  NodeContext(Run& run, std::size_t index, std::int64_t tick) : run_(run), index_(index), tick_(tick) {}
  bool has_input(const std::string& port) const override;
  const Value& input(const std::string& port) const override;
  void output(const std::string& port, Value value) override;
  void set_ticks(std::int64_t n) override;
  std::int64_t ticks() const override;
  std::int64_t tick() const override { return tick_; }
  std::uint64_t seed() const override;
  fs::path artifacts_dir() const override;
  int threads() const override;
  void progress(double done, double total, const std::string& message) override;
  void log(const std::string& message) override;
  bool stop_requested() const override;

 protected:
  const Params& params_() const override;
  const std::string& node_id_() const override;
  const TypeInfo& output_type(const std::string& port) const override;
  const TypeInfo& type(const std::string& name) const override;

 private:
  Run& run_;
  std::size_t index_;
  std::int64_t tick_;
};

class Run {
 public:
  Run(const ResolvedGraph& g, const Registry& reg, const RunOptions& opt)
      : g_(g), reg_(reg), opt_(opt), st_(g.nodes.size()), t0_(Clock::now()) {}

  RunResult execute();

  // Used by NodeContext.
  const ResolvedGraph& g_;
  const Registry& reg_;
  const RunOptions& opt_;
  std::vector<NodeState> st_;
  fs::path run_dir_;
  int threads_ = 1;
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::mutex log_m_;
  std::ofstream log_file_;

  void log_line(const std::string& node, const std::string& msg) {
    std::lock_guard<std::mutex> l(log_m_);
    if (log_file_.is_open()) log_file_ << "[" << node << "] " << msg << "\n" << std::flush;
    if (opt_.progress) opt_.progress->log(node, msg);
  }
  void progress(const std::string& node, double done, double total, const std::string& msg) {
    std::lock_guard<std::mutex> l(log_m_);
    if (opt_.progress) opt_.progress->progress(node, done, total, msg);
  }
  std::string where(std::size_t i) const {
    const ResolvedNode& n = g_.nodes[i];
    const std::string w = n.where.str();
    return "node '" + n.id + "' (" + n.contract().type() + (w.empty() ? "" : ", " + w) + ")";
  }

 private:
  void plan(std::vector<std::string>& keys, std::vector<NodeReport>& reports);
  void advance(std::size_t i);  // under m_
  void post(std::size_t i, std::function<void()> body, const char* what, std::int64_t tick);
  void fail(std::size_t i, const std::string& msg, bool cancelled);
  void do_restore(std::size_t i);
  void do_open(std::size_t i);
  void do_tick(std::size_t i, std::int64_t tick);
  void do_close(std::size_t i);
  void do_single(std::size_t i);
  void finish_node(std::size_t i);  // after close succeeded, outside m_
  void check_outputs(std::size_t i, std::int64_t tick);
  void write_manifest(const std::string& status, const RunResult* result);

  std::unique_ptr<Pool> pool_;
  std::vector<std::thread> own_threads_;
  std::condition_variable cv_;
  int active_ = 0;
  std::size_t done_count_ = 0;
  std::string error_;
  bool interrupted_ = false;
  std::vector<std::string> keys_;
  std::vector<NodeReport>* reports_ = nullptr;
  Clock::time_point t0_;
  std::mutex trace_m_;
  std::vector<TraceEvent> trace_;
};

// ---- NodeContext ----

const ResolvedInput* find_in(const ResolvedNode& n, const std::string& port) {
  return n.find_input(port);
}

bool NodeContext::has_input(const std::string& port) const {
  return find_in(run_.g_.nodes[index_], port) != nullptr;
}

const Value& NodeContext::input(const std::string& port) const {
  const ResolvedNode& n = run_.g_.nodes[index_];
  const ResolvedInput* in = find_in(n, port);
  if (in == nullptr) {
    if (n.contract().find_input(port) == nullptr) {
      std::vector<std::string> names;
      for (const auto& p : n.contract().inputs()) names.push_back(p.name);
      throw Error("node reads input '" + port + "', which its contract does not declare" +
                  did_you_mean(port, names));
    }
    throw Error("optional input '" + port + "' is not wired (check has_input() first)");
  }
  const NodeState& p = run_.st_[in->producer];
  if (in->out_port->kind == Port::kStream) {
    if (tick_ < 0) {
      throw Error("input '" + port + "' is a stream: read it in process(), not in open() or close()");
    }
    return p.packets[in->out_index][static_cast<std::size_t>(tick_)];
  }
  return p.values[in->out_index];
}

void NodeContext::output(const std::string& port, Value value) {
  const Contract& c = run_.g_.nodes[index_].contract();
  const Port* out = c.find_output(port);
  if (out == nullptr) {
    std::vector<std::string> names;
    for (const auto& p : c.outputs()) names.push_back(p.name);
    throw Error("node writes output '" + port + "', which its contract does not declare" +
                did_you_mean(port, names));
  }
  if (value.empty()) throw Error("output '" + port + "' was given an empty value");
  if (out->type != "Any" && value.type_name() != out->type) {
    throw Error("output '" + port + "' is declared " + out->type + " but was given a " +
                value.type_name());
  }
  const std::size_t idx = static_cast<std::size_t>(out - c.outputs().data());
  NodeState& s = run_.st_[index_];
  if (out->kind == Port::kValue) {
    // A node without streams runs in one task; per-tick nodes may set values from any tick.
    std::unique_lock<std::mutex> l(run_.m_, std::defer_lock);
    if (s.per_tick) l.lock();
    if (!s.values[idx].empty()) throw Error("value output '" + port + "' was set twice");
    s.values[idx] = std::move(value);
    return;
  }
  if (tick_ < 0) {
    throw Error("stream output '" + port + "' is written in process(), one packet per tick");
  }
  Value& slot = s.packets[idx][static_cast<std::size_t>(tick_)];
  if (!slot.empty()) {
    throw Error("stream output '" + port + "' got two packets on tick " + std::to_string(tick_));
  }
  slot = std::move(value);
}

void NodeContext::set_ticks(std::int64_t n) {
  NodeState& s = run_.st_[index_];
  if (tick_ >= 0 || s.phase != NodeState::kBusy || (s.ticks >= 0 && !s.stream_fed.empty())) {
    throw Error("set_ticks() is for stream sources, in open()");
  }
  if (n < 0) throw Error("set_ticks(" + std::to_string(n) + "): the count must be >= 0");
  s.ticks = n;
}

std::int64_t NodeContext::ticks() const { return run_.st_[index_].ticks; }

std::uint64_t NodeContext::seed() const {
  const std::uint64_t s = run_.g_.nodes[index_].seed;
  return tick_ < 0 ? s : tick_seed(s, tick_);
}

fs::path NodeContext::artifacts_dir() const {
  fs::path d = run_.run_dir_ / run_.g_.nodes[index_].id;
  fs::create_directories(d);
  return d;
}

int NodeContext::threads() const { return run_.threads_; }

void NodeContext::progress(double done, double total, const std::string& message) {
  run_.progress(run_.g_.nodes[index_].id, done, total, message);
}

void NodeContext::log(const std::string& message) {
  run_.log_line(run_.g_.nodes[index_].id, message);
}

bool NodeContext::stop_requested() const {
  return run_.stop_.load() || (run_.opt_.interrupt != nullptr && run_.opt_.interrupt->load());
}

const Params& NodeContext::params_() const { return run_.g_.nodes[index_].params; }
const std::string& NodeContext::node_id_() const { return run_.g_.nodes[index_].id; }

const TypeInfo& NodeContext::output_type(const std::string& port) const {
  const Contract& c = run_.g_.nodes[index_].contract();
  const Port* out = c.find_output(port);
  if (out == nullptr) {
    std::vector<std::string> names;
    for (const auto& p : c.outputs()) names.push_back(p.name);
    throw Error("node writes output '" + port + "', which its contract does not declare" +
                did_you_mean(port, names));
  }
  return run_.reg_.type(out->type);
}

const TypeInfo& NodeContext::type(const std::string& name) const { return run_.reg_.type(name); }

// ---- Run ----

void Run::plan(std::vector<std::string>& keys, std::vector<NodeReport>& reports) {
  // Keys are only worth hashing when there is a cache to look them up in.
  keys = opt_.cache_dir.empty() ? std::vector<std::string>(g_.nodes.size()) : cache_keys(g_);
  std::vector<char> is_output(g_.nodes.size(), 0);
  for (const auto& o : g_.outputs) is_output[o.node] = 1;
  std::set<std::string> rerun(opt_.rerun.begin(), opt_.rerun.end());
  for (const auto& id : opt_.rerun) (void)g_.index_of(id);  // throws with "did you mean"

  std::vector<char> cached(g_.nodes.size(), 0);
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    const ResolvedNode& n = g_.nodes[i];
    NodeReport& r = reports[i];
    r.id = n.id;
    r.type = n.contract().type();
    if (opt_.cache_dir.empty()) continue;  // no cache: nothing to look up, no reason to give
    bool serializable = true;
    for (const auto& p : n.contract().outputs()) {
      const TypeInfo* t = reg_.find_type(p.type);
      serializable = serializable && t != nullptr && t->serializable();
    }
    if (keys[i].empty() || !serializable) {
      keys[i].clear();  // nothing downstream may trust a key built on it either
      r.reason = !n.contract().is_cacheable() ? "its contract says uncacheable"
                 : !serializable             ? "an output type has no serializer"
                                             : "an upstream node is uncacheable";
      continue;
    }
    r.key = keys[i];
    if (rerun.count(n.id)) {
      r.reason = "--rerun " + n.id;
    } else if (!opt_.use_cache) {
      r.reason = "--no-cache";
    } else if (cache::has_entry(opt_.cache_dir, keys[i])) {
      cached[i] = 1;
      r.reason = "restored from the cache (key " + keys[i].substr(0, 12) + ")";
    } else {
      r.reason = "not in the cache (key " + keys[i].substr(0, 12) + ")";
    }
  }
  // Recompute keys downstream of an unserializable node.
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    for (const auto& in : g_.nodes[i].inputs) {
      if (keys[in.producer].empty() && !keys[i].empty()) {
        keys[i].clear();
        reports[i].key.clear();
        cached[i] = 0;
        reports[i].reason = "an upstream node is uncacheable";
      }
    }
  }
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) st_[i].run = !cached[i];
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (!cached[i]) continue;
    bool needed = is_output[i];
    for (std::size_t c : g_.nodes[i].consumers) needed = needed || st_[c].run;
    st_[i].restore = needed;
    if (!needed) {
      st_[i].phase = NodeState::kSkipped;
      reports[i].status = NodeReport::kSkipped;
      reports[i].reason = "cached, and nothing that runs needs its outputs";
    }
  }
}

void Run::post(std::size_t i, std::function<void()> body, const char* what, std::int64_t tick) {
  ++active_;
  auto task = [this, i, body = std::move(body), what, tick] {
    const auto start = Clock::now();
    body();
    const auto end = Clock::now();
    if (!opt_.trace_file.empty()) {
      std::lock_guard<std::mutex> l(trace_m_);
      std::string name = g_.nodes[i].id;
      if (tick >= 0) name += " #" + std::to_string(tick);
      trace_.push_back({name, what,
                        std::chrono::duration<double, std::micro>(start - t0_).count(),
                        std::chrono::duration<double, std::micro>(end - start).count(),
                        thread_index()});
    }
    std::lock_guard<std::mutex> l(m_);
    if (--active_ == 0 || stop_) cv_.notify_all();
  };
  if (g_.nodes[i].contract().needs_own_thread()) {
    own_threads_.emplace_back(std::move(task));
  } else {
    pool_->post(std::move(task));
  }
}

void Run::fail(std::size_t i, const std::string& msg, bool cancelled) {
  // under m_
  NodeState& s = st_[i];
  s.phase = NodeState::kFailed;
  (*reports_)[i].status = cancelled ? NodeReport::kCancelled : NodeReport::kFailed;
  if (!cancelled && error_.empty()) error_ = where(i) + " failed: " + msg;
  stop_ = true;
  cv_.notify_all();
}

// Starts whatever node i can do now. Called under m_ whenever something it waits for changed.
void Run::advance(std::size_t i) {
  NodeState& s = st_[i];
  if (stop_ || (opt_.interrupt && opt_.interrupt->load())) return;
  const ResolvedNode& n = g_.nodes[i];
  if (s.phase == NodeState::kWaiting) {
    if (s.restore) {
      s.phase = NodeState::kBusy;
      post(i, [this, i] { do_restore(i); }, "restore", -1);
      return;
    }
    if (!s.run) return;
    for (const auto& in : n.inputs) {
      const NodeState& p = st_[in.producer];
      if (in.out_port->kind == Port::kStream) {
        if (!p.opened) return;
      } else if (p.phase != NodeState::kDone) {
        return;
      }
    }
    s.phase = NodeState::kBusy;
    if (!s.per_tick) {
      post(i, [this, i] { do_single(i); }, "node", -1);
    } else {
      post(i, [this, i] { do_open(i); }, "open", -1);
    }
    return;
  }
  if (s.phase != NodeState::kOpen) return;
  const bool reentrant = n.contract().is_reentrant();
  while (s.next < s.ticks && (reentrant || s.running == 0)) {
    const std::int64_t t = s.next;
    for (const ResolvedInput* in : s.stream_fed) {
      if (!st_[in->producer].tick_ready[static_cast<std::size_t>(t)]) return;
    }
    ++s.next;
    ++s.running;
    post(i, [this, i, t] { do_tick(i, t); }, "tick", t);
    if (reentrant && s.running >= 2 * threads_) break;  // keep the queue short; more on completion
  }
  if (s.finished == s.ticks && s.running == 0) {
    s.phase = NodeState::kBusy;
    post(i, [this, i] { do_close(i); }, "close", -1);
  }
}

void Run::do_restore(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  const auto start = Clock::now();
  std::vector<cache::Output> outs(n.contract().outputs().size());
  for (std::size_t k = 0; k < outs.size(); ++k) outs[k].port = &n.contract().outputs()[k];
  try {
    const std::int64_t ticks = cache::read_entry(opt_.cache_dir, keys_[i], reg_, n.contract(), outs);
    std::lock_guard<std::mutex> l(m_);
    NodeState& s = st_[i];
    s.ticks = ticks;
    s.values.resize(outs.size());
    s.packets.resize(outs.size());
    for (std::size_t k = 0; k < outs.size(); ++k) {
      s.values[k] = std::move(outs[k].value);
      s.packets[k] = std::move(outs[k].packets);
    }
    s.tick_ready.assign(static_cast<std::size_t>(std::max<std::int64_t>(ticks, 0)), 1);
    s.phase = NodeState::kDone;
    s.opened = true;
    s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    (*reports_)[i].status = NodeReport::kRestored;
    (*reports_)[i].ticks = ticks;
    (*reports_)[i].seconds = s.seconds;
    ++done_count_;
    for (std::size_t c : n.consumers) advance(c);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, e.what(), false);
  }
}

void Run::check_outputs(std::size_t i, std::int64_t tick) {
  const Contract& c = g_.nodes[i].contract();
  const NodeState& s = st_[i];
  for (std::size_t k = 0; k < c.outputs().size(); ++k) {
    const Port& p = c.outputs()[k];
    if (tick >= 0 && p.kind == Port::kStream && s.packets[k][static_cast<std::size_t>(tick)].empty()) {
      throw Error("emitted no packet on stream output '" + p.name + "' for tick " +
                  std::to_string(tick) + " (each tick must emit one)");
    }
    if (tick < 0 && p.kind == Port::kValue && s.values[k].empty()) {
      throw Error("finished without setting its value output '" + p.name + "'");
    }
  }
}

// A node without streams: open, process, close in one task.
void Run::do_single(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  NodeState& s = st_[i];
  const auto start = Clock::now();
  try {
    s.node = n.type->factory();
    NodeContext ctx(*this, i, -1);
    s.node->open(ctx);
    s.node->process(ctx);
    s.node->close(ctx);
    check_outputs(i, -1);
  } catch (const Cancelled&) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, "cancelled", true);
    return;
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, e.what(), false);
    return;
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  finish_node(i);
}

void Run::do_open(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  NodeState& s = st_[i];
  s.started = Clock::now();
  try {
    std::int64_t ticks = -1;
    {
      std::lock_guard<std::mutex> l(m_);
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
    for (auto& p : s.packets) p.resize(static_cast<std::size_t>(s.ticks));
    s.tick_ready.assign(static_cast<std::size_t>(s.ticks), 0);
    (*reports_)[i].ticks = s.ticks;
    s.phase = NodeState::kOpen;
    s.opened = true;
    for (std::size_t c : n.consumers) advance(c);  // they may open now that ticks are known
    advance(i);
  } catch (const Cancelled&) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, "cancelled", true);
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, std::string("in open(): ") + e.what(), false);
  }
}

void Run::do_tick(std::size_t i, std::int64_t t) {
  const ResolvedNode& n = g_.nodes[i];
  NodeState& s = st_[i];
  try {
    if (stop_) throw Cancelled();
    NodeContext ctx(*this, i, t);
    s.node->process(ctx);
    check_outputs(i, t);
  } catch (const Cancelled&) {
    std::lock_guard<std::mutex> l(m_);
    --s.running;
    fail(i, "cancelled", true);
    return;
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(m_);
    --s.running;
    fail(i, "on tick " + std::to_string(t) + ": " + e.what(), false);
    return;
  }
  std::lock_guard<std::mutex> l(m_);
  --s.running;
  ++s.finished;
  s.tick_ready[static_cast<std::size_t>(t)] = 1;
  const double elapsed = std::chrono::duration<double>(Clock::now() - s.started).count();
  if (s.ticks >= 20 && (s.finished == s.ticks || elapsed - s.last_progress_s > 0.5)) {
    s.last_progress_s = elapsed;
    progress(n.id, static_cast<double>(s.finished), static_cast<double>(s.ticks), "ticks");
  }
  for (std::size_t c : n.consumers) advance(c);
  advance(i);
}

void Run::do_close(std::size_t i) {
  NodeState& s = st_[i];
  try {
    NodeContext ctx(*this, i, -1);
    s.node->close(ctx);
    check_outputs(i, -1);
  } catch (const Cancelled&) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, "cancelled", true);
    return;
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> l(m_);
    fail(i, std::string("in close(): ") + e.what(), false);
    return;
  }
  s.seconds = std::chrono::duration<double>(Clock::now() - s.started).count();
  finish_node(i);
}

void Run::finish_node(std::size_t i) {
  const ResolvedNode& n = g_.nodes[i];
  NodeState& s = st_[i];
  s.node.reset();
  // Store in the cache before telling anyone: a run stopped now keeps a complete entry or none.
  if (!keys_[i].empty() && opt_.use_cache && !opt_.cache_dir.empty() && !stop_) {
    try {
      std::vector<cache::Output> outs(n.contract().outputs().size());
      for (std::size_t k = 0; k < outs.size(); ++k) {
        outs[k].port = &n.contract().outputs()[k];
        outs[k].value = s.values[k];
        if (outs[k].port->kind == Port::kStream) outs[k].packets = s.packets[k];
      }
      cache::write_entry(opt_.cache_dir, keys_[i], n.id, n.contract(), s.per_tick ? s.ticks : -1,
                         outs);
    } catch (const std::exception& e) {
      log_line(n.id, std::string("warning: not cached: ") + e.what());
    }
  }
  std::lock_guard<std::mutex> l(m_);
  s.phase = NodeState::kDone;
  if (!s.per_tick) s.ticks = -1;
  (*reports_)[i].status = NodeReport::kRan;
  (*reports_)[i].seconds = s.seconds;
  ++done_count_;
  for (std::size_t c : n.consumers) advance(c);
}

void Run::write_manifest(const std::string& status, const RunResult* result) {
  if (!opt_.write_run_dir) return;
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "graph" << YAML::Value << g_.name;
  e << YAML::Key << "graph_hash" << YAML::Value << g_.hash();
  e << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : g_.files) e << f.string();
  e << YAML::EndSeq;
  e << YAML::Key << "status" << YAML::Value << status;
  if (result && !result->error.empty()) e << YAML::Key << "error" << YAML::Value << result->error;
  e << YAML::Key << "seed" << YAML::Value << g_.seed;
  e << YAML::Key << "args" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : g_.args) e << YAML::Key << k << YAML::Value << v;
  e << YAML::EndMap;
  e << YAML::Key << "threads" << YAML::Value << threads_;
  e << YAML::Key << "framework_version" << YAML::Value << CMPFLOW_VERSION;
  e << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : reg_.plugins()) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p->name
      << YAML::Key << "version" << YAML::Value << p->version;
    if (!p->file.empty()) e << YAML::Key << "file" << YAML::Value << p->file.string();
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  const std::string rev = git_revision(g_.files);
  if (!rev.empty()) e << YAML::Key << "git_revision" << YAML::Value << rev;
  utsname u{};
  uname(&u);
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  e << YAML::Key << "machine" << YAML::Value << YAML::BeginMap << YAML::Key << "host"
    << YAML::Value << host << YAML::Key << "system" << YAML::Value
    << std::string(u.sysname) + " " + u.release + " " + u.machine << YAML::Key << "cores"
    << YAML::Value << std::thread::hardware_concurrency() << YAML::EndMap;
  for (const auto& [k, v] : opt_.manifest_extra) e << YAML::Key << k << YAML::Value << v;
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginMap;
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    e << YAML::Key << g_.nodes[i].id << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "type" << YAML::Value << g_.nodes[i].contract().type();
    e << YAML::Key << "seed" << YAML::Value << g_.nodes[i].seed;
    if (result) {
      const NodeReport& r = result->nodes[i];
      e << YAML::Key << "status" << YAML::Value << to_string(r.status);
      if (!r.key.empty()) e << YAML::Key << "key" << YAML::Value << r.key;
      e << YAML::Key << "seconds" << YAML::Value << r.seconds;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  e << YAML::EndMap;
  const fs::path tmp = run_dir_ / "manifest.yaml.tmp";
  {
    std::ofstream out(tmp);
    out << e.c_str() << "\n";
  }
  fs::rename(tmp, run_dir_ / "manifest.yaml");
}

RunResult Run::execute() {
  RunResult result;
  result.nodes.resize(g_.nodes.size());
  reports_ = &result.nodes;
  threads_ = opt_.threads > 0 ? opt_.threads
                              : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  try {
    plan(keys_, result.nodes);
  } catch (const std::exception& e) {
    result.error = e.what();
    return result;
  }
  // Run directory.
  if (opt_.write_run_dir) {
    run_dir_ = opt_.run_dir;
    if (run_dir_.empty()) {
      const fs::path base = opt_.runs_root / g_.name / utc_stamp(true);
      run_dir_ = base;
      for (int k = 1; fs::exists(run_dir_); ++k) run_dir_ = base.string() + "-" + std::to_string(k);
    }
    fs::create_directories(run_dir_);
    std::ofstream(run_dir_ / "graph.yaml") << g_.to_yaml();
    log_file_.open(run_dir_ / "log.txt");
    write_manifest("running", nullptr);
  } else {
    run_dir_ = fs::temp_directory_path() / ("cmpflow-" + std::to_string(getpid()));
  }
  result.run_dir = opt_.write_run_dir ? run_dir_ : fs::path();
  if (!opt_.cache_dir.empty() && opt_.use_cache) cache::clean_stale_temps(opt_.cache_dir);

  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    const ResolvedNode& n = g_.nodes[i];
    NodeState& s = st_[i];
    for (const auto& in : n.inputs) {
      if (in.out_port->kind == Port::kStream) s.stream_fed.push_back(&in);
    }
    s.per_tick = n.contract().has_stream_output() || n.contract().has_stream_input();
    s.values.resize(n.contract().outputs().size());
    s.packets.resize(n.contract().outputs().size());
  }

  pool_ = std::make_unique<Pool>(threads_);
  {
    std::unique_lock<std::mutex> l(m_);
    for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
      if (st_[i].phase == NodeState::kSkipped) ++done_count_;
    }
    for (std::size_t i = 0; i < g_.nodes.size(); ++i) advance(i);
    for (;;) {
      cv_.wait_for(l, std::chrono::milliseconds(50));
      if (opt_.interrupt && opt_.interrupt->load()) {
        interrupted_ = true;  // nodes may have seen the flag and stopped before this loop did
        stop_ = true;
      }
      if (active_ == 0) break;
    }
    if (opt_.interrupt && opt_.interrupt->load()) interrupted_ = true;
  }
  for (auto& t : own_threads_) t.join();
  pool_.reset();

  result.interrupted = interrupted_;
  const bool all_done = done_count_ == g_.nodes.size();
  if (!error_.empty()) {
    result.error = error_;
  } else if (interrupted_) {
    result.error = "interrupted (SIGINT): stopped cleanly; nodes that finished before it are cached";
  } else if (!all_done) {
    result.error = "internal error: the run stalled with nodes left to run";
  }
  result.ok = result.error.empty();
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (result.nodes[i].status == NodeReport::kNotRun && st_[i].phase == NodeState::kDone) {
      result.nodes[i].status = NodeReport::kRan;
    }
  }
  if (result.ok) {
    for (const auto& o : g_.outputs) {
      const NodeState& s = st_[o.node];
      const Port& p = g_.nodes[o.node].contract().outputs()[o.out_index];
      OutputData d;
      d.stream = p.kind == Port::kStream;
      if (d.stream) {
        d.packets = s.packets[o.out_index];
      } else {
        d.value = s.values[o.out_index];
      }
      result.outputs[o.name] = std::move(d);
    }
  }
  if (opt_.write_run_dir) {
    std::ofstream t(run_dir_ / "timings.csv");
    t << "node,type,status,seconds,ticks\n";
    for (const auto& r : result.nodes) {
      t << r.id << "," << r.type << "," << to_string(r.status) << "," << r.seconds << ","
        << r.ticks << "\n";
    }
    if (!result.ok) log_line("run", result.error);
    write_manifest(result.ok ? "ok" : interrupted_ ? "interrupted" : "failed", &result);
  }
  if (!opt_.trace_file.empty()) {
    std::ofstream out(opt_.trace_file);
    out << "{\"traceEvents\":[\n";
    for (std::size_t k = 0; k < trace_.size(); ++k) {
      const TraceEvent& ev = trace_[k];
      out << (k ? ",\n" : "") << "{\"name\":\"" << json_escape(ev.name) << "\",\"cat\":\""
          << ev.cat << "\",\"ph\":\"X\",\"pid\":1,\"tid\":" << ev.tid << ",\"ts\":" << ev.ts_us
          << ",\"dur\":" << ev.dur_us << "}";
    }
    out << "\n],\"displayTimeUnit\":\"ms\"}\n";
  }
  if (opt_.progress) opt_.progress->finish();
  return result;
}

}  // namespace

RunResult run_graph(const ResolvedGraph& graph, const Registry& registry, const RunOptions& options) {
  Run run(graph, registry, options);
  return run.execute();
}

}  // namespace cmpflow
