#include "cmpflow/testing.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "cmpflow/comm.hpp"
#include "cmpflow/graph.hpp"

namespace cmpflow::testkit {
namespace fs = std::filesystem;

namespace {

// The same checks a graph's params get from the resolver, on typed values.
std::string check_param(const Param& p, ParamValue& v) {
  const std::string what = "param '" + p.name + "' (" + to_string(p.kind) + ")";
  auto in_range = [&](double x) { return (!p.min || x >= *p.min) && (!p.max || x <= *p.max); };
  switch (p.kind) {
    case Param::kBool:
      if (!std::holds_alternative<bool>(v)) return what + " was given " + to_string(v);
      return "";
    case Param::kInt:
      if (!std::holds_alternative<std::int64_t>(v)) return what + " was given " + to_string(v);
      if (!in_range(static_cast<double>(std::get<std::int64_t>(v)))) {
        return what + " = " + to_string(v) + " is out of range";
      }
      return "";
    case Param::kFloat:
      if (const auto* i = std::get_if<std::int64_t>(&v)) v = static_cast<double>(*i);
      if (!std::holds_alternative<double>(v) || !std::isfinite(std::get<double>(v))) {
        return what + " was given " + to_string(v);
      }
      if (!in_range(std::get<double>(v))) return what + " = " + to_string(v) + " is out of range";
      return "";
    case Param::kString:
      if (!std::holds_alternative<std::string>(v)) return what + " was given " + to_string(v);
      if (p.output_file) {
        const std::string problem = output_file_problem(std::get<std::string>(v));
        if (!problem.empty()) return what + " names a file the node writes, and " + problem;
      }
      return "";
    case Param::kChoice:
      if (!std::holds_alternative<std::string>(v) ||
          std::find(p.choices.begin(), p.choices.end(), std::get<std::string>(v)) ==
              p.choices.end()) {
        return what + " was given " + to_string(v) + ", not one of its choices" +
               (std::holds_alternative<std::string>(v)
                    ? did_you_mean(std::get<std::string>(v), p.choices)
                    : std::string());
      }
      return "";
    case Param::kFloatList: {
      const auto* list = std::get_if<std::vector<double>>(&v);
      if (list == nullptr) return what + " was given " + to_string(v);
      if (p.length && list->size() != *p.length) {
        return what + " needs exactly " + std::to_string(*p.length) + " numbers, found " +
               std::to_string(list->size());
      }
      for (double x : *list) {
        if (!std::isfinite(x) || !in_range(x)) return what + " has an element out of range";
      }
      return "";
    }
  }
  return "";
}

}  // namespace

namespace detail {

class TestContext : public Context {
 public:
  struct Shared {
    const Registry* registry;
    const NodeType* type;
    std::string id;
    Params params;
    const std::map<std::string, Value>* values;
    const std::map<std::string, std::vector<Value>>* streams;
    std::uint64_t seed;
    int threads;
    fs::path artifacts;
    Outputs* out;
    std::int64_t ticks = -1;
    bool in_open = false;
    Communicator* comm = nullptr;
  };
  TestContext(Shared& s, std::int64_t tick) : s_(s), tick_(tick) {}

