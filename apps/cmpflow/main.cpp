// cmpflow: the command line. run | check | inspect | dot | schema | cache | new | export.
// The arguments and shared helpers are cli.hpp; `run` is run_command.cpp.
// Exit codes: 0 success, 1 run failed, 2 bad usage or invalid graph.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/cache_admin.hpp"
#include "cmpflow/data_dir.hpp"
#include "cmpflow/describe.hpp"
#include "cmpflow/executor.hpp"
#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"
#include "cache_command.hpp"
#include "cli.hpp"
#include "export_command.hpp"
#include "cmpflow/c10d/dist_settings.hpp"
#include "dist_run.hpp"
#include "scaffold.hpp"

namespace fs = std::filesystem;

namespace fs = std::filesystem;
using namespace cmpflow::cli;  // NOLINT(google-build-using-namespace): the CLI's own pieces

namespace {

int cmd_check(const Args& a, cmpflow::Registry& registry) {
  cmpflow::ResolvedGraph g;
  if (int rc = with_graph(a, registry, g)) return rc;
  if (a.print) {
    std::cout << g.to_yaml() << "\n# graph_hash: " << g.hash() << "\n";
    return kOk;
  }
  std::cout << a.positional[0] << ": ok (" << g.nodes.size() << " nodes)\n";
  return kOk;
}

// Where this cmpflow looks for plugins and graphs, and its data directory.
std::string search_paths(const Args& a) {
  std::string s = "\nPlugin search path:\n";
  cmpflow::PluginSearch plugins;
  plugins.explicit_dirs = a.plugin_paths;
  plugins.next_to_binary = binary_plugin_dir();
  for (const auto& d : cmpflow::plugin_directories(plugins)) s += "  " + d.string() + "\n";
  s += "\nGraph search path (cmpflow:NAME):\n";
  for (const auto& d : cmpflow::graph_directories(graph_search(a))) {
    s += "  " + d.dir.string() + "  (" + d.origin + ")\n";
  }
  std::vector<std::string> looked;
  const fs::path data = cmpflow::find_data_dir(&looked);
  s += "\nData directory:\n  ";
  s += data.empty() ? "none (looked in " + looked.front() + ")" : data.string();
  return s + "\n";
}

int cmd_inspect(const Args& a, cmpflow::Registry& registry) {
  if (a.positional.empty()) {
    std::cout << cmpflow::describe_registry(registry) << search_paths(a);
    return kOk;
  }
  for (const auto& name : a.positional) {
    const cmpflow::NodeType* t = registry.find_node(name);
    if (t == nullptr) {
      std::cerr << "error: unknown node type '" << name << "'"
                << cmpflow::did_you_mean(name, registry.node_type_names()) << "\n";
      return kUsage;
    }
    std::cout << cmpflow::describe_node_type(*t);
  }
  return kOk;
}

int cmd_schema(const Args& a, cmpflow::Registry& registry) {
  const std::string schema = cmpflow::graph_json_schema(registry);
  if (a.schema_out.empty()) {
    std::cout << schema;
    return kOk;
  }
  cmpflow::write_file_atomic(a.schema_out, schema);
  return kOk;
}

int cmd_export(const Args& a, const cmpflow::Registry& registry) {
  if (a.positional.size() != 2) {
    usage_error("export takes a kind and a source: cmpflow export model RUN_DIR/NODE --out DIR");
  }
  cmpflow::cli::ExportRequest r{a.positional[0], a.positional[1], a.format, a.out, {}};
  if (!a.cache.empty()) r.cache_dirs.push_back(a.cache);
  const char* env = std::getenv("CMPFLOW_CACHE_DIR");
  if (env && *env) r.cache_dirs.emplace_back(env);
  r.cache_dirs.push_back(fs::path("runs") / ".cache");
  try {
    return cmpflow::cli::export_command(r, registry);
  } catch (const cmpflow::cli::UsageProblem& e) {
    usage_error(e.what());
  } catch (const cmpflow::GraphError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
    return kUsage;
  }
}

int cmd_cache(const Args& a) {
  const std::vector<std::string> subcommands = {"ls", "du", "prune"};
  if (a.positional.size() != 1 ||
      std::find(subcommands.begin(), subcommands.end(), a.positional[0]) == subcommands.end()) {
    usage_error(a.positional.empty()
                    ? "cache needs a subcommand: ls, du or prune"
                    : "cache takes one subcommand (ls, du or prune), got '" + a.positional[0] +
                          "'" + cmpflow::did_you_mean(a.positional[0], subcommands));
  }
  const std::string& sub = a.positional[0];
  if (sub != "prune") {
    for (const auto& o : a.given) {
      if (o != "--cache") {
        usage_error("option " + o + " means nothing to `cmpflow cache " + sub + "`");
      }
    }
  } else if (!a.older_than && !a.max_size) {
    usage_error(
        "cache prune needs --older-than D and/or --max-size S (--max-size 0 removes every "
        "entry that no --keep-run keeps)");
  }
  const fs::path dir = cache_dir(a);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    usage_error("--cache " + dir.string() + " is a file, not a directory");
  }
  if (sub == "ls") return cmpflow::cli::cache_ls(dir);
  if (sub == "du") return cmpflow::cli::cache_du(dir);
  cmpflow::PruneOptions o;
  o.older_than = a.older_than;
  o.max_bytes = a.max_size;
  o.dry_run = a.dry_run;
  for (const auto& run : a.keep_runs) {
    try {
      const std::set<std::string> keys = cmpflow::run_cache_keys(run);
      o.keep.insert(keys.begin(), keys.end());
    } catch (const cmpflow::Error& e) {
      usage_error("--keep-run " + run.string() + ": " + e.what());
    }
  }
  return cmpflow::cli::cache_prune(dir, o);
}

