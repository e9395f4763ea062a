// The rendezvous before the process group: claim the rank, exchange and compare every rank's
// hello (world size, token proof, graph hash, plugins). Internal to cmpflow_c10d.
#pragma once

#include <torch/csrc/distributed/c10d/Store.hpp>

#include <vector>

#include "cmpflow/c10d/c10d_communicator.hpp"
#include "store_util.hpp"

namespace cmpflow::c10d::detail {

// Connects to (rank 0: hosts) the TCPStore at master_addr:master_port within connect_timeout_s.
c10::intrusive_ptr<::c10d::Store> open_store(const DistSettings& s, bool host);

// Returns every rank's host and pid (index = rank). Throws CommError on any disagreement; a
// duplicate rank also leaves an abort for the other ranks.
std::vector<Peer> rendezvous(::c10d::Store& store, const DistSettings& s, const Identity& id);

}  // namespace cmpflow::c10d::detail