  bool has_input(const std::string& port) const override {
    return s_.values->count(port) > 0 || s_.streams->count(port) > 0;
  }
  const Value& input(const std::string& port) const override {
    const Port* p = s_.type->contract.find_input(port);
    if (p == nullptr) {
      std::vector<std::string> names;
      for (const auto& q : s_.type->contract.inputs()) names.push_back(q.name);
      throw Error("node reads input '" + port + "', which its contract does not declare" +
                  did_you_mean(port, names));
    }
    if (auto it = s_.values->find(port); it != s_.values->end()) return it->second;
    auto it = s_.streams->find(port);
    if (it == s_.streams->end()) {
      throw Error("optional input '" + port + "' is not wired (check has_input() first)");
    }
    if (tick_ < 0) {
      throw Error("input '" + port + "' is a stream: read it in process(), not in open() or close()");
    }
    return it->second.at(static_cast<std::size_t>(tick_));
  }
  void output(const std::string& port, Value value) override {
    const Port* p = s_.type->contract.find_output(port);
    if (p == nullptr) throw Error("node writes output '" + port + "', which its contract does not declare");
    if (value.empty()) throw Error("output '" + port + "' was given an empty value");
    if (p->type != "Any" && value.type_name() != p->type) {
      throw Error("output '" + port + "' is declared " + p->type + " but was given a " +
                  value.type_name());
    }
    if (p->kind == Port::kValue) {
      if (s_.out->values_.count(port)) throw Error("value output '" + port + "' was set twice");
      s_.out->values_[port] = std::move(value);
      return;
    }
    if (tick_ < 0) throw Error("stream output '" + port + "' is written in process(), one packet per tick");
    auto& list = s_.out->packets_[port];
    if (list.size() <= static_cast<std::size_t>(tick_)) list.resize(static_cast<std::size_t>(tick_) + 1);
    if (!list[static_cast<std::size_t>(tick_)].empty()) {
      throw Error("stream output '" + port + "' got two packets on tick " + std::to_string(tick_));
    }
    list[static_cast<std::size_t>(tick_)] = std::move(value);
  }
  void set_ticks(std::int64_t n) override {
    if (!s_.in_open) throw Error("set_ticks() is for stream sources, in open()");
    if (n < 0) throw Error("set_ticks(" + std::to_string(n) + "): the count must be >= 0");
    s_.ticks = n;
  }
  std::int64_t ticks() const override { return s_.ticks; }
  std::int64_t tick() const override { return tick_; }
  std::uint64_t seed() const override { return tick_ < 0 ? s_.seed : tick_seed(s_.seed, tick_); }
  fs::path artifacts_dir() const override {
    fs::create_directories(s_.artifacts);
    return s_.artifacts;
  }
  int threads() const override { return s_.threads; }
  void progress(double, double, const std::string&) override {}
  void log(const std::string& message) override { s_.out->logs_.push_back(message); }
  bool stop_requested() const override { return false; }
  Communicator& communicator() const override { return *s_.comm; }

 protected:
  const Params& params_() const override { return s_.params; }
  const std::string& node_id_() const override { return s_.id; }
  const TypeInfo& output_type(const std::string& port) const override {
    const Port* p = s_.type->contract.find_output(port);
    if (p == nullptr) throw Error("node writes output '" + port + "', which its contract does not declare");
    return s_.registry->type(p->type);
  }
  const TypeInfo& type(const std::string& name) const override { return s_.registry->type(name); }

