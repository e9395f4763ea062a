// Runs one primitives node outside a graph, with inputs the test makes (including bad ones a
// graph could not produce, e.g. non-finite positions), through the framework's real Registry,
// contracts and value types. Plugins are loaded from the build tree (CMPFLOW_PLUGIN_DIR).
#pragma once

#include <cmpflow/node.hpp>
#include <cmpflow/registry.hpp>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cmpflow::primitives::testing {

inline Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();  // lives as long as the plugins' values may
    const std::filesystem::path dir = CMPFLOW_PLUGIN_DIR;
    load_plugin_file(*reg, dir / "libcmpflow_common_types.so");
    load_plugin_file(*reg, dir / "libcmpflow_primitives.so");
    return reg;
  }();
  return *r;
}

class FakeContext : public Context {
 public:
  FakeContext(const std::string& type, std::vector<std::pair<std::string, ParamValue>> params,
              std::int64_t tick = 0)
      : node_(registry().find_node(type)), tick_(tick) {
    if (node_ == nullptr) throw Error("no node type " + type);
    std::vector<std::pair<std::string, ParamValue>> values;
    for (const Param& p : node_->contract.params()) {
      ParamValue v = p.default_value.value_or(ParamValue(std::string()));
      for (const auto& [n, given] : params) {
        if (n == p.name) v = given;
      }
      values.emplace_back(p.name, v);
    }
    params_value_ = Params(&node_->contract, std::move(values));
  }

  template <class T>
  FakeContext& set(const std::string& port, const std::string& type_name, T object) {
    inputs_[port] = registry().make(type_name, std::move(object));
    return *this;
  }
  std::unique_ptr<Node> make_node() const { return node_->factory(); }

  bool has_input(const std::string& port) const override { return inputs_.count(port) > 0; }
  const Value& input(const std::string& port) const override { return inputs_.at(port); }
  void output(const std::string& port, Value value) override {
    outputs_[port].push_back(std::move(value));
  }
  void set_ticks(std::int64_t n) override { ticks_ = n; }
  std::int64_t ticks() const override { return ticks_; }
  std::int64_t tick() const override { return tick_; }
  void set_tick(std::int64_t t) { tick_ = t; }
  std::uint64_t seed() const override { return 1234 + static_cast<std::uint64_t>(tick_ + 1); }
  std::filesystem::path artifacts_dir() const override {
    return std::filesystem::temp_directory_path();
  }
  int threads() const override { return 1; }
  void progress(double, double, const std::string&) override {}
  void log(const std::string& m) override { logs_.push_back(m); }
  bool stop_requested() const override { return false; }

  template <class T>
  const T& out(const std::string& port, std::size_t i = 0) const {
    return outputs_.at(port).at(i).get<T>();
  }
  std::size_t count(const std::string& port) const {
    return outputs_.count(port) ? outputs_.at(port).size() : 0;
  }
  const std::vector<std::string>& logs() const { return logs_; }

 protected:
  const Params& params_() const override { return params_value_; }
  const std::string& node_id_() const override { return id_; }
  const TypeInfo& output_type(const std::string& port) const override {
    return registry().type(node_->contract.find_output(port)->type);
  }
  const TypeInfo& type(const std::string& name) const override { return registry().type(name); }

 private:
  const NodeType* node_;
  Params params_value_;
  std::string id_ = "n";
  std::int64_t tick_ = 0, ticks_ = -1;
  std::map<std::string, Value> inputs_;
  std::map<std::string, std::vector<Value>> outputs_;
  std::vector<std::string> logs_;
};

// open + process (+ close) once; returns the Error's message, or "" when the node succeeded.
inline std::string run_once(FakeContext& ctx, bool close = false) {
  auto node = ctx.make_node();
  try {
    node->open(ctx);
    node->process(ctx);
    if (close) node->close(ctx);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace cmpflow::primitives::testing
