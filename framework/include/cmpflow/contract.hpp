// Node contracts: everything the framework knows about a node type without instantiating it —
// its name, doc, ports (value or stream, typed, optional or required) and params (typed, with
// defaults, ranges or choices, and docs). Graphs are checked, `inspect` is printed and the JSON
// Schema is generated from contracts alone.
//
//   static cmpflow::Contract contract() {
//     return cmpflow::Contract("primitives.FitWeights", "Fit RBF weights to trajectories")
//         .input("trajectory", "Trajectory", cmpflow::Port::kStream, "a demonstration")
//         .output("weights", "Weights", cmpflow::Port::kStream, "its weights")
//         .param_int("kernels", 15, 2, 200, "RBF kernels per dimension")
//         .param_choice("space", "position", {"position", "force"}, "which weights")
//         .reentrant();
//   }
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace cmpflow {

class Params;

struct Port {
  enum Kind { kValue, kStream };
  std::string name;
  std::string type;  // a registered value type name
  Kind kind = kValue;
  bool optional = false;
  std::string doc;
};
const char* to_string(Port::Kind kind);

// A parameter value. Lists are lists of numbers (a camera pose, a set of sizes).
using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;
std::string to_string(const ParamValue& value);

struct Param {
  enum Kind { kBool, kInt, kFloat, kString, kChoice, kFloatList };
  std::string name;
  Kind kind = kString;
  std::optional<ParamValue> default_value;  // none: the param is required
  std::optional<double> min, max;           // for kInt, kFloat (and each element of kFloatList)
  std::vector<std::string> choices;         // for kChoice
  std::string doc;
};
const char* to_string(Param::Kind kind);

class Contract {
 public:
  Contract() = default;
  Contract(std::string type, std::string doc) : type_(std::move(type)), doc_(std::move(doc)) {}

  Contract& input(std::string name, std::string type, Port::Kind kind, std::string doc);
  Contract& optional_input(std::string name, std::string type, Port::Kind kind, std::string doc);
  Contract& output(std::string name, std::string type, Port::Kind kind, std::string doc);

  Contract& param_bool(std::string name, bool def, std::string doc);
  Contract& param_int(std::string name, std::int64_t def, std::int64_t min, std::int64_t max,
                      std::string doc);
  Contract& param_float(std::string name, double def, double min, double max, std::string doc);
  Contract& param_string(std::string name, std::string def, std::string doc);
  Contract& param_choice(std::string name, std::string def, std::vector<std::string> choices,
                         std::string doc);
  Contract& param_floats(std::string name, std::vector<double> def, std::string doc);
  Contract& param_required(std::string name, Param::Kind kind, std::string doc);

  // Ticks of a reentrant node may run in parallel (process() must then be thread-safe).
  Contract& reentrant();
  // The node needs a thread of its own (e.g. a torch loop that owns its thread pool).
  Contract& own_thread();
  // Outputs must never be restored from the cache (a live robot, a clock).
  Contract& uncacheable();
  // Bump when the node's behaviour changes: invalidates cached outputs.
  Contract& version(int v);
  // What else the outputs depend on, beyond the params, the inputs, the seed and the plugin's
  // build: e.g. the content of a data file that a param names. Called with the node's resolved
  // params when cache keys are computed; the returned text (a digest, say) enters the key, so
  // editing the file invalidates the node's entries and everything downstream. An exception
  // thrown here (the file is missing) is reported as the node's error before anything runs.
  using Fingerprint = std::function<std::string(const Params&)>;
  Contract& fingerprint(Fingerprint f);

  const std::string& type() const { return type_; }
  const std::string& doc() const { return doc_; }
  const std::vector<Port>& inputs() const { return inputs_; }
  const std::vector<Port>& outputs() const { return outputs_; }
  const std::vector<Param>& params() const { return params_; }
  bool is_reentrant() const { return reentrant_; }
  bool needs_own_thread() const { return own_thread_; }
  bool is_cacheable() const { return cacheable_; }
  int node_version() const { return version_; }
  const Fingerprint& fingerprint_fn() const { return fingerprint_; }

  const Port* find_input(const std::string& name) const;
  const Port* find_output(const std::string& name) const;
  const Param* find_param(const std::string& name) const;
  bool has_stream_input() const;
  bool has_stream_output() const;

 private:
  Contract& add_param(Param p);
  std::string type_, doc_;
  std::vector<Port> inputs_, outputs_;
  std::vector<Param> params_;
  bool reentrant_ = false, own_thread_ = false, cacheable_ = true;
  int version_ = 1;
  Fingerprint fingerprint_;
};

}  // namespace cmpflow
