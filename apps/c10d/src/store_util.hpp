// Small helpers on a c10d::Store shared by the rendezvous and the heartbeat (internal).
#pragma once

#include <torch/csrc/distributed/c10d/Store.hpp>

#include <string>
#include <vector>

#include "cmpflow/comm.hpp"

namespace cmpflow::c10d::detail {

inline const std::string kAbortKey = "cmpflow/abort";
inline std::string key(const std::string& what, int rank) {
  return "cmpflow/" + what + "/" + std::to_string(rank);
}

inline Bytes to_bytes(const std::string& s) { return Bytes(s.begin(), s.end()); }
inline std::string to_string(const std::vector<std::uint8_t>& b) {
  return std::string(b.begin(), b.end());
}

// "rank 2 (host node-b, pid 4242)" from what a rank said at the rendezvous.
struct Peer {
  std::string host;
  std::uint64_t pid = 0;
};
std::string peer_name(int rank, const Peer& p);

// The abort message another rank left, or "" (never blocks: check before get).
std::string read_abort(::c10d::Store& store, int self);
// The rank that left the abort (-1 when none or unreadable).
int abort_origin(::c10d::Store& store);

}  // namespace cmpflow::c10d::detail
