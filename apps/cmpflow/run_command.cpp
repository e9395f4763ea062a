// `cmpflow run`: one process, or one rank of many (docs/distributed.md).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "cmpflow/comm.hpp"
#include "cmpflow/executor.hpp"
#include "dist_run.hpp"

namespace cmpflow::cli {

namespace {

// SIGINT and SIGTERM stop a run cleanly (the manifest says "interrupted"); the exit code is then
// 128 + the signal (130, 143). A second signal ends the process at once.
std::atomic<bool> g_interrupt{false};
std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_interrupt = true;
  std::signal(sig, SIG_DFL);
}

// --cache and --trace name places the run writes to: refused before anything runs when they
// cannot be (a file where the cache directory should be, a trace in a missing directory).
void check_output_paths(const cmpflow::RunOptions& opt) {
  std::error_code ec;
  if (opt.use_cache && fs::exists(opt.cache_dir, ec) && !fs::is_directory(opt.cache_dir, ec)) {
    usage_error("--cache " + opt.cache_dir.string() + " is a file, not a directory");
  }
  if (!opt.trace_file.empty()) {
    const fs::path dir = opt.trace_file.parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec)) {
      usage_error("--trace " + opt.trace_file.string() + ": directory " + dir.string() +
                  " does not exist");
    }
    if (fs::is_directory(opt.trace_file, ec)) {
      usage_error("--trace " + opt.trace_file.string() + " is a directory, not a file");
    }
  }
}

// The progress of a rank other than 0: each line names the rank (the ranks share a terminal).
class RankProgress final : public cmpflow::ProgressSink {
 public:
  RankProgress(cmpflow::ProgressSink& to, int rank)
      : to_(to), prefix_("rank " + std::to_string(rank) + ": ") {}
  void progress(const std::string& node, double done, double total,
                const std::string& message) override {
    to_.progress(prefix_ + node, done, total, message);
  }
  void log(const std::string& node, const std::string& message) override {
    to_.log(prefix_ + node, message);
  }
  void finish() override { to_.finish(); }

 private:
  cmpflow::ProgressSink& to_;
  std::string prefix_;
};

// Runs the graph in this process; `comm` (a run over many ranks) hears what is running.
int run_here(const Args& a, cmpflow::Registry& registry, const cmpflow::ResolvedGraph& g,
             cmpflow::Communicator* comm, std::string& error) {
  cmpflow::RunOptions opt;
  if (comm) opt.on_activity = [comm](const std::string& what) { comm->set_current_activity(what); };
  opt.comm = comm;
  const int rank = comm ? comm->rank() : 0;
  opt.threads = a.threads;
  opt.run_dir = a.out;
  opt.use_cache = !a.no_cache;
  opt.cache_dir = cache_dir(a);
  opt.rerun = a.rerun;
  opt.trace_file = a.trace;
  opt.interrupt = &g_interrupt;
  opt.interrupt_signal = &g_signal;
  const bool tty = isatty(STDERR_FILENO) != 0 && std::getenv("CI") == nullptr;
  auto progress = a.quiet ? cmpflow::make_silent_progress() : cmpflow::make_console_progress(std::cerr, tty);
  RankProgress ranked(*progress, rank);  // "[rank 1: render] 40/100 ..." beside rank 0's lines
  opt.progress = rank != 0 ? static_cast<cmpflow::ProgressSink*>(&ranked) : progress.get();
  std::string command = "cmpflow run " + a.positional[0];
  for (const auto& s : a.sets) command += " --set " + s.key + "=" + s.value;
  opt.manifest_extra.emplace_back("command", command);
  if (comm) opt.manifest_extra.emplace_back("world_size", std::to_string(comm->size()));
  check_output_paths(opt);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const cmpflow::RunResult r = cmpflow::run_graph(g, registry, opt);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (rank != 0) {  // rank 0 reports the run; the others say what they did
    int ran = 0;
    std::int64_t ticks = 0;
    for (const auto& n : r.nodes) {
      if (n.status != cmpflow::NodeReport::kRan) continue;
      if (n.rank == rank) ++ran;
      if (n.rank == -1 && n.ticks > 0) ticks += (n.ticks + comm->size() - 1 - rank) / comm->size();
    }
    print_line("cmpflow: rank " + std::to_string(rank) + ": " + (r.ok ? "done" : "failed") +
               ", ran " + std::to_string(ran) + " node(s) and " + std::to_string(ticks) +
               " shared tick(s)");
    if (!r.ok) {
      print_line("error: rank " + std::to_string(rank) + ": " + r.error);
      error = r.error;
      return kFailed;
    }
    return kOk;
  }

  std::cout << "graph " << g.name << " (" << g.nodes.size() << " nodes, seed " << g.seed << ")\n";
  for (const auto& n : r.nodes) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-22s %-28s %-9s %8.2f s", n.id.c_str(), n.type.c_str(),
                  cmpflow::to_string(n.status), n.seconds);
    std::cout << line;
    if (n.ticks >= 0) std::cout << "  " << n.ticks << " ticks";
    if (a.explain && !n.reason.empty()) std::cout << "  — " << n.reason;
    std::cout << "\n";
  }
  if (!r.run_dir.empty()) std::cout << "run directory: " << r.run_dir.string() << "\n";
  if (!r.ok) {
    std::cerr << "error: " << r.error << "\n";
    error = r.error;
    return r.interrupted && g_signal != 0 ? 128 + g_signal.load() : kFailed;
  }
  return kOk;
}

}  // namespace

// One process as before, or one rank of many (RANK/WORLD_SIZE, ...: docs/distributed.md).
int cmd_run(const Args& a, cmpflow::Registry& registry) {
  cmpflow::c10d::DistSettings dist;
  try {
    dist = cmpflow::c10d::dist_settings(a.dist, [](const char* n) { return std::getenv(n); });
  } catch (const cmpflow::Error& e) {
    usage_error(e.what());
  }
  cmpflow::ResolvedGraph g;
  if (int rc = with_graph(a, registry, g)) return rc;
  std::string error;
  if (!dist.distributed) return run_here(a, registry, g, nullptr, error);
  return cmpflow::cli::run_distributed(
      dist, g, registry, g_interrupt, [&](cmpflow::Communicator& comm, std::string& err) {
        return run_here(a, registry, g, &comm, err);
      });
}


}  // namespace cmpflow::cli
