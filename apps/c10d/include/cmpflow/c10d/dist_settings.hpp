// Where this process sits in a run over many processes: read from the flags of `cmpflow run`
// and from the environment that torch.distributed launchers set. No torch in here.
//
// Precedence, highest first (the rank and the world size always come from the same source):
//   1. --rank / --world-size
//   2. RANK / WORLD_SIZE            (torchrun --no-python, cmpflow launch, by hand)
//   3. SLURM_PROCID / SLURM_NTASKS  (srun)
//   4. OMPI_COMM_WORLD_RANK / OMPI_COMM_WORLD_SIZE (Open MPI's mpirun)
//   none of them: one process, as without this file.
// --master-addr / --master-port, else MASTER_ADDR / MASTER_PORT (port default 29500, c10d's).
// --local-rank, else LOCAL_RANK, SLURM_LOCALID, OMPI_COMM_WORLD_LOCAL_RANK (default 0).
// --dist-interface, else GLOO_SOCKET_IFNAME: the network interface the Gloo transport binds to
// (default: the interface that routes to MASTER_ADDR; loopback when it is a loopback address).
// CMPFLOW_DIST_TOKEN: the shared secret every rank must give (set on all or none).
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cmpflow::c10d {

struct DistSettings {
  bool distributed = false;  // false: one process (no source gave a world size above 1)
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  std::string source;  // where rank and world size came from: "RANK/WORLD_SIZE", ...
  std::string master_addr;
  int master_port = 29500;
  std::string interface;          // "" = the interface that routes to master_addr
  double connect_timeout_s = 30;  // reaching the store and every rank joining
  double op_timeout_s = 300;      // c10d's store default, set explicitly; also Gloo's ops
  double heartbeat_interval_s = 1;
  double heartbeat_timeout_s = 10;  // a rank silent this long is lost
  std::optional<std::string> token;
};

// Flags given on the command line, by their name without "--" ("rank", "world-size",
// "master-addr", "master-port", "local-rank", "dist-interface", "dist-connect-timeout",
// "dist-heartbeat-timeout").
using DistFlags = std::map<std::string, std::string>;
using EnvLookup = std::function<const char*(const char*)>;

// Throws cmpflow::Error naming the variable or flag, the value found and what is expected.
DistSettings dist_settings(const DistFlags& flags, const EnvLookup& env);
// The flag names dist_settings reads.
const std::vector<std::string>& dist_flag_names();

}  // namespace cmpflow::c10d
