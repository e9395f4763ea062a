#include "run_dir.hpp"

#include <sys/utsname.h>
#include <unistd.h>

#include <ctime>
#include <thread>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/hash.hpp"
#include "git_revision.hpp"
#include "machine.hpp"
#include "yaml_out.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

namespace {

std::string utc_stamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

std::string git_revision(const std::vector<fs::path>& files) {
  return files.empty() ? "" : git_revision_of(files.front().parent_path());
}

// Whether this run's thread count caps a node's `threads:` (graph.yaml then notes it).
bool caps_threads(const ResolvedGraph& g, int threads) {
  for (const auto& n : g.nodes) {
    if (n.threads > 0 && n.threads_in(threads) != n.threads) return true;
  }
  return false;
}

RunDirectory::Machine this_machine() {
  utsname u{};
  uname(&u);
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  return {host, std::string(u.sysname) + " " + u.release + " " + u.machine, cpu_model(),
          instruction_set(), std::thread::hardware_concurrency()};
}

}  // namespace

RunDirectory::RunDirectory(const ResolvedGraph& graph, const Registry& registry,
                           const RunOptions& options, int threads,
                           const std::vector<PluginEnvironment>& environment)
    : g_(graph),
      reg_(registry),
      opt_(options),
      threads_(threads),
      path_(options.run_dir),
      environment_(environment) {
  if (path_.empty()) {
    const fs::path base = opt_.runs_root / g_.name / utc_stamp();
    path_ = base;
    for (int k = 1; fs::exists(path_); ++k) path_ = base.string() + "-" + std::to_string(k);
  }
}

void RunDirectory::begin() {
  fs::create_directories(path_);
  git_revision_ = git_revision(g_.files);
  machine_ = this_machine();
  // The file notes where this run's --threads caps a node's `threads:`; the hash is the graph's
  // own (that of `cmpflow check --print`, ResolvedGraph::hash), the same for every thread count.
  // Without such a note the two texts are one, written once.
  const std::string yaml = g_.to_yaml();
  graph_hash_ = sha256_hex(yaml);
  write_file_atomic(path_ / "graph.yaml", caps_threads(g_, threads_) ? g_.to_yaml(threads_) : yaml);
  log_.open(path_ / "log.txt");
  write_manifest("running", nullptr);
}

void RunDirectory::log(const std::string& node, const std::string& message) {
  std::lock_guard<std::mutex> l(log_m_);
  if (log_.is_open()) log_ << "[" << node << "] " << message << "\n" << std::flush;
}

void RunDirectory::finish(const RunResult& result) {
  std::string t = "node,type,status,seconds,ticks\n";
  for (const auto& r : result.nodes) {
    t.append(r.id).append(",").append(r.type).append(",").append(to_string(r.status));
    t.append(",").append(format_g(r.seconds, 6)).append(",").append(std::to_string(r.ticks));
    t += '\n';
  }
  write_file_atomic(path_ / "timings.csv", t);
  if (!result.ok) log("run", result.error);
  write_manifest(result.ok ? "ok" : result.interrupted ? "interrupted" : "failed", &result);
}

void RunDirectory::write_manifest(const std::string& status, const RunResult* result) const {
  YamlLines y;
  y.pair(0, "graph", g_.name).pair(0, "graph_hash", graph_hash_).key(0, "files");
  for (const auto& f : g_.files) y.item_raw(1, yaml_scalar(f.string()));
  y.pair(0, "status", status);
  if (result && !result->error.empty()) y.pair(0, "error", result->error);
  y.pair_raw(0, "seed", std::to_string(g_.seed));
  y.key(0, "args");
  for (const auto& [k, v] : g_.args) y.pair(1, k, v);
  y.pair_raw(0, "threads", std::to_string(threads_)).pair(0, "framework_version", CMPFLOW_VERSION);
  y.key(0, "plugins");
  for (const auto& p : reg_.plugins()) {
    std::string flow = "{name: " + yaml_scalar(p->name) + ", version: " + yaml_scalar(p->version);
    if (!p->file.empty()) flow += ", file: " + yaml_scalar(p->file.string());
    if (!p->compiler.empty()) flow += ", compiler: " + yaml_scalar(p->compiler);
    y.item_raw(1, flow + "}");
  }
  if (!git_revision_.empty()) y.pair(0, "git_revision", git_revision_);
  y.key(0, "machine").pair(1, "host", machine_.host).pair(1, "system", machine_.system);
  y.pair_raw(1, "cores", std::to_string(machine_.cores));
  if (!machine_.cpu.empty()) y.pair(1, "cpu", machine_.cpu);
  y.pair(1, "instruction_set", machine_.instruction_set);
  if (!environment_.empty()) y.key(0, "environment");
  for (const auto& e : environment_) {
    y.key(1, e.plugin);
    for (const auto& f : e.facts) y.pair(2, f.key, f.value);
  }
  for (const auto& [k, v] : opt_.manifest_extra) y.pair(0, k, v);
  y.key(0, "nodes");
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    y.key(1, g_.nodes[i].id).pair(2, "type", g_.nodes[i].contract().type());
    y.pair_raw(2, "seed", std::to_string(g_.nodes[i].seed));
    if (result) {
      const NodeReport& r = result->nodes[i];
      y.pair(2, "status", to_string(r.status));
      if (!r.key.empty()) y.pair(2, "key", r.key);
      y.pair(2, "seconds", to_string(ParamValue(r.seconds)));
    }
  }
  // The final manifest is synced to disk; the "running" one only renamed into place.
  write_file_atomic(path_ / "manifest.yaml", y.str(),
                    result ? Durability::kSync : Durability::kRename);
}

}  // namespace cmpflow::detail
