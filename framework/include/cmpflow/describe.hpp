// Descriptions generated from contracts alone: `cmpflow inspect`, `cmpflow dot`, `cmpflow schema`.
#pragma once

#include <string>

#include "cmpflow/graph.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow {

// The plugins and their node and value types, one line each.
std::string describe_registry(const Registry& registry);
// One node type's contract, like gst-inspect: doc, ports, params with kinds, defaults, ranges.
std::string describe_node_type(const NodeType& type);
// A Graphviz digraph: nodes labelled id and type; streams drawn bold, values thin.
std::string to_dot(const ResolvedGraph& graph);
// JSON Schema (draft 2020-12) of graph files, with every registered node type's params and
// ports, so editors can complete and check graph files.
std::string graph_json_schema(const Registry& registry);

}  // namespace cmpflow