 private:
  Shared& s_;
  std::int64_t tick_;
};

}  // namespace detail

using detail::TestContext;

NodeRun::NodeRun(const Registry& registry, const std::string& type, std::string id)
    : registry_(registry), type_(registry.find_node(type)), id_(std::move(id)) {
  if (type_ == nullptr) {
    throw Error("no node type '" + type + "' is registered" +
                did_you_mean(type, registry.node_type_names()));
  }
}

NodeRun& NodeRun::param(const std::string& name, ParamValue value) {
  const Param* p = contract().find_param(name);
  if (p == nullptr) {
    std::vector<std::string> names;
    for (const auto& q : contract().params()) names.push_back(q.name);
    throw Error(contract().type() + " has no param '" + name + "'" + did_you_mean(name, names));
  }
  const std::string problem = check_param(*p, value);
  if (!problem.empty()) throw Error(contract().type() + ": " + problem);
  params_[name] = std::move(value);
  return *this;
}

const std::string& NodeRun::port_type(const std::string& port) const {
  const Port* p = contract().find_input(port);
  if (p == nullptr) {
    std::vector<std::string> names;
    for (const auto& q : contract().inputs()) names.push_back(q.name);
    throw Error(contract().type() + " has no input port '" + port + "'" + did_you_mean(port, names));
  }
  return p->type;
}

NodeRun& NodeRun::input(const std::string& port, Value value) {
  (void)port_type(port);
  streams_.erase(port);
  values_[port] = std::move(value);
  return *this;
}

NodeRun& NodeRun::packets(const std::string& port, std::vector<Value> per_tick) {
  const Port* p = contract().find_input(port);
  (void)port_type(port);
  if (p->kind != Port::kStream) {
    throw Error(contract().type() + ": input '" + port + "' is a value port: use input()");
  }
  values_.erase(port);
  streams_[port] = std::move(per_tick);
  return *this;
}

NodeRun& NodeRun::graph_seed(std::uint64_t seed) {
  graph_seed_ = seed;
  return *this;
}
NodeRun& NodeRun::threads(int n) {
  threads_ = n;
  return *this;
}
NodeRun& NodeRun::communicator(Communicator& comm) {
  comm_ = &comm;
  return *this;
}
NodeRun& NodeRun::artifacts_dir(fs::path dir) {
  artifacts_ = std::move(dir);
  return *this;
}

Outputs NodeRun::run_raw() {
  for (const Port& p : contract().inputs()) {
    if (!p.optional && !values_.count(p.name) && !streams_.count(p.name)) {
      throw Error("required input '" + p.name + "' (" + p.type + ") was not given");
    }
  }
  std::vector<std::pair<std::string, ParamValue>> values;
  for (const Param& p : contract().params()) {
    auto it = params_.find(p.name);
    if (it != params_.end()) {
      values.emplace_back(p.name, it->second);
    } else if (p.default_value) {
      values.emplace_back(p.name, *p.default_value);
    } else {
      throw Error("required param '" + p.name + "' was not given");
    }
  }
  if (artifacts_.empty()) {
    static std::atomic<int> counter{0};
    artifacts_ = fs::temp_directory_path() /
                 ("cmpflow-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  }
  Outputs out;
  TestContext::Shared s{&registry_, type_, id_, Params(&contract(), std::move(values)), &values_,
                        &streams_, node_seed(graph_seed_, id_), threads_, artifacts_, &out};
  LocalCommunicator local;
  s.comm = comm_ != nullptr ? comm_ : &local;
  const bool per_tick = contract().has_stream_input() || contract().has_stream_output();
  std::unique_ptr<Node> node = type_->factory();
  if (!per_tick) {
    TestContext ctx(s, -1);
    node->open(ctx);
    node->process(ctx);
    node->close(ctx);
  } else {
    for (const auto& [port, list] : streams_) {
      const auto n = static_cast<std::int64_t>(list.size());
      if (s.ticks >= 0 && s.ticks != n) {
        throw Error("its stream inputs carry different numbers of ticks (" +
                    std::to_string(s.ticks) + " and " + std::to_string(n) + " on '" + port + "')");
      }
      s.ticks = n;
    }
    {
      TestContext ctx(s, -1);
      s.in_open = streams_.empty();
      node->open(ctx);
      s.in_open = false;
    }
    if (s.ticks < 0) {
      if (contract().has_stream_output() && streams_.empty()) {
        throw Error("is a stream source but did not call ctx.set_ticks(n) in open()");
      }
      s.ticks = 1;
    }
    for (std::int64_t t = 0; t < s.ticks; ++t) {
      failed_tick_ = t;
      TestContext ctx(s, t);
      node->process(ctx);
      for (const Port& p : contract().outputs()) {
        if (p.kind != Port::kStream) continue;
        const auto& list = out.packets_[p.name];
        if (list.size() <= static_cast<std::size_t>(t) || list[static_cast<std::size_t>(t)].empty()) {
          throw Error("emitted no packet on stream output '" + p.name + "' for tick " +
                      std::to_string(t) + " (each tick must emit one)");
        }
      }
    }
    failed_tick_ = -1;
    TestContext ctx(s, -1);
    node->close(ctx);
  }
  for (const Port& p : contract().outputs()) {
    if (p.kind == Port::kValue && !out.values_.count(p.name)) {
      throw Error("finished without setting its value output '" + p.name + "'");
    }
  }
  out.ticks_ = per_tick ? s.ticks : -1;
  return out;
}

Outputs NodeRun::run() {
  failed_tick_ = -1;
  try {
    return run_raw();
  } catch (const std::exception& e) {
    const std::string on_tick =
        failed_tick_ >= 0 ? "on tick " + std::to_string(failed_tick_) + ": " : std::string();
    throw Error("node '" + id_ + "' (" + contract().type() + ") failed: " + on_tick + e.what());
  }
}

std::string NodeRun::error() {
  try {
    run_raw();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace cmpflow::testkit
