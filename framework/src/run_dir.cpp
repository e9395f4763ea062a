#include "run_dir.hpp"

#include <sys/utsname.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <ctime>
#include <sstream>
#include <thread>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/hash.hpp"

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
  if (files.empty()) return "";
  fs::path dir = files.front().parent_path();
  if (dir.empty()) dir = ".";
  const std::string cmd = "git -C '" + dir.string() + "' rev-parse HEAD 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  char buf[64] = {0};
  std::string out;
  if (std::fgets(buf, sizeof buf, p) != nullptr) out = buf;
  pclose(p);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

void emit_machine(YAML::Emitter& e) {
  utsname u{};
  uname(&u);
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  e << YAML::Key << "machine" << YAML::Value << YAML::BeginMap << YAML::Key << "host"
    << YAML::Value << host << YAML::Key << "system" << YAML::Value
    << std::string(u.sysname) + " " + u.release + " " + u.machine << YAML::Key << "cores"
    << YAML::Value << std::thread::hardware_concurrency() << YAML::EndMap;
}

}  // namespace

RunDirectory::RunDirectory(const ResolvedGraph& graph, const Registry& registry,
                           const RunOptions& options, int threads)
    : g_(graph), reg_(registry), opt_(options), threads_(threads), path_(options.run_dir) {
  if (path_.empty()) {
    const fs::path base = opt_.runs_root / g_.name / utc_stamp();
    path_ = base;
    for (int k = 1; fs::exists(path_); ++k) path_ = base.string() + "-" + std::to_string(k);
  }
}

void RunDirectory::begin() {
  fs::create_directories(path_);
  git_revision_ = git_revision(g_.files);
  const std::string yaml = g_.to_yaml();
  graph_hash_ = sha256_hex(yaml);  // = g_.hash(), without making the YAML again
  write_file_atomic(path_ / "graph.yaml", yaml);
  log_.open(path_ / "log.txt");
  write_manifest("running", nullptr);
}

void RunDirectory::log(const std::string& node, const std::string& message) {
  std::lock_guard<std::mutex> l(log_m_);
  if (log_.is_open()) log_ << "[" << node << "] " << message << "\n" << std::flush;
}

void RunDirectory::finish(const RunResult& result) {
  std::ostringstream t;
  t << "node,type,status,seconds,ticks\n";
  for (const auto& r : result.nodes) {
    t << r.id << "," << r.type << "," << to_string(r.status) << "," << r.seconds << ","
      << r.ticks << "\n";
  }
  write_file_atomic(path_ / "timings.csv", t.str());
  if (!result.ok) log("run", result.error);
  write_manifest(result.ok ? "ok" : result.interrupted ? "interrupted" : "failed", &result);
}

void RunDirectory::write_manifest(const std::string& status, const RunResult* result) const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "graph" << YAML::Value << g_.name;
  e << YAML::Key << "graph_hash" << YAML::Value << graph_hash_;
  e << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : g_.files) e << f.string();
  e << YAML::EndSeq;
  e << YAML::Key << "status" << YAML::Value << status;
  if (result && !result->error.empty()) e << YAML::Key << "error" << YAML::Value << result->error;
  e << YAML::Key << "seed" << YAML::Value << g_.seed;
  e << YAML::Key << "args" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : g_.args) e << YAML::Key << k << YAML::Value << v;
  e << YAML::EndMap;
  e << YAML::Key << "threads" << YAML::Value << threads_;
  e << YAML::Key << "framework_version" << YAML::Value << CMPFLOW_VERSION;
  e << YAML::Key << "plugins" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : reg_.plugins()) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << p->name
      << YAML::Key << "version" << YAML::Value << p->version;
    if (!p->file.empty()) e << YAML::Key << "file" << YAML::Value << p->file.string();
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (!git_revision_.empty()) e << YAML::Key << "git_revision" << YAML::Value << git_revision_;
  emit_machine(e);
  for (const auto& [k, v] : opt_.manifest_extra) e << YAML::Key << k << YAML::Value << v;
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginMap;
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    e << YAML::Key << g_.nodes[i].id << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "type" << YAML::Value << g_.nodes[i].contract().type();
    e << YAML::Key << "seed" << YAML::Value << g_.nodes[i].seed;
    if (result) {
      const NodeReport& r = result->nodes[i];
      e << YAML::Key << "status" << YAML::Value << to_string(r.status);
      if (!r.key.empty()) e << YAML::Key << "key" << YAML::Value << r.key;
      e << YAML::Key << "seconds" << YAML::Value << r.seconds;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  e << YAML::EndMap;
  // The final manifest is synced to disk; the "running" one only renamed into place.
  write_file_atomic(path_ / "manifest.yaml", std::string(e.c_str()) + "\n",
                    result ? Durability::kSync : Durability::kRename);
}

}  // namespace cmpflow::detail
