#include "cmpflow/registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "cmpflow/hash.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

namespace {
std::string provider(const PluginInfo* p) {
  if (p == nullptr) return "?";
  return "plugin '" + p->name + "'" + (p->file.empty() ? "" : " (" + p->file.string() + ")");
}

// The standard-library part of a descriptor's compiler id ("gcc-12/libstdc++-12/cxx11abi-1" →
// "libstdc++-12/cxx11abi-1"); an id without a '/' is all compiler, no library ("").
std::string standard_library_of(const std::string& compiler_id) {
  const auto slash = compiler_id.find('/');
  return slash == std::string::npos ? "" : compiler_id.substr(slash + 1);
}
}  // namespace

// The Registrar a plugin's entry sees: records on behalf of one plugin.
class Registry::Scope : public Registrar {
 public:
  Scope(Registry& r, const PluginInfo* p) : registry_(r), plugin_(p) {}
  void add_node(Contract contract, NodeFactory factory) override {
    registry_.add_node(plugin_, std::move(contract), std::move(factory));
  }
  void add_type(TypeInfo type) override { registry_.add_type(plugin_, std::move(type)); }
  void add_environment(EnvironmentProbe probe) override {
    if (probe) registry_.probes_.emplace_back(plugin_, std::move(probe));
  }

 private:
  Registry& registry_;
  const PluginInfo* plugin_;
};

Registry::Registry() {
  run_registration(add_plugin_info({"builtin", "framework", CMPFLOW_COMPILER_ID, {}, {}}),
                   [](Registrar& r) {
                     r.add_type<bool>(
                         "Bool", "true or false", [](const bool& b, OutArchive& a) { a.write(b); },
                         [](InArchive& a) {
                           // A byte, checked: a bool read from any other value than 0 or 1 is
                           // undefined behaviour.
                           const auto b = a.read<std::uint8_t>();
                           if (b > 1) {
                             throw Error("cached Bool is corrupt: byte " + std::to_string(b) +
                                         ", expected 0 or 1; clear the cache");
                           }
                           return b == 1;
                         });
                     r.add_type<std::int64_t>(
                         "Int", "a 64-bit integer",
                         [](const std::int64_t& x, OutArchive& a) { a.write(x); },
                         [](InArchive& a) { return a.read<std::int64_t>(); });
                     r.add_type<double>(
                         "Float", "a double", [](const double& x, OutArchive& a) { a.write(x); },
                         [](InArchive& a) { return a.read<double>(); });
                     r.add_type<std::string>(
                         "String", "a text",
                         [](const std::string& s, OutArchive& a) { a.write_string(s); },
                         [](InArchive& a) { return a.read_string(); });
                   });
}

const PluginInfo* Registry::add_plugin_info(const PluginInfo& plugin) {
  for (const auto& p : plugins_) {
    if (p->name == plugin.name) {
      throw Error("two plugins are named '" + plugin.name + "': " + provider(p.get()) + " and " +
                  provider(&plugin));
    }
  }
  plugins_.push_back(std::make_unique<PluginInfo>(plugin));
  return plugins_.back().get();
}

void Registry::run_registration(const PluginInfo* plugin,
                                const std::function<void(Registrar&)>& fn) {
  Scope scope(*this, plugin);
  fn(scope);
}

void Registry::register_plugin(const PluginInfo& plugin, void (*register_all)(Registrar&)) {
  run_registration(add_plugin_info(plugin), register_all);
}

void Registry::add_node(const PluginInfo* plugin, Contract contract, NodeFactory factory) {
  const std::string name = contract.type();
  if (name.empty()) throw Error(provider(plugin) + " registers a node type without a name");
  if (auto it = nodes_.find(name); it != nodes_.end()) {
    throw Error("node type '" + name + "' is registered twice: by " +
                provider(it->second->plugin) + " and by " + provider(plugin));
  }
  nodes_[name] = std::make_unique<NodeType>(NodeType{std::move(contract), std::move(factory), plugin});
}

void Registry::add_type(const PluginInfo* plugin, TypeInfo type) {
  type.owner = plugin ? plugin->name : "";
  if (auto it = types_.find(type.name); it != types_.end()) {
    throw Error("value type '" + type.name + "' is registered twice: by plugin '" +
                it->second->owner + "' and by " + provider(plugin));
  }
  const std::string name = type.name;
  types_[name] = std::make_unique<TypeInfo>(std::move(type));
}

