// Testing one node outside a graph: give a registered node type its params and inputs (including
// inputs no graph could produce, e.g. non-finite numbers), run open / process per tick / close
// through a context that behaves like the executor's, and read its outputs. The same helper that
// cmpflow's own plugin tests use, for plugin authors:
//
//   cmpflow::Registry registry;
//   cmpflow::load_plugin_file(registry, "build/lib/cmpflow/libcmpflow_common_types.so");
//   cmpflow::load_plugin_file(registry, "build/lib/cmpflow/libcmpflow_primitives.so");
//   auto out = cmpflow::testkit::NodeRun(registry, "primitives.FitWeights")
//                  .param("kernels", std::int64_t{20})
//                  .packets("trajectory", {traj_a, traj_b})     // a stream input: one per tick
//                  .run();
//   const auto& w = out.packet<Weights>("weights", 1);           // tick 1's packet
//
// Params are checked against the contract as a graph's are (unknown name, kind, range, list
// length, choices); run() throws cmpflow::Error prefixed with the node's id and type, as a graph
// run reports it, and error() returns the node's own message instead ("" when it succeeded).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cmpflow/node.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow::testkit {

namespace detail {
class TestContext;
}

// What one run of a node produced.
class Outputs {
 public:
  template <class T>
  const T& value(const std::string& port) const {
    return find(values_, port, "value").template get<T>();
  }
  template <class T>
  const T& packet(const std::string& port, std::int64_t tick) const {
    const auto& p = find(packets_, port, "stream");
    if (tick < 0 || tick >= static_cast<std::int64_t>(p.size())) {
      throw Error("stream output '" + port + "' has " + std::to_string(p.size()) +
                  " packets, not tick " + std::to_string(tick));
    }
    return p[static_cast<std::size_t>(tick)].template get<T>();
  }
  const Value& value_of(const std::string& port) const { return find(values_, port, "value"); }
  const std::vector<Value>& packets(const std::string& port) const {
    return find(packets_, port, "stream");
  }
  bool has(const std::string& port) const {
    return values_.count(port) > 0 || packets_.count(port) > 0;
  }
  std::int64_t ticks() const { return ticks_; }
  const std::vector<std::string>& logs() const { return logs_; }

 private:
  friend class NodeRun;
  friend class detail::TestContext;
  template <class M>
  static const typename M::mapped_type& find(const M& m, const std::string& port,
                                             const char* kind) {
    auto it = m.find(port);
    if (it == m.end()) throw Error("the node set no " + std::string(kind) + " output '" + port + "'");
    return it->second;
  }
  std::map<std::string, Value> values_;
  std::map<std::string, std::vector<Value>> packets_;
  std::int64_t ticks_ = -1;
  std::vector<std::string> logs_;
};

// One node of a registered type, its params and inputs, run once.
class NodeRun {
 public:
  NodeRun(const Registry& registry, const std::string& type, std::string id = "node");

  // A param by name, checked against the contract (an int reads as a float where one is wanted).
  NodeRun& param(const std::string& name, ParamValue value);
  template <class T>
    requires(!std::is_same_v<std::decay_t<T>, ParamValue>)
  NodeRun& param(const std::string& name, T value) {
    if constexpr (std::is_same_v<T, bool>) {
      return param(name, ParamValue(value));
    } else if constexpr (std::is_integral_v<T>) {
      return param(name, ParamValue(static_cast<std::int64_t>(value)));
    } else if constexpr (std::is_floating_point_v<T>) {
      return param(name, ParamValue(static_cast<double>(value)));
    } else if constexpr (std::is_convertible_v<T, std::string>) {
      return param(name, ParamValue(std::string(value)));
    } else {
      return param(name, ParamValue(std::move(value)));
    }
  }
  // A value input (or a side input of a stream port): the same value on every tick.
  NodeRun& input(const std::string& port, Value value);
  template <class T>
  NodeRun& input(const std::string& port, T object) {
    return input(port, make_value(port, std::move(object)));
  }
  // A stream input: one packet per tick.
  NodeRun& packets(const std::string& port, std::vector<Value> per_tick);
  template <class T>
  NodeRun& packets_of(const std::string& port, std::vector<T> objects) {
    std::vector<Value> v;
    for (auto& o : objects) v.push_back(make_value(port, std::move(o)));
    return packets(port, std::move(v));
  }
  // The graph seed the node's seed derives from (as in a graph: node seed = f(graph seed, id)).
  NodeRun& graph_seed(std::uint64_t seed);
  NodeRun& threads(int n);
  // What ctx.communicator() gives (default: one rank): e.g. one rank of an in-process group, to
  // run a data-parallel node on several threads as on several ranks. Not owned.
  NodeRun& communicator(Communicator& comm);
  // Where the node writes its artifacts (default: a fresh temporary directory).
  NodeRun& artifacts_dir(std::filesystem::path dir);

  // open, process (once, or once per tick), close. Throws Error: "node 'id' (type) failed: ...".
  Outputs run();
  // The same, but returns the node's own error message ("" when it succeeded).
  std::string error();

  const Contract& contract() const { return type_->contract; }
  // A value of a registered type (e.g. a packet for packets()).
  template <class T>
  Value make(const std::string& type_name, T object) const {
    return Value::make<T>(std::move(object), registry_.type(type_name));
  }

 private:
  template <class T>
  Value make_value(const std::string& port, T object) const {
    return make(port_type(port), std::move(object));
  }
  const std::string& port_type(const std::string& port) const;
  Outputs run_raw();  // throws the node's own errors

  const Registry& registry_;
  const NodeType* type_;
  std::string id_;
  std::map<std::string, ParamValue> params_;
  std::map<std::string, Value> values_;
  std::map<std::string, std::vector<Value>> streams_;
  std::uint64_t graph_seed_ = 1;
  int threads_ = 1;
  Communicator* comm_ = nullptr;
  std::filesystem::path artifacts_;
  std::int64_t failed_tick_ = -1;
};

}  // namespace cmpflow::testkit
