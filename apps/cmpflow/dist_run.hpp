// `cmpflow run` over many processes (docs/distributed.md): the rendezvous, then — until the
// executor shards ticks and places nodes — rank 0 runs the whole graph while the other ranks
// wait for it, watching the heartbeats.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "cmpflow/c10d/dist_settings.hpp"
#include "cmpflow/comm.hpp"
#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow::cli {

// Runs the graph on rank 0 through `run_here(comm, error)` (which returns the exit code and
// sets `error` on failure); the other ranks join, wait for rank 0 and exit 0. A lost rank or an
// abort sets `interrupt` (the executor then stops) and the exit code is 1 on every rank.
int run_distributed(const c10d::DistSettings& settings, const ResolvedGraph& graph,
                    const Registry& registry, std::atomic<bool>& interrupt,
                    const std::function<int(Communicator&, std::string&)>& run_here);

// `cmpflow launch -n N -- COMMAND...` (argv after "launch").
int launch(const std::vector<std::string>& args);

}  // namespace cmpflow::cli
