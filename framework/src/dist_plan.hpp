// What runs where in a run over many ranks (internal; docs/distributed.md "What runs where").
//
// Rank 0 decides, after its cache plan, and broadcasts the decision; every rank then computes
// the same answers from it:
// - a node restored from the cache is restored on rank 0;
// - a reentrant stream node without value outputs shares its ticks: tick t runs on rank
//   t mod size (every rank opens and closes it); each tick keeps its own seed, so its packets
//   are those of a one-process run;
// - a data-parallel node (Contract::data_parallel) runs on every rank at once; its outputs are
//   then on every rank (the node keeps them identical), and nothing of it travels;
// - every other node that runs has one owner: nodes with an estimated cost of at least
//   kPlaceAboveSeconds are spread by the longest first over the least loaded rank, the rest
//   run on rank 0; a node with an output that has no serializer stays with its consumers on
//   rank 0 (its values cannot travel).
// Needs: which ranks must receive an output. A consumer needs what it reads (a node sharing
// ticks reads its values on every rank, its packets on the tick's rank); rank 0 needs every
// output it keeps (a cache entry, a graph output).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cmpflow/comm.hpp"
#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow::detail {

struct DistPlan {
  static constexpr int kShared = -1;  // owner of a node whose ticks are shared
  static constexpr int kAll = -2;     // owner of a data-parallel node: every rank runs it
  static constexpr double kPlaceAboveSeconds = 1.0;
  enum State : std::uint8_t { kRun = 0, kRestore = 1, kSkip = 2 };

  int size = 1;
  int threads = 1;                 // rank 0's --threads (every rank must run with the same)
  std::vector<std::uint8_t> state;  // per node
  std::vector<std::uint8_t> keep;   // per node: rank 0 keeps its outputs (cache, graph output)
  std::vector<int> owner;           // per node: its rank, or kShared
  std::vector<double> cost;         // per node: the estimate it was placed by (seconds)

  bool shared(std::size_t i) const { return owner[i] == kShared; }
  bool everywhere(std::size_t i) const { return owner[i] == kAll; }
  int tick_owner(std::size_t i, std::int64_t t) const {
    return owner[i] >= 0 ? owner[i] : static_cast<int>(t % size);
  }
  // Whether `rank` runs any of node i's work (its task, its open/ticks/close).
  bool runs_on(std::size_t i, int rank) const {
    return state[i] != kSkip && (owner[i] < 0 || owner[i] == rank);
  }

  Bytes encode() const;
  // Reads what rank 0 broadcast, checking every count and code against the graph.
  static DistPlan decode(const Bytes& bytes, std::size_t nodes);
};

// Decides the owners (plan.state, keep and cost set; plan.owner filled). Deterministic.
void place_nodes(const ResolvedGraph& g, const Registry& registry, DistPlan& plan);

// Whether node i shares its ticks when it runs: per-tick, reentrant, no value outputs, every
// output serializable.
bool may_share_ticks(const ResolvedNode& n, const Registry& registry);

// Which ranks need each output of each node (computed from the plan, the same on every rank).
class Needs {
 public:
  Needs(const ResolvedGraph& g, const DistPlan& plan);
  bool value(std::size_t node, std::size_t out, int rank) const;
  bool packet(std::size_t node, std::size_t out, std::int64_t tick, int rank) const;
  // Whether `rank` must learn node's tick count from its owner (a stream consumer opens there).
  bool ticks(std::size_t node, int rank) const;
  // Whether `rank` needs anything of node i (any value, any packet of tick t, its count).
  bool any_value(std::size_t node, int rank) const;
  bool any_packet(std::size_t node, std::int64_t tick, int rank) const;

 private:
  struct Need {
    std::vector<char> ranks;  // fixed ranks
    bool tick_owner = false;  // and the rank that runs the tick (t mod size)
  };
  const DistPlan& plan_;
  std::vector<std::vector<Need>> out_;    // [node][output]
  std::vector<std::vector<char>> ticks_;  // [node][rank]
};

// The cost history: each node's last wall time in seconds, by node id, per graph name, kept in
// <cache>/times/. Read by rank 0 to place nodes; written after a run (atomically; a malformed
// file is ignored: it is an estimate).
std::map<std::string, double> read_costs(const std::filesystem::path& cache_dir,
                                         const std::string& graph_name);
void record_costs(const std::filesystem::path& cache_dir, const std::string& graph_name,
                  const std::map<std::string, double>& seconds);

}  // namespace cmpflow::detail