const NodeType* Registry::find_node(const std::string& type) const {
  auto it = nodes_.find(type);
  return it == nodes_.end() ? nullptr : it->second.get();
}

const TypeInfo* Registry::find_type(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : it->second.get();
}

const TypeInfo& Registry::type(const std::string& name) const {
  if (const TypeInfo* t = find_type(name)) return *t;
  throw Error("unknown value type '" + name + "'" + did_you_mean(name, type_names()) +
              "; is the plugin that provides it loaded?");
}

std::vector<std::string> Registry::node_type_names() const {
  std::vector<std::string> v;
  for (const auto& [k, n] : nodes_) v.push_back(k);
  return v;
}

std::vector<std::string> Registry::type_names() const {
  std::vector<std::string> v;
  for (const auto& [k, n] : types_) v.push_back(k);
  return v;
}

// ---- plugin loading ----

std::vector<fs::path> plugin_directories(const PluginSearch& search) {
  std::vector<fs::path> dirs = search.explicit_dirs;
  if (search.use_environment) {
    if (const char* env = std::getenv("CMPFLOW_PLUGIN_PATH")) {
      std::string s = env;
      std::size_t start = 0;
      while (start <= s.size()) {
        const auto colon = s.find(':', start);
        const std::string part = s.substr(start, colon == std::string::npos ? s.npos : colon - start);
        if (!part.empty()) dirs.emplace_back(part);
        if (colon == std::string::npos) break;
        start = colon + 1;
      }
    }
  }
  if (!search.next_to_binary.empty()) dirs.push_back(search.next_to_binary);
  return dirs;
}

void load_plugin_file(Registry& registry, const fs::path& file) {
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw Error("cannot load plugin " + file.string() + ": " + (why ? why : "unknown reason"));
  }
  using Entry = const PluginDescriptor* (*)();
  auto entry = reinterpret_cast<Entry>(dlsym(handle, kPluginEntrySymbol));
  if (entry == nullptr) {
    dlclose(handle);
    throw Error("refusing plugin " + file.string() + ": it does not export the entry symbol '" +
                std::string(kPluginEntrySymbol) +
                "' (expected a library built with CMPFLOW_PLUGIN(...); found none)");
  }
  const PluginDescriptor* d = entry();
  const std::string expected_abi = std::to_string(kAbiMajor) + "." + std::to_string(kAbiMinor);
  if (d == nullptr || d->abi_major != kAbiMajor || d->abi_minor > kAbiMinor) {
    const std::string found =
        d == nullptr ? "no descriptor"
                     : std::to_string(d->abi_major) + "." + std::to_string(d->abi_minor);
    dlclose(handle);
    throw Error("refusing plugin " + file.string() + ": built against framework ABI " + found +
                ", expected " + expected_abi + " (rebuild the plugin against this framework)");
  }
  const std::string compiler = d->compiler == nullptr ? "" : d->compiler;
  if (standard_library_of(compiler) != CMPFLOW_STDLIB_ID) {
    dlclose(handle);
    throw Error("refusing plugin " + file.string() + ": built with " +
                (compiler.empty() ? std::string("an unnamed compiler") : compiler) +
                ", whose C++ standard library (" + standard_library_of(compiler) +
                ") is not the framework's (" + CMPFLOW_STDLIB_ID + ", built with " +
                CMPFLOW_COMPILER_ID +
                "); rebuild the plugin against the framework's standard library (g++ or "
                "clang++ with it)");
  }
  // The handle stays open for the life of the process: node types and values point into it.
  registry.register_plugin(
      {d->name, d->version, d->compiler, fs::absolute(file), sha256_file(file)}, d->register_all);
}

void load_plugins(Registry& registry, const PluginSearch& search) {
  std::set<std::string> seen;
  for (const auto& dir : plugin_directories(search)) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      if (std::find(search.explicit_dirs.begin(), search.explicit_dirs.end(), dir) !=
          search.explicit_dirs.end()) {
        throw Error("--plugin-path " + dir.string() + " is not a directory");
      }
      continue;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file() && e.path().extension() == ".so") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      if (!seen.insert(f.filename().string()).second) continue;
      load_plugin_file(registry, f);
    }
  }
}

}  // namespace cmpflow
