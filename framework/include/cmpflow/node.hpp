// Nodes and the context they run in. A node type is a class with a static `contract()` and
// `open` / `process` / `close`:
//
//   - open(ctx): once, before any process; params are typed and validated; value inputs are
//     available. A stream source (stream outputs, no stream input) calls ctx.set_ticks(n) here.
//   - process(ctx): once for a node without streams; otherwise once per tick, where stream
//     inputs hold that tick's packet (a value output wired to a stream input is a side input: the
//     same value on every tick) and each stream output must receive exactly one packet.
//   - close(ctx): once after the last tick; an aggregating node (stream in, value out) sets its
//     value outputs here.
//
// Reentrant nodes get concurrent process() calls for different ticks: keep them const.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "cmpflow/contract.hpp"
#include "cmpflow/error.hpp"
#include "cmpflow/value.hpp"

namespace cmpflow {

class Registry;
class Communicator;  // cmpflow/comm.hpp

// Resolved, validated params of one node.
class Params {
 public:
  Params() = default;
  Params(const Contract* contract, std::vector<std::pair<std::string, ParamValue>> values);

  bool get_bool(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  double get_float(const std::string& name) const;  // an int param reads as float too
  const std::string& get_string(const std::string& name) const;  // string or choice
  const std::vector<double>& get_floats(const std::string& name) const;
  const ParamValue& get(const std::string& name) const;
  // The node's options struct, filled from the params its contract binds to its fields.
  template <class O>
  O options() const {
    if (contract_ == nullptr) throw Error("params without a contract bind no options");
    O o{};
    contract_->apply_options(&o, std::type_index(typeid(O)), values_);
    return o;
  }
  const std::vector<std::pair<std::string, ParamValue>>& all() const { return values_; }

 private:
  const Contract* contract_ = nullptr;
  std::vector<std::pair<std::string, ParamValue>> values_;
};

// What a node sees of the run. One Context per open/close and per tick.
class Context {
 public:
  virtual ~Context() = default;

  const Params& params() const { return params_(); }
  // The node's options struct (see contract.hpp: params bound to fields). Read it in open().
  template <class O>
  O options() const {
    return params().options<O>();
  }
  const std::string& node_id() const { return node_id_(); }

  // Inputs: the value (value port, side input) or this tick's packet (stream port).
  virtual bool has_input(const std::string& port) const = 0;
  virtual const Value& input(const std::string& port) const = 0;
  template <class T>
  const T& in(const std::string& port) const {
    return input(port).get<T>();
  }

  // Outputs: a value port is set once; a stream port gets this tick's packet.
  virtual void output(const std::string& port, Value value) = 0;
  template <class T>
  void out(const std::string& port, T object) {
    output(port, Value::make<T>(std::move(object), output_type(port)));
  }
  // A value of a registered type that is not an output (e.g. to build a packet of packets).
  template <class T>
  Value make(const std::string& type_name, T object) const {
    return Value::make<T>(std::move(object), type(type_name));
  }

  // Ticks: a stream source sets their number in open(); tick() is -1 outside per-tick calls.
  virtual void set_ticks(std::int64_t n) = 0;
  virtual std::int64_t ticks() const = 0;
  virtual std::int64_t tick() const = 0;

  // Seeds: the node's (graph seed + node id) in open/close, the tick's (node seed + tick) in
  // per-tick calls. rng() is a fresh generator seeded with seed().
  virtual std::uint64_t seed() const = 0;
  std::mt19937_64 rng() const { return std::mt19937_64(seed()); }

  // Where this node writes files: <run dir>/<node id>/ (created on demand).
  virtual std::filesystem::path artifacts_dir() const = 0;
  // Threads the node may use inside it: the run's --threads, or fewer if its `threads:` says so.
  virtual int threads() const = 0;

  virtual void progress(double done, double total, const std::string& message) = 0;
  virtual void log(const std::string& message) = 0;
  // True once the run is stopping (an error elsewhere, SIGINT). Long loops check it and return
  // or throw Cancelled.
  virtual bool stop_requested() const = 0;
  void throw_if_stopped() const {
    if (stop_requested()) throw Cancelled();
  }

 protected:
  virtual const Params& params_() const = 0;
  virtual const std::string& node_id_() const = 0;
  virtual const TypeInfo& output_type(const std::string& port) const = 0;
  virtual const TypeInfo& type(const std::string& name) const = 0;

 public:
  // The ranks of the run, for a data-parallel node (Contract::data_parallel): every rank runs
  // the node at once and may call the collectives (all_reduce_sum, broadcast, barrier) from the
  // node's thread. One rank of size 1 in a one-process run, and for every other node.
  virtual Communicator& communicator() const = 0;
};

class Node {
 public:
  virtual ~Node() = default;
  virtual void open(Context&) {}
  virtual void process(Context& ctx) = 0;
  virtual void close(Context&) {}
};

}  // namespace cmpflow
