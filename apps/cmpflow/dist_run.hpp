// `cmpflow run` over many processes (docs/distributed.md): the rendezvous, then every rank runs
// the graph with the communicator (the executor shares ticks and places nodes), watching the
// heartbeats.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "cmpflow/c10d/dist_settings.hpp"
#include "cmpflow/comm.hpp"
#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow::cli {

// Runs this rank's share of the graph through `run_here(comm, error)` (which returns the exit
// code and sets `error` on failure). A lost rank or an abort sets `interrupt` (the executor
// then stops) and the exit code is 1 on every rank.
int run_distributed(const c10d::DistSettings& settings, const ResolvedGraph& graph,
                    const Registry& registry, std::atomic<bool>& interrupt,
                    const std::function<int(Communicator&, std::string&)>& run_here);

// Writes `line` and a newline to stderr in one write(2): the ranks and their launcher share one
// stderr, where a message written in pieces interleaves with another process's.
void print_line(const std::string& line);

// `cmpflow launch -n N -- COMMAND...` (argv after "launch").
int launch(const std::vector<std::string>& args);

}  // namespace cmpflow::cli
