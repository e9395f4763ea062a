#include "cmpflow/session.hpp"

#include <cstdlib>

namespace cmpflow {
namespace fs = std::filesystem;

Session::Session(std::vector<fs::path> plugin_dirs, bool defaults) {
  PluginSearch search;
  search.explicit_dirs = std::move(plugin_dirs);
  search.use_environment = defaults;
  if (const char* build = std::getenv("CMPFLOW_BUILD_DIR"); build != nullptr && defaults) {
    const fs::path dir = fs::path(build) / "lib" / "cmpflow";
    std::error_code ec;
    if (fs::is_directory(dir, ec)) search.next_to_binary = dir;
  }
  load_plugins(registry_, search);
}

ResolvedGraph Session::check_text(const std::string& yaml, const std::vector<Override>& sets,
                                  const std::string& file, const fs::path& base_dir) const {
  GraphSpec spec = load_graph_text(yaml, file, base_dir);
  apply_overrides(spec, sets);
  return resolve(spec, registry_);
}

ResolvedGraph Session::check_file(const fs::path& file, const std::vector<Override>& sets) const {
  GraphSpec spec = load_graph_file(file);
  apply_overrides(spec, sets);
  return resolve(spec, registry_);
}

RunResult Session::run(const ResolvedGraph& graph, RunOptions options) const {
  if (options.run_dir.empty() && options.runs_root == "runs") options.write_run_dir = false;
  if (options.threads == 0) options.threads = 2;
  return run_graph(graph, registry_, options);
}

}  // namespace cmpflow
