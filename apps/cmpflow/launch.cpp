// cmpflow launch -n N -- COMMAND...: N ranks on this machine, like torchrun
// --standalone --no-python. Each child gets RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE,
// MASTER_ADDR=127.0.0.1 and a MASTER_PORT free at start. COMMAND is a cmpflow command (run,
// check, ..., or an option such as --plugin-path before one: this cmpflow runs it) or any
// program. A rank that fails does not stop the others: they stop themselves through the
// heartbeat or the abort it leaves (docs/distributed.md). SIGINT/SIGTERM are forwarded to every
// rank. Exit 0 when every rank exits 0, else 1 (each failed rank named); 128+signal when
// interrupted.
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "dist_run.hpp"

namespace cmpflow::cli {
namespace {

constexpr int kMaxRanks = 256;
std::atomic<int> g_forward{0};
int g_forwarded = 0;  // the last signal forwarded (for the exit code)
extern "C" void on_launch_signal(int sig) { g_forward = sig; }

const char* kLaunchHelp = R"(usage: cmpflow launch -n N -- COMMAND [ARGS...]

Starts N ranks of COMMAND on this machine with the torch.distributed environment (RANK,
WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR=127.0.0.1, MASTER_PORT: a free port), waits
for all, forwards SIGINT and SIGTERM. COMMAND is a cmpflow command (run GRAPH ...) or a program.
Exit code 0 when every rank succeeded, else 1 naming each rank that failed.

  cmpflow launch -n 2 -- run graphs/examples/numbers.yaml
)";

// A port nothing listens on now (the kernel's choice); rank 0 binds it a moment later.
int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (fd >= 0) close(fd);
    return 0;
  }
  close(fd);
  return ntohs(a.sin_port);
}

// A cmpflow command, or cmpflow's common options before one (--plugin-path DIR run ...).
bool is_cmpflow_command(const std::string& s) {
  if (s.rfind("-", 0) == 0) return true;
  for (const char* c : {"run", "check", "inspect", "dot", "schema", "cache", "new"}) {
    if (s == c) return true;
  }
  return false;
}

// This program's own file, so that ranks show as "cmpflow" in ps and top ("exe" through the
// /proc link itself).
std::string own_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : p.string();
}

pid_t start_rank(int rank, int n, int port, const std::vector<std::string>& command) {
  const std::string self = own_executable();
  const pid_t pid = fork();
  if (pid != 0) return pid;
  setenv("RANK", std::to_string(rank).c_str(), 1);
  setenv("WORLD_SIZE", std::to_string(n).c_str(), 1);
  setenv("LOCAL_RANK", std::to_string(rank).c_str(), 1);
  setenv("LOCAL_WORLD_SIZE", std::to_string(n).c_str(), 1);
  setenv("MASTER_ADDR", "127.0.0.1", 1);
  setenv("MASTER_PORT", std::to_string(port).c_str(), 1);
  std::vector<std::string> args = command;
  if (is_cmpflow_command(command[0])) args.insert(args.begin(), self);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  print_line("cmpflow launch: rank " + std::to_string(rank) + ": cannot start " + command[0] +
             ": " + std::strerror(errno));
  _exit(127);
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "was killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  return "ended with status " + std::to_string(status);
}

// After a rank failed, the others stop by themselves (heartbeat, abort) within seconds; one
// still running this long after is hung: SIGTERM, then SIGKILL 5 s later.
constexpr double kStragglerS = 120;

void stop_stragglers(const std::vector<pid_t>& pids, const std::vector<bool>& running,
                     double since_failure) {
  static bool termed = false, killed = false;
  const bool term = since_failure > kStragglerS && !termed;
  const bool kill9 = since_failure > kStragglerS + 5 && !killed;
  if (!term && !kill9) return;
  termed = termed || term;
  killed = killed || kill9;
  for (std::size_t r = 0; r < pids.size(); ++r) {
    if (!running[r]) continue;
    print_line("cmpflow launch: rank " + std::to_string(r) + " still runs " +
               std::to_string(static_cast<int>(kStragglerS)) + " s after a rank failed: " +
               (kill9 ? "SIGKILL" : "SIGTERM"));
    kill(pids[r], kill9 ? SIGKILL : SIGTERM);
  }
}

// Waits for every rank; forwards signals; returns how many failed.
int wait_ranks(const std::vector<pid_t>& pids) {
  std::vector<bool> running(pids.size(), true);
  std::size_t left = pids.size();
  int failed = 0;
  std::chrono::steady_clock::time_point first_failure;
  while (left > 0) {
    if (failed > 0) {
      stop_stragglers(pids, running, std::chrono::duration<double>(
                                         std::chrono::steady_clock::now() - first_failure)
                                         .count());
    }
    if (const int sig = g_forward.exchange(0)) {
      g_forwarded = sig;
      for (std::size_t r = 0; r < pids.size(); ++r) {
        if (running[r]) kill(pids[r], sig);
      }
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    for (std::size_t r = 0; r < pids.size(); ++r) {
      if (pids[r] != pid || !running[r]) continue;
      running[r] = false;
      --left;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        if (failed++ == 0) first_failure = std::chrono::steady_clock::now();
        print_line("cmpflow launch: rank " + std::to_string(r) + " (pid " + std::to_string(pid) +
                   ") " + describe_status(status));
      }
    }
  }
  return failed;
}

}  // namespace

int launch(const std::vector<std::string>& args) {
  int n = 0;
  std::size_t i = 0;
  for (; i < args.size() && args[i] != "--"; ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      std::cout << kLaunchHelp;
      return 0;
    }
    if ((args[i] == "-n" || args[i] == "--nproc") && i + 1 < args.size()) {
      const std::string& v = args[++i];
      n = v.find_first_not_of("0123456789") == std::string::npos && v.size() < 5 ? std::stoi(v)
                                                                                 : -1;
      if (n < 1 || n > kMaxRanks) {
        std::cerr << "cmpflow launch: -n expects a number of ranks in [1, 256], got '" << v
                  << "'\n";
        return 2;
      }
    } else {
      std::cerr << "cmpflow launch: unknown option '" << args[i] << "'\n" << kLaunchHelp;
      return 2;
    }
  }
  if (n == 0 || i + 1 >= args.size()) {
    std::cerr << "cmpflow launch: needs -n N and a command after --\n" << kLaunchHelp;
    return 2;
  }
  const std::vector<std::string> command(args.begin() + static_cast<long>(i) + 1, args.end());
  const int port = free_port();
  if (port == 0) {
    std::cerr << "cmpflow launch: found no free port on 127.0.0.1\n";
    return 1;
  }
  std::signal(SIGINT, on_launch_signal);
  std::signal(SIGTERM, on_launch_signal);
  std::vector<pid_t> pids;
  for (int r = 0; r < n; ++r) pids.push_back(start_rank(r, n, port, command));
  const int failed = wait_ranks(pids);
  if (g_forwarded != 0) return 128 + g_forwarded;
  if (failed > 0) {
    print_line("cmpflow launch: " + std::to_string(failed) + " of " + std::to_string(n) +
               " ranks failed");
    return 1;
  }
  return 0;
}

}  // namespace cmpflow::cli
