// cmpflow::Communicator on PyTorch's c10d: ProcessGroupGloo over a TCPStore that rank 0 hosts.
//
// connect() does the rendezvous and fails fast with a message naming the setting at fault:
// the store unreachable within connect_timeout_s, a rank claimed by two processes, ranks that
// did not join in time, a different world size, CMPFLOW_DIST_TOKEN missing on one side or
// different, a different graph hash or plugin set. Then a heartbeat thread (its own store
// connection) sets `cmpflow/hb/<rank>` every heartbeat_interval_s and watches the others'; a rank
// silent for heartbeat_timeout_s, an abort from another rank, or the store gone (rank 0 lost)
// make this process fail: `on_lost` is called once with the message (from the heartbeat thread),
// blocked waits throw CommError, and after a grace period the process exits with code 1 if it
// has not ended by itself (a collective may be blocked on the lost rank).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cmpflow/c10d/dist_settings.hpp"
#include "cmpflow/comm.hpp"

namespace cmpflow::c10d {

// What every rank must agree on, compared at the rendezvous.
struct Identity {
  std::string graph_hash;            // ResolvedGraph::hash()
  std::vector<std::string> plugins;  // "name version build_hash", one per plugin, in load order
};

struct ConnectOptions {
  DistSettings settings;
  Identity identity;
  // Called once, from the heartbeat thread, when this run must stop (a rank lost, an abort).
  std::function<void(const std::string& message)> on_lost;
  double exit_grace_s = 5;  // then _exit(1) if the process is still running
};

class C10dCommunicator : public Communicator {
 public:
  // Blocks for the rendezvous; throws CommError (bad settings, peers that disagree, timeouts).
  static std::unique_ptr<C10dCommunicator> connect(const ConnectOptions& options);
  // Blocks until rank `r` has called finish(); throws CommError when the run fails first.
  virtual void wait_finished(int r) = 0;
  // The failure that stopped this run ("" while none).
  virtual std::string failure() const = 0;
};

// The name of the entry below.
inline constexpr const char* kC10dConnectSymbol = "cmpflow_c10d_connect";

}  // namespace cmpflow::c10d

// The library's entry for programs that load it with dlopen (the CLI does, so that a
// one-process run never loads libtorch): connect(*options), or null with *error set.
extern "C" cmpflow::c10d::C10dCommunicator* cmpflow_c10d_connect(
    const cmpflow::c10d::ConnectOptions* options, std::string* error);
