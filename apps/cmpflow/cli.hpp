// The command line's shared pieces (apps/cmpflow): the parsed arguments, the exit codes, usage
// errors, the help texts, and what several commands do with a graph (find it, resolve it, the
// cache directory). main.cpp dispatches the commands; run_command.cpp is `cmpflow run`.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cmpflow/c10d/dist_settings.hpp"
#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow::cli {

namespace fs = std::filesystem;

constexpr int kOk = 0, kFailed = 1, kUsage = 2;
constexpr int kMaxThreads = 256;

struct Args {  // what parse() read from the command line
  std::string command;
  std::vector<std::string> positional;
  std::vector<fs::path> plugin_paths;
  std::vector<fs::path> graph_paths;
  std::vector<cmpflow::Override> sets;
  std::optional<std::uint64_t> seed;
  int threads = 0;
  fs::path out, cache, trace, schema_out;
  std::string format;  // export --format
  bool no_cache = false, explain = false, quiet = false, help = false, print = false;
  std::vector<std::string> rerun;
  std::optional<std::chrono::seconds> older_than;
  std::optional<std::uint64_t> max_size;
  std::vector<fs::path> keep_runs;
  bool dry_run = false;
  std::vector<std::string> given;  // the options used, for the per-command check
  cmpflow::c10d::DistFlags dist;   // --rank, --world-size, ... by name without "--"
};


// Prints "cmpflow: MSG (see cmpflow --help)" and exits 2.
[[noreturn]] void usage_error(const std::string& msg);
// `--opt value` and `--opt=value` both work; every option is checked against its command.
Args parse(int argc, char** argv);
// The top-level usage, and one command's --help ("" for an unknown command).
const char* usage_text();
const char* help_of(const std::string& command);

// The plugins installed beside the binary (<prefix>/lib/cmpflow), or "".
fs::path binary_plugin_dir();
// Where graphs are looked for (--graph-path DIRs must be directories).
GraphSearch graph_search(const Args& a);
// --cache, else $CMPFLOW_CACHE_DIR, else runs/.cache.
fs::path cache_dir(const Args& a);
// Loads, overrides and resolves the one graph file of the command into `out`; prints every
// problem and returns kUsage when it is invalid, kOk otherwise.
int with_graph(const Args& a, Registry& registry, ResolvedGraph& out);

// `cmpflow run` (run_command.cpp).
int cmd_run(const Args& a, Registry& registry);

}  // namespace cmpflow::cli
