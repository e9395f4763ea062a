// The registry: every node type (contract + factory) and value type known to this process,
// each with the plugin that provided it. Filled by the plugin loader; read by the graph checker,
// the executor and the CLI. The framework registers the plain types Bool, Int, Float, String.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/plugin.hpp"

namespace cmpflow {

struct PluginInfo {
  std::string name;
  std::string version;
  std::string compiler;
  std::filesystem::path file;  // empty for the framework's built-ins and in-process registrations
  // SHA-256 of the plugin file's bytes: part of every cache key of its nodes, so that rebuilding a
  // plugin with changed code invalidates what its nodes computed before ("" when in-process).
  std::string build_hash;
};

struct NodeType {
  Contract contract;
  NodeFactory factory;
  const PluginInfo* plugin = nullptr;
};

class Registry {
 public:
  Registry();
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // Registers into this registry on behalf of `plugin` (as a plugin's entry does). Throws Error
  // when a node type or value type name is already taken, naming both providers.
  void register_plugin(const PluginInfo& plugin, void (*register_all)(Registrar&));
  template <class F>
  void register_in_process(const std::string& plugin_name, F&& fn);

  const NodeType* find_node(const std::string& type) const;
  const TypeInfo* find_type(const std::string& name) const;
  const TypeInfo& type(const std::string& name) const;  // throws Error when unknown
  std::vector<std::string> node_type_names() const;
  std::vector<std::string> type_names() const;
  const std::vector<std::unique_ptr<PluginInfo>>& plugins() const { return plugins_; }
  // The environment probes plugins registered, with their plugin, in registration order.
  const std::vector<std::pair<const PluginInfo*, EnvironmentProbe>>& environment_probes() const {
    return probes_;
  }

  template <class T>
  Value make(const std::string& type_name, T object) const {
    return Value::make<T>(std::move(object), type(type_name));
  }

 private:
  class Scope;
  friend class Scope;
  const PluginInfo* add_plugin_info(const PluginInfo& plugin);
  void add_node(const PluginInfo* plugin, Contract contract, NodeFactory factory);
  void add_type(const PluginInfo* plugin, TypeInfo type);
  void run_registration(const PluginInfo* plugin, const std::function<void(Registrar&)>& fn);

  std::vector<std::unique_ptr<PluginInfo>> plugins_;
  std::map<std::string, std::unique_ptr<NodeType>> nodes_;
  std::map<std::string, std::unique_ptr<TypeInfo>> types_;
  std::vector<std::pair<const PluginInfo*, EnvironmentProbe>> probes_;
};

template <class F>
void Registry::register_in_process(const std::string& plugin_name, F&& fn) {
  PluginInfo info{plugin_name, "in-process", CMPFLOW_COMPILER_ID, {}, {}};
  run_registration(add_plugin_info(info), std::function<void(Registrar&)>(std::forward<F>(fn)));
}

// Loads plugins: every `*.so` in each directory of `search_path`, in order, where a file name
// already loaded from an earlier directory is skipped (earlier directories win). A library
// without the entry symbol, or built against another framework ABI or C++ standard library, is
// refused with an Error.
struct PluginSearch {
  std::vector<std::filesystem::path> explicit_dirs;  // --plugin-path, in order
  bool use_environment = true;                       // CMPFLOW_PLUGIN_PATH (':'-separated)
  std::filesystem::path next_to_binary;              // <exe dir>/../lib/cmpflow when it exists
};
std::vector<std::filesystem::path> plugin_directories(const PluginSearch& search);
void load_plugin_file(Registry& registry, const std::filesystem::path& file);
void load_plugins(Registry& registry, const PluginSearch& search);

}  // namespace cmpflow
