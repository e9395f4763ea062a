#include "node_context.hpp"

#include "scheduler.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

bool NodeContext::has_input(const std::string& port) const {
  return run_.graph().nodes[index_].find_input(port) != nullptr;
}

const Value& NodeContext::input(const std::string& port) const {
  const ResolvedNode& n = run_.graph().nodes[index_];
  const ResolvedInput* in = n.find_input(port);
  if (in == nullptr) {
    if (n.contract().find_input(port) == nullptr) {
      std::vector<std::string> names;
      for (const auto& p : n.contract().inputs()) names.push_back(p.name);
      throw Error("node reads input '" + port + "', which its contract does not declare" +
                  did_you_mean(port, names));
    }
    throw Error("optional input '" + port + "' is not wired (check has_input() first)");
  }
  if (in->out_port->kind == Port::kStream) {
    if (tick_ < 0) {
      throw Error("input '" + port + "' is a stream: read it in process(), not in open() or close()");
    }
    return run_.packet_of(*in, tick_);
  }
  return run_.value_of(*in);
}

const Port& NodeContext::declared_output(const std::string& port) const {
  const Contract& c = run_.graph().nodes[index_].contract();
  const Port* out = c.find_output(port);
  if (out == nullptr) {
    std::vector<std::string> names;
    for (const auto& p : c.outputs()) names.push_back(p.name);
    throw Error("node writes output '" + port + "', which its contract does not declare" +
                did_you_mean(port, names));
  }
  return *out;
}

void NodeContext::output(const std::string& port, Value value) {
  const Port& out = declared_output(port);
  if (value.empty()) throw Error("output '" + port + "' was given an empty value");
  const auto idx =
      static_cast<std::size_t>(&out - run_.graph().nodes[index_].contract().outputs().data());
  // A value made for this port (ctx.out) has the port's registered type: no names to compare.
  if (value.type() != run_.output_type(index_, idx) && out.type != "Any" &&
      value.type_name() != out.type) {
    throw Error("output '" + port + "' is declared " + out.type + " but was given a " +
                value.type_name());
  }
  if (out.kind == Port::kValue) {
    run_.set_value(index_, idx, std::move(value), port);
    return;
  }
  if (tick_ < 0) {
    throw Error("stream output '" + port + "' is written in process(), one packet per tick");
  }
  run_.set_packet(index_, idx, tick_, std::move(value), port);
}

void NodeContext::set_ticks(std::int64_t n) { run_.set_ticks(index_, tick_, n); }
std::int64_t NodeContext::ticks() const { return run_.ticks(index_); }

std::uint64_t NodeContext::seed() const {
  const std::uint64_t s = run_.graph().nodes[index_].seed;
  return tick_ < 0 ? s : tick_seed(s, tick_);
}

fs::path NodeContext::artifacts_dir() const {
  fs::path d = run_.run_dir() / run_.graph().nodes[index_].id;
  fs::create_directories(d);
  return d;
}

int NodeContext::threads() const { return run_.threads_of(index_); }

void NodeContext::progress(double done, double total, const std::string& message) {
  run_.progress(index_, done, total, message);
}

void NodeContext::log(const std::string& message) {
  run_.log(run_.graph().nodes[index_].id, message);
}

bool NodeContext::stop_requested() const { return run_.stop_requested(); }

Communicator& NodeContext::communicator() const { return run_.communicator_for(index_); }

const Params& NodeContext::params_() const { return run_.graph().nodes[index_].params; }
const std::string& NodeContext::node_id_() const { return run_.graph().nodes[index_].id; }

const TypeInfo& NodeContext::output_type(const std::string& port) const {
  const Port& out = declared_output(port);
  const auto idx =
      static_cast<std::size_t>(&out - run_.graph().nodes[index_].contract().outputs().data());
  if (const TypeInfo* t = run_.output_type(index_, idx)) return *t;
  return run_.registry().type(out.type);  // "Any": the registry says what it lacks
}

const TypeInfo& NodeContext::type(const std::string& name) const {
  return run_.registry().type(name);
}

// ---- the scheduler's side: what a node's context reads and writes ----

const Value& Scheduler::value_of(const ResolvedInput& in) const {
  return slot(in.producer, in.out_index).value;
}

const Value& Scheduler::packet_of(const ResolvedInput& in, std::int64_t tick) const {
  return slot(in.producer, in.out_index).packets[static_cast<std::size_t>(tick)];
}

void Scheduler::set_value(std::size_t node, std::size_t out, Value value,
                          const std::string& port) {
  NodeState& s = st_[node];
  // A node without streams runs in one task; per-tick nodes may set values from any tick.
  std::unique_lock<std::mutex> l(m_, std::defer_lock);
  if (s.per_tick) l.lock();
  Value& v = slot(node, out).value;
  if (!v.empty()) throw Error("value output '" + port + "' was set twice");
  v = std::move(value);
}

void Scheduler::set_packet(std::size_t node, std::size_t out, std::int64_t tick, Value value,
                           const std::string& port) {
  Value& packet = slot(node, out).packets[static_cast<std::size_t>(tick)];
  if (!packet.empty()) {
    throw Error("stream output '" + port + "' got two packets on tick " + std::to_string(tick));
  }
  packet = std::move(value);
}

void Scheduler::set_ticks(std::size_t node, std::int64_t caller_tick, std::int64_t n) {
  NodeState& s = st_[node];
  if (caller_tick >= 0 || s.phase != NodeState::kBusy || (s.ticks >= 0 && !s.stream_fed.empty())) {
    throw Error("set_ticks() is for stream sources, in open()");
  }
  if (n < 0) throw Error("set_ticks(" + std::to_string(n) + "): the count must be >= 0");
  s.ticks = n;
}

void Scheduler::progress(std::size_t node, double done, double total, const std::string& message) {
  std::lock_guard<std::mutex> l(log_m_);
  if (opt_.progress) opt_.progress->progress(g_.nodes[node].id, done, total, message);
}

void Scheduler::log(const std::string& node, const std::string& message) {
  std::lock_guard<std::mutex> l(log_m_);
  if (run_dir_) run_dir_->log(node, message);
  if (opt_.progress) opt_.progress->log(node, message);
}

}  // namespace cmpflow::detail
