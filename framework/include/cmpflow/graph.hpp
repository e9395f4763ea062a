// Graph files: loading (YAML, format version 1, `extends` overlays, `include`d fragments,
// `remove`; `cmpflow:NAME` through the graph search path), command-line overrides (--set), and
// resolution against the registry into a checked, executable graph.
//
// Nothing here calls a node's open or process: resolve() is `cmpflow check`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cmpflow/error.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow {

inline constexpr int kGraphFormatVersion = 1;
// The most a node's `threads:` may ask for (more is a typo, not a machine).
inline constexpr int kMaxNodeThreads = 4096;

// ---- The document as written (after overlays), before typing against contracts ----

struct RawParam {
  bool is_list = false;
  bool is_null = false;            // `key: ~` in an overlay: back to the default
  std::string scalar;              // when !is_list
  std::vector<std::string> items;  // when is_list
  std::vector<Location> item_where;
  Location where;
};

struct PortRef {
  std::string node, port;
  Location where;
  bool is_null = false;  // `port: ~` in an overlay: unwire
};

struct NodeSpec {
  std::string id;
  Location where;
  std::string type;
  Location type_where;
  std::string doc;
  std::vector<std::pair<std::string, RawParam>> params;
  std::vector<std::pair<std::string, PortRef>> inputs;
  std::optional<RawParam> threads;  // `threads: N` (a scalar, maybe "${arg}"); none: the run's
};

struct ArgSpec {
  std::string value;
  Location where;
};

struct GraphSpec {
  std::string name, doc;
  Location where;  // the top file
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, ArgSpec>> args;
  std::vector<NodeSpec> nodes;
  std::vector<std::pair<std::string, PortRef>> outputs;
  std::vector<std::filesystem::path> files;  // this file and every file it extends, child first
};

// ---- The graph search path: `extends: cmpflow:deploy.yaml`, `include: [cmpflow:NAME]` ----
// A name after `cmpflow:` is a relative path (letters, digits, '_', '-', '.', '/'; no '..',
// nothing absolute) looked up in, in order: --graph-path directories, $CMPFLOW_GRAPH_PATH
// (':'-separated), then the stock graphs, share/cmpflow/graphs (cmpflow/data_dir.hpp). The first
// directory holding the file wins. A graph outside the tree thereby overlays a stock graph by name.
inline constexpr std::string_view kStockGraphPrefix = "cmpflow:";
struct GraphSearch {
  std::vector<std::filesystem::path> explicit_dirs;  // --graph-path, in order
  bool use_environment = true;                       // $CMPFLOW_GRAPH_PATH
  bool use_stock = true;                             // share/cmpflow/graphs, when there is one
};
struct GraphDir {
  std::filesystem::path dir;
  std::string origin;  // "--graph-path", "$CMPFLOW_GRAPH_PATH", "stock graphs"
};
std::vector<GraphDir> graph_directories(const GraphSearch& search);
// What is wrong with NAME (the part after `cmpflow:`), "" when it is a valid name.
std::string graph_name_problem(const std::string& name);
// The file `cmpflow:NAME` names; throws Error saying what was looked for where (and a "did you
// mean" among the graphs found) when no directory has it, or what is wrong with NAME.
std::filesystem::path find_graph(const std::string& name, const GraphSearch& search);

// Reads a graph file and everything it extends. Throws GraphError (with file:line:column).
GraphSpec load_graph_file(const std::filesystem::path& file, const GraphSearch& search = {});
// Parses graph text; `file` names it in messages; `extends` is resolved relative to `base_dir`.
GraphSpec load_graph_text(const std::string& text, const std::string& file,
                          const std::filesystem::path& base_dir = {},
                          const GraphSearch& search = {});

// One `--set key=value`: `arg=value` for a graph argument, `node.param=value` for a param.
struct Override {
  std::string key, value;
};
Override parse_override(const std::string& text);  // throws Error on "no '='"
void apply_overrides(GraphSpec& spec, const std::vector<Override>& overrides);

// ---- The checked graph ----

struct ResolvedInput {
  const Port* port = nullptr;      // the consumer's input port
  std::size_t producer = 0;        // index into ResolvedGraph::nodes
  const Port* out_port = nullptr;  // the producer's output port
  std::size_t out_index = 0;       // index of out_port in the producer's outputs
};

struct ResolvedNode {
  std::string id;
  const NodeType* type = nullptr;
  Params params;
  std::vector<ResolvedInput> inputs;  // wired inputs, in contract order
  Location where;
  std::uint64_t seed = 0;
  std::vector<std::size_t> consumers;  // nodes reading any of this node's outputs
  int threads = 0;  // `threads: N` as resolved; 0: the field is absent (the run's --threads)
  const Contract& contract() const { return type->contract; }
  // Whether the node's threads are counted: its contract says own_thread() or
  // depends_on_threads(). Only such a node may carry `threads:`.
  bool uses_threads() const;
  // The threads the node gets in a run of `run_threads`: min(threads, run_threads), or
  // run_threads when the field is absent. ctx.threads(), the cache key and the core budget.
  int threads_in(int run_threads) const;
  const ResolvedInput* find_input(const std::string& port) const;
};

struct ResolvedOutput {
  std::string name;
  std::size_t node = 0;
  std::size_t out_index = 0;
};

struct ResolvedGraph {
  std::string name, doc;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> args;
  std::vector<ResolvedNode> nodes;  // topological order: producers before consumers
  std::vector<ResolvedOutput> outputs;
  std::vector<std::filesystem::path> files;

  std::size_t index_of(const std::string& id) const;  // throws Error when unknown
  // The resolved graph: every param, defaults included, and `threads:` where written. Given the
  // run's thread count, a node whose count it caps says so in a comment (`# 2 in this run`).
  std::string to_yaml(int run_threads = 0) const;
  std::string hash() const;     // sha256 of to_yaml()
};

// Types the graph against the registry's contracts. Throws GraphError listing every problem.
ResolvedGraph resolve(const GraphSpec& spec, const Registry& registry);

// Seeds: a node's is a hash of the graph seed and its id; a tick's adds the tick index.
std::uint64_t node_seed(std::uint64_t graph_seed, const std::string& node_id);
std::uint64_t tick_seed(std::uint64_t node_seed, std::int64_t tick);

}  // namespace cmpflow