// The prefix this cmpflow is installed in, when it is an install (it has the CMake package).
std::string install_prefix() {
  std::error_code ec;
  const fs::path prefix = fs::read_symlink("/proc/self/exe", ec).parent_path().parent_path();
  if (!ec && fs::exists(prefix / "lib/cmake/cmpflow/cmpflowConfig.cmake", ec)) {
    return prefix.string();
  }
  return "<the prefix cmpflow is installed in>";
}

// cmpflow new plugin NAME [DIR]
int cmd_new(const Args& a) {
  const auto& p = a.positional;
  if (p.empty() || p[0] != "plugin") {
    usage_error(p.empty() ? "`cmpflow new` makes a plugin: cmpflow new plugin NAME [DIR]"
                          : "`cmpflow new` cannot make a '" + p[0] +
                                "'; it makes a plugin: cmpflow new plugin NAME [DIR]");
  }
  if (p.size() < 2 || p.size() > 3) {
    usage_error(
        "`cmpflow new plugin` takes NAME and an optional DIR: cmpflow new plugin NAME [DIR]");
  }
  const fs::path dir = p.size() == 3 ? fs::path(p[2]) : fs::path(p[1]);
  try {
    const auto files = cmpflow::scaffold::new_plugin(p[1], dir);
    std::cout << "wrote the plugin project " << p[1] << " in " << dir.string() << ":\n";
    for (const auto& f : files) std::cout << "  " << f << "\n";
    std::cout << "build and test it:\n  cd " << dir.string()
              << " && cmake -S . -B build -DCMAKE_PREFIX_PATH=" << install_prefix()
              << " && cmake --build build && ctest --test-dir build\n";
    return kOk;
  } catch (const cmpflow::Error& e) {
    usage_error(e.what());
  }
}


}  // namespace


int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "launch") {
    return cmpflow::cli::launch(std::vector<std::string>(argv + 2, argv + argc));
  }
  const Args a = parse(argc, argv);
  if (a.command.empty()) {
    std::cout << usage_text();
    return a.help ? kOk : kUsage;
  }
  const std::vector<std::string> commands = {"run",    "check", "inspect", "dot",
                                             "schema", "cache", "new",     "export"};
  if (std::find(commands.begin(), commands.end(), a.command) == commands.end()) {
    usage_error("unknown command '" + a.command + "'" + cmpflow::did_you_mean(a.command, commands));
  }
  if (a.help) {
    std::cout << help_of(a.command);
    return kOk;
  }
  if (a.command == "new") return cmd_new(a);
  if (a.command == "cache") {  // needs no plugin
    try {
      return cmd_cache(a);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kFailed;
    }
  }
  cmpflow::Registry registry;
  try {
    cmpflow::PluginSearch search;
    search.explicit_dirs = a.plugin_paths;
    search.next_to_binary = binary_plugin_dir();
    cmpflow::load_plugins(registry, search);
  } catch (const cmpflow::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kUsage;
  }
  try {
    if (a.command == "run") return cmd_run(a, registry);
    if (a.command == "check") return cmd_check(a, registry);
    if (a.command == "inspect") return cmd_inspect(a, registry);
    if (a.command == "schema") return cmd_schema(a, registry);
    if (a.command == "export") return cmd_export(a, registry);
    cmpflow::ResolvedGraph g;
    if (int rc = with_graph(a, registry, g)) return rc;
    std::cout << cmpflow::to_dot(g);
    return kOk;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kFailed;
  }
}
