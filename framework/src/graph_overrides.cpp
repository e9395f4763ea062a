// --set overrides: `--set arg=value` sets a graph argument, `--set node.param=value` a node's
// param (a value written [a, b] is a list), applied to a loaded graph before it is resolved.
#include <yaml-cpp/yaml.h>

#include <algorithm>

#include "cmpflow/graph.hpp"
#include "keyed.hpp"

namespace cmpflow {

namespace {
using detail::find_pair;
using detail::set_pair;
}  // namespace

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error("--set " + text + ": expected KEY=VALUE, e.g. --set size=2000 or --set train.epochs=5");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void apply_overrides(GraphSpec& spec, const std::vector<Override>& overrides) {
  std::vector<Diagnostic> diags;
  const Location where{"--set", 0, 0};
  for (const auto& o : overrides) {
    const auto dot = o.key.find('.');
    if (dot == std::string::npos) {
      ArgSpec* a = find_pair(spec.args, o.key);
      if (a == nullptr) {
        std::vector<std::string> names;
        for (const auto& [k, v] : spec.args) names.push_back(k);
        for (const auto& n : spec.nodes) names.push_back(n.id);
        diags.push_back({where, "--set " + o.key + "=" + o.value + ": the graph has no argument '" +
                                    o.key + "'" + did_you_mean(o.key, names) +
                                    " (a param is set as NODE.PARAM=VALUE)"});
        continue;
      }
      *a = ArgSpec{o.value, Location{"--set " + o.key, 0, 0}};
      continue;
    }
    const std::string id = o.key.substr(0, dot), param = o.key.substr(dot + 1);
    auto it = std::find_if(spec.nodes.begin(), spec.nodes.end(),
                           [&](const NodeSpec& n) { return n.id == id; });
    if (it == spec.nodes.end()) {
      std::vector<std::string> ids;
      for (const auto& n : spec.nodes) ids.push_back(n.id);
      diags.push_back({where, "--set " + o.key + "=" + o.value + ": the graph has no node '" + id +
                                  "'" + did_you_mean(id, ids)});
      continue;
    }
    RawParam p;
    p.where = Location{"--set " + o.key, 0, 0};
    // A value written [a, b, c] is a list, anything else a scalar.
    try {
      const YAML::Node v = YAML::Load(o.value);
      if (v.IsSequence()) {
        p.is_list = true;
        for (const auto& item : v) {
          p.items.push_back(item.IsScalar() ? item.Scalar() : std::string("?"));
          p.item_where.push_back(p.where);
        }
      } else {
        p.scalar = o.value;
      }
    } catch (const YAML::Exception&) {
      p.scalar = o.value;
    }
    set_pair(it->params, param, std::move(p));
  }
  if (!diags.empty()) throw GraphError(std::move(diags));
}

}  // namespace cmpflow
