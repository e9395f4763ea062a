// The rank, world size and rendezvous address of this process, from flags and the environment.
#include "cmpflow/c10d/dist_settings.hpp"

#include <cmath>
#include <limits>

#include "cmpflow/error.hpp"

namespace cmpflow::c10d {
namespace {

constexpr int kMaxWorld = 1 << 16;

struct Source {
  const char* rank;
  const char* size;
};
// The environment's sources, highest precedence first (see the header).
constexpr Source kEnvSources[] = {
    {"RANK", "WORLD_SIZE"},
    {"SLURM_PROCID", "SLURM_NTASKS"},
    {"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"},
};

long long parse_int(const std::string& name, const std::string& v, long long min, long long max) {
  std::size_t used = 0;
  long long x = 0;
  try {
    x = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || x < min || x > max) {
    throw Error(name + "='" + v + "': expected an integer in [" + std::to_string(min) + ", " +
                std::to_string(max) + "]");
  }
  return x;
}

double parse_seconds(const std::string& name, const std::string& v, double min) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || !std::isfinite(x) || x < min || x > 86400) {
    throw Error(name + "='" + v + "': expected a number of seconds in [" + std::to_string(min) +
                ", 86400]");
  }
  return x;
}

// A flag's value, else the first environment variable set (its name in `from`).
std::optional<std::string> lookup(const DistFlags& flags, const std::string& flag,
                                  std::initializer_list<const char*> vars, const EnvLookup& env,
                                  std::string& from) {
  if (auto it = flags.find(flag); it != flags.end()) {
    from = "--" + flag;
    return it->second;
  }
  for (const char* v : vars) {
    if (const char* s = env(v)) {
      from = v;
      return std::string(s);
    }
  }
  return std::nullopt;
}

// Rank and world size, both from the highest source that sets either.
void read_rank_and_size(const DistFlags& flags, const EnvLookup& env, DistSettings& s) {
  std::optional<std::string> rank, size;
  std::string rank_name = "--rank", size_name = "--world-size";
  if (flags.count("rank") || flags.count("world-size")) {
    if (flags.count("rank")) rank = flags.at("rank");
    if (flags.count("world-size")) size = flags.at("world-size");
  } else {
    for (const Source& src : kEnvSources) {
      const char* r = env(src.rank);
      const char* n = env(src.size);
      if (r == nullptr && n == nullptr) continue;
      rank_name = src.rank;
      size_name = src.size;
      if (r) rank = r;
      if (n) size = n;
      break;
    }
  }
  if (!rank && !size) return;
  if (!rank || !size) {
    throw Error((rank ? size_name : rank_name) + " is not set but " +
                (rank ? rank_name : size_name) + " is: give both (or neither, for one process)");
  }
  s.source = rank_name + "/" + size_name;
  s.world_size = static_cast<int>(parse_int(size_name, *size, 1, kMaxWorld));
  s.rank = static_cast<int>(parse_int(rank_name, *rank, 0, kMaxWorld));
  if (s.rank >= s.world_size) {
    throw Error(rank_name + "=" + std::to_string(s.rank) + " is not below " + size_name + "=" +
                std::to_string(s.world_size) + ": ranks are 0 to " +
                std::to_string(s.world_size - 1));
  }
  s.distributed = s.world_size > 1;
}

void read_rendezvous(const DistFlags& flags, const EnvLookup& env, DistSettings& s) {
  std::string from;
  if (auto addr = lookup(flags, "master-addr", {"MASTER_ADDR"}, env, from)) {
    if (addr->empty()) throw Error(from + " is empty: give the host name or address of rank 0");
    s.master_addr = *addr;
  } else if (s.distributed) {
    throw Error("MASTER_ADDR is not set (nor --master-addr): a run of " +
                std::to_string(s.world_size) + " ranks (" + s.source +
                ") needs the host name or address of rank 0, which hosts the rendezvous");
  }
  if (auto port = lookup(flags, "master-port", {"MASTER_PORT"}, env, from)) {
    s.master_port = static_cast<int>(parse_int(from, *port, 1, 65535));
  }
  if (auto lr = lookup(flags, "local-rank",
                       {"LOCAL_RANK", "SLURM_LOCALID", "OMPI_COMM_WORLD_LOCAL_RANK"}, env, from)) {
    s.local_rank = static_cast<int>(parse_int(from, *lr, 0, kMaxWorld));
  }
  if (auto i = lookup(flags, "dist-interface", {"GLOO_SOCKET_IFNAME"}, env, from)) s.interface = *i;
}

}  // namespace

const std::vector<std::string>& dist_flag_names() {
  static const std::vector<std::string> names = {
      "rank",       "world-size",     "master-addr",          "master-port",
      "local-rank", "dist-interface", "dist-connect-timeout", "dist-heartbeat-timeout"};
  return names;
}

DistSettings dist_settings(const DistFlags& flags, const EnvLookup& env) {
  for (const auto& [k, v] : flags) {
    bool known = false;
    for (const auto& n : dist_flag_names()) known = known || n == k;
    if (!known) throw Error("--" + k + " is not a distributed option");
  }
  DistSettings s;
  read_rank_and_size(flags, env, s);
  read_rendezvous(flags, env, s);
  std::string from;
  if (auto t = lookup(flags, "dist-connect-timeout", {"CMPFLOW_DIST_CONNECT_TIMEOUT"}, env, from)) {
    s.connect_timeout_s = parse_seconds(from, *t, 0.1);
  }
  if (auto t =
          lookup(flags, "dist-heartbeat-timeout", {"CMPFLOW_DIST_HEARTBEAT_TIMEOUT"}, env, from)) {
    s.heartbeat_timeout_s = parse_seconds(from, *t, 3 * s.heartbeat_interval_s);
  }
  if (const char* t = env("CMPFLOW_DIST_TOKEN")) s.token = std::string(t);
  return s;
}

}  // namespace cmpflow::c10d
