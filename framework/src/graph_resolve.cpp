// Resolving a GraphSpec against the registry: argument substitution, typed params, wiring checks,
// cycle detection and topological order. Every problem is collected with its place in the file.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <map>

#include "cmpflow/graph.hpp"
#include "cmpflow/hash.hpp"
#include "cmpflow/seed.hpp"
#include "yaml_out.hpp"

namespace cmpflow {

namespace {

struct Resolver {
  const GraphSpec& spec;
  const Registry& registry;
  std::vector<Diagnostic> diags;

  void error(const Location& where, std::string msg) { diags.push_back({where, std::move(msg)}); }

  std::vector<std::string> arg_names() const {
    std::vector<std::string> v;
    for (const auto& [k, a] : spec.args) v.push_back(k);
    return v;
  }

  // Replaces every ${name} with its argument's value. Returns false (and reports) on failure.
  bool substitute(const std::string& in, const Location& where, std::string& out) {
    out.clear();
    std::size_t i = 0;
    while (i < in.size()) {
      const auto start = in.find("${", i);
      if (start == std::string::npos) {
        out += in.substr(i);
        break;
      }
      out += in.substr(i, start - i);
      const auto end = in.find('}', start);
      if (end == std::string::npos) {
        error(where, "unterminated '${' in '" + in + "'");
        return false;
      }
      const std::string name = in.substr(start + 2, end - start - 2);
      auto it = std::find_if(spec.args.begin(), spec.args.end(),
                             [&](const auto& a) { return a.first == name; });
      if (it == spec.args.end()) {
        error(where, "'${" + name + "}' does not resolve: the graph has no argument '" + name +
                         "'" + did_you_mean(name, arg_names()) + " (declare it under 'args:')");
        return false;
      }
      out += it->second.value;
      i = end + 1;
    }
    return true;
  }

  static bool parse_int(const std::string& s, std::int64_t& v) {
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, v);
    return ec == std::errc() && p == e;
  }
  static bool parse_float(const std::string& s, double& v) {
    const char* b = s.data();
    const char* e = s.data() + s.size();
    if (b != e && *b == '+') ++b;
    auto [p, ec] = std::from_chars(b, e, v);
    return ec == std::errc() && p == e && std::isfinite(v);
  }

  std::string range_text(const Param& p) const {
    auto num = [&](double x) {
      return p.kind == Param::kInt ? std::to_string(static_cast<std::int64_t>(x))
                                   : to_string(ParamValue(x));
    };
    return "[" + (p.min ? num(*p.min) : "-inf") + ", " + (p.max ? num(*p.max) : "inf") + "]";
  }

  bool in_range(const Param& p, double x) const {
    return (!p.min || x >= *p.min) && (!p.max || x <= *p.max);
  }

  // A float-list param: each element substituted, parsed and ranged, the length checked.
  std::optional<ParamValue> typed_list(const Param& p, const RawParam& raw,
                                       const std::string& what) {
    if (!raw.is_list) {
      error(raw.where,
            what + " must be a list of numbers, e.g. [0.1, 0.2], found '" + raw.scalar + "'");
      return std::nullopt;
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < raw.items.size(); ++i) {
      std::string s;
      if (!substitute(raw.items[i], raw.item_where[i], s)) return std::nullopt;
      double x = 0;
      if (!parse_float(s, x)) {
        error(raw.item_where[i],
              what + ": element " + std::to_string(i) + " must be a number, found '" + s + "'");
        return std::nullopt;
      }
      if (!in_range(p, x)) {
        error(raw.item_where[i], what + ": element " + std::to_string(i) + " = " + s +
                                     " is out of range " + range_text(p));
        return std::nullopt;
      }
      v.push_back(x);
    }
    if (p.length && v.size() != *p.length) {
      error(raw.where, what + " needs exactly " + std::to_string(*p.length) + " numbers, found " +
                           std::to_string(v.size()));
      return std::nullopt;
    }
    return ParamValue(std::move(v));
  }

  // A param's value, typed, ranged and with its choices checked; nullopt after an error.
  std::optional<ParamValue> typed(const Param& p, const RawParam& raw, const std::string& what) {
    if (p.kind == Param::kFloatList) return typed_list(p, raw, what);
    if (raw.is_list) {
      error(raw.where, what + " must be a single " + to_string(p.kind) + ", found a list");
      return std::nullopt;
    }
    std::string s;
    if (!substitute(raw.scalar, raw.where, s)) return std::nullopt;
    switch (p.kind) {
      case Param::kBool:
        if (s == "true" || s == "True" || s == "yes") return ParamValue(true);
        if (s == "false" || s == "False" || s == "no") return ParamValue(false);
        error(raw.where, what + " must be a bool (true or false), found '" + s + "'");
        return std::nullopt;
      case Param::kInt: {
        std::int64_t v = 0;
        if (!parse_int(s, v)) {
          double big = 0;
          const bool integral = !s.empty() && s.find_first_not_of("+-0123456789") == std::string::npos;
          if (integral && parse_float(s, big)) {  // digits only, but beyond 64 bits
            error(raw.where, what + " = " + s + " is out of range " + range_text(p) +
                                 " (and beyond a 64-bit integer)");
          } else {
            error(raw.where, what + " must be an integer, found '" + s + "'");
          }
          return std::nullopt;
        }
        if (!in_range(p, static_cast<double>(v))) {
          error(raw.where, what + " = " + s + " is out of range " + range_text(p));
          return std::nullopt;
        }
        return ParamValue(v);
      }
      case Param::kFloat: {
        double v = 0;
        if (!parse_float(s, v)) {
          error(raw.where, what + " must be a number, found '" + s + "'");
          return std::nullopt;
        }
        if (!in_range(p, v)) {
          error(raw.where, what + " = " + s + " is out of range " + range_text(p));
          return std::nullopt;
        }
        return ParamValue(v);
      }
      case Param::kString:
        if (p.output_file) {
          if (const std::string problem = output_file_problem(s); !problem.empty()) {
            error(raw.where, what + " = '" + s + "' names a file the node writes, and " + problem);
            return std::nullopt;
          }
        }
        return ParamValue(s);
      case Param::kChoice:
        if (std::find(p.choices.begin(), p.choices.end(), s) == p.choices.end()) {
          std::string list;
          for (const auto& c : p.choices) list += (list.empty() ? "" : ", ") + c;
          error(raw.where, what + " must be one of " + list + ", found '" + s + "'" +
                               did_you_mean(s, p.choices));
          return std::nullopt;
        }
        return ParamValue(s);
      case Param::kFloatList:
        break;
    }
    return std::nullopt;
  }

  static bool type_matches(const std::string& produced, const std::string& wanted) {
    return produced == wanted || wanted == "Any";
  }
};

}  // namespace

bool ResolvedNode::uses_threads() const {
  return contract().needs_own_thread() || contract().threads_matter();
}

int ResolvedNode::threads_in(int run_threads) const {
  return threads > 0 ? std::min(threads, run_threads) : run_threads;
}

const ResolvedInput* ResolvedNode::find_input(const std::string& port) const {
  for (const auto& in : inputs)
    if (in.port->name == port) return &in;
  return nullptr;
}

std::size_t ResolvedGraph::index_of(const std::string& id) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].id == id) return i;
  std::vector<std::string> ids;
  for (const auto& n : nodes) ids.push_back(n.id);
  throw Error("the graph has no node '" + id + "'" + did_you_mean(id, ids));
}

std::uint64_t node_seed(std::uint64_t graph_seed, const std::string& node_id) {
  // FNV-1a over the id, mixed with the graph seed by splitmix64's finaliser.
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : node_id) h = (h ^ c) * 1099511628211ull;
  return splitmix64_mix(h ^ (graph_seed + kSplitMixIncrement));
}

std::uint64_t tick_seed(std::uint64_t seed, std::int64_t tick) {
  return splitmix64_mix(seed + kSplitMixIncrement * static_cast<std::uint64_t>(tick + 1));
}

namespace {

// resolve() as named passes over one graph: types and params, wiring, order (cycles), outputs,
// then either every diagnostic at once or the graph in topological order.
class Resolution {
 public:
  Resolution(const GraphSpec& spec, const Registry& registry)
      : spec_(spec),
        registry_(registry),
        r_{spec, registry, {}},
        nodes_(spec.nodes.size()),
        deps_(spec.nodes.size()) {
    for (std::size_t i = 0; i < spec.nodes.size(); ++i) {
      index_[spec.nodes[i].id] = i;
      ids_.push_back(spec.nodes[i].id);
    }
  }

  ResolvedGraph run() {
    if (spec_.name.empty()) {
      r_.error(spec_.where, "missing required key 'name' (names the run directory)");
    }
    if (spec_.nodes.empty()) {
      r_.error(spec_.where, "the graph has no nodes (add them under 'nodes:')");
    }
    for (std::size_t i = 0; i < spec_.nodes.size(); ++i) type_and_params(i);
    for (std::size_t i = 0; i < spec_.nodes.size(); ++i) threads(i);
    for (std::size_t i = 0; i < spec_.nodes.size(); ++i) wire(i);
    order();
    outputs();
    report_errors();
    return assemble();
  }

 private:
  // Pass 1: the node's type, and its params typed, ranged and defaulted.
  void type_and_params(std::size_t i) {
    const NodeSpec& ns = spec_.nodes[i];
    ResolvedNode& rn = nodes_[i];
    rn.id = ns.id;
    rn.where = ns.where;
    rn.seed = node_seed(spec_.seed, ns.id);
    if (ns.type.empty()) {
      r_.error(ns.where, "node '" + ns.id + "' has no 'type'");
      return;
    }
    rn.type = registry_.find_node(ns.type);
    if (rn.type == nullptr) {
      r_.error(ns.type_where, "node '" + ns.id + "': unknown node type '" + ns.type + "'" +
                                  did_you_mean(ns.type, registry_.node_type_names()) +
                                  " (`cmpflow inspect` lists the types)");
      return;
    }
    const Contract& c = rn.type->contract;
    std::vector<std::string> param_names;
    for (const auto& p : c.params()) param_names.push_back(p.name);
    for (const auto& [name, raw] : ns.params) {
      if (c.find_param(name) == nullptr) {
        r_.error(raw.where, "node '" + ns.id + "' (" + c.type() + ") has no param '" + name + "'" +
                                did_you_mean(name, param_names));
      }
    }
    std::vector<std::pair<std::string, ParamValue>> values;
    for (const auto& p : c.params()) {
      auto it = std::find_if(ns.params.begin(), ns.params.end(),
                             [&](const auto& kv) { return kv.first == p.name; });
      if (it == ns.params.end()) {
        if (!p.default_value) {
          r_.error(ns.where, "node '" + ns.id + "' (" + c.type() + ") needs param '" + p.name +
                                 "' (" + to_string(p.kind) + ": " + p.doc + ")");
          continue;
        }
        values.emplace_back(p.name, *p.default_value);
        continue;
      }
      auto v = r_.typed(p, it->second,
                        "param '" + p.name + "' of node '" + ns.id + "' (" + c.type() + ")");
      if (v) values.emplace_back(p.name, std::move(*v));
    }
    rn.params = Params(&c, std::move(values));
  }

  // Pass 1b: `threads: N`, substituted, an integer in [1, kMaxNodeThreads], on a node whose
  // contract counts threads.
  void threads(std::size_t i) {
    const NodeSpec& ns = spec_.nodes[i];
    ResolvedNode& rn = nodes_[i];
    if (!ns.threads || rn.type == nullptr) return;
    const RawParam& raw = *ns.threads;
    const std::string what = "'threads' of node '" + ns.id + "' (" + rn.contract().type() + ")";
    if (!rn.uses_threads()) {
      r_.error(raw.where, "node '" + ns.id + "' (type " + rn.contract().type() +
                              ") does not use threads; remove `threads:` (only a node whose "
                              "contract says own_thread() or depends_on_threads() takes it)");
      return;
    }
    std::string s;
    if (!r_.substitute(raw.scalar, raw.where, s)) return;
    std::int64_t v = 0;
    if (!Resolver::parse_int(s, v)) {
      r_.error(raw.where, what + " must be a positive integer, found '" + s + "'");
    } else if (v < 1) {
      r_.error(raw.where, what + " = " + s + " must be at least 1");
    } else if (v > kMaxNodeThreads) {
      r_.error(raw.where, what + " = " + s + " is more than " + std::to_string(kMaxNodeThreads) +
                              " (the run's --threads caps it anyway)");
    } else {
      rn.threads = static_cast<int>(v);
    }
  }

  // Pass 2: every input to its producer's output, the types and kinds checked at both ends.
  void wire(std::size_t i) {
    const NodeSpec& ns = spec_.nodes[i];
    ResolvedNode& rn = nodes_[i];
    if (rn.type == nullptr) return;
    const Contract& c = rn.type->contract;
    for (const auto& [port_name, ref] : ns.inputs) wire_input(i, port_name, ref);
    for (const auto& p : c.inputs()) {
      const bool wired = std::any_of(rn.inputs.begin(), rn.inputs.end(),
                                     [&](const ResolvedInput& x) { return x.port == &p; });
      const bool written = std::any_of(ns.inputs.begin(), ns.inputs.end(),
                                       [&](const auto& kv) { return kv.first == p.name; });
      if (!p.optional && !wired && !written) {
        r_.error(ns.where, "node '" + ns.id + "' (" + c.type() + ") needs input '" + p.name +
                               "' (" + to_string(p.kind) + " of " + p.type + ": " + p.doc + ")");
      }
    }
    // Keep the inputs in contract order.
    std::sort(rn.inputs.begin(), rn.inputs.end(),
              [&](const ResolvedInput& a, const ResolvedInput& b) {
                return a.port - c.inputs().data() < b.port - c.inputs().data();
              });
  }

  void wire_input(std::size_t i, const std::string& port_name, const PortRef& ref) {
    const NodeSpec& ns = spec_.nodes[i];
    ResolvedNode& rn = nodes_[i];
    const Contract& c = rn.type->contract;
    const Port* in = c.find_input(port_name);
    if (in == nullptr) {
      std::vector<std::string> in_names;
      for (const auto& p : c.inputs()) in_names.push_back(p.name);
      r_.error(ref.where, "node '" + ns.id + "' (" + c.type() + ") has no input port '" +
                              port_name + "'" + did_you_mean(port_name, in_names));
      return;
    }
    if (ref.node.empty()) return;  // malformed reference, reported while loading
    auto pit = index_.find(ref.node);
    if (pit == index_.end()) {
      r_.error(ref.where, "input '" + port_name + "' of node '" + ns.id + "' reads from node '" +
                              ref.node + "', which the graph does not have" +
                              did_you_mean(ref.node, ids_));
      return;
    }
    const ResolvedNode& producer = nodes_[pit->second];
    if (producer.type == nullptr) return;
    const Contract& pc = producer.type->contract;
    const Port* out = pc.find_output(ref.port);
    if (out == nullptr) {
      std::vector<std::string> outs;
      for (const auto& p : pc.outputs()) outs.push_back(p.name);
      r_.error(ref.where, "node '" + ref.node + "' (" + pc.type() + ") has no output port '" +
                              ref.port + "'" + did_you_mean(ref.port, outs));
      return;
    }
    const std::string from = "output '" + out->name + "' of node '" + ref.node + "' (" + pc.type() +
                             ", " + to_string(out->kind) + " of " + out->type + ")";
    const std::string to = "input '" + in->name + "' of node '" + ns.id + "' (" + c.type() + ", " +
                           to_string(in->kind) + " of " + in->type + ")";
    if (!Resolver::type_matches(out->type, in->type)) {
      r_.error(ref.where, "type mismatch: " + from + " cannot feed " + to);
      return;
    }
    if (out->kind == Port::kStream && in->kind == Port::kValue) {
      r_.error(ref.where, "kind mismatch: " + from + " cannot feed " + to +
                              "; a stream reaches a value input only through an aggregating node");
      return;
    }
    std::size_t out_index = 0;
    while (&pc.outputs()[out_index] != out) ++out_index;
    rn.inputs.push_back({in, pit->second, out, out_index});
    deps_[i].push_back(pit->second);
  }

  // Pass 3: cycles (depth-first; the first cycle found is named) and topological order.
  void order() {
    std::vector<int> state(spec_.nodes.size(), 0);  // 0 new, 1 on stack, 2 done
    std::vector<std::size_t> stack;
    bool cyclic = false;
    std::function<void(std::size_t)> visit = [&](std::size_t n) {
      if (cyclic) return;
      state[n] = 1;
      stack.push_back(n);
      for (std::size_t d : deps_[n]) {
        if (state[d] == 1) {
          // The stack runs consumer → producer; print it in data-flow order.
          auto it = std::find(stack.begin(), stack.end(), d);
          std::string cycle = spec_.nodes[d].id;
          for (auto back = stack.end(); back != it + 1;) cycle += " -> " + spec_.nodes[*--back].id;
          cycle += " -> " + spec_.nodes[d].id;
          r_.error(spec_.nodes[d].where, "cycle: " + cycle + " (each node feeds the next)");
          cyclic = true;
          return;
        }
        if (state[d] == 0) visit(d);
        if (cyclic) return;
      }
      stack.pop_back();
      state[n] = 2;
      order_.push_back(n);
    };
    for (std::size_t i = 0; i < spec_.nodes.size() && !cyclic; ++i)
      if (state[i] == 0) visit(i);
  }

  // Pass 4: the graph's outputs.
  void outputs() {
    for (const auto& [name, ref] : spec_.outputs) {
      if (ref.node.empty()) continue;
      auto pit = index_.find(ref.node);
      if (pit == index_.end()) {
        r_.error(ref.where, "graph output '" + name + "' reads from node '" + ref.node +
                                "', which the graph does not have" + did_you_mean(ref.node, ids_));
        continue;
      }
      const ResolvedNode& producer = nodes_[pit->second];
      if (producer.type == nullptr) continue;
      const auto& outs = producer.type->contract.outputs();
      const std::string& port = ref.port;  // clang 14 cannot capture a structured binding
      auto oit =
          std::find_if(outs.begin(), outs.end(), [&](const Port& p) { return p.name == port; });
      if (oit == outs.end()) {
        std::vector<std::string> names;
        for (const auto& p : outs) names.push_back(p.name);
        r_.error(ref.where, "node '" + ref.node + "' (" + producer.type->contract.type() +
                                ") has no output port '" + ref.port + "'" +
                                did_you_mean(ref.port, names));
        continue;
      }
      outputs_.push_back({name, pit->second, static_cast<std::size_t>(oit - outs.begin())});
    }
  }

  // Every problem at once, in file order.
  void report_errors() {
    if (r_.diags.empty()) return;
    std::stable_sort(
        r_.diags.begin(), r_.diags.end(), [](const Diagnostic& a, const Diagnostic& b) {
          if (a.where.file != b.where.file) return false;
          return std::tie(a.where.line, a.where.column) < std::tie(b.where.line, b.where.column);
        });
    throw GraphError(std::move(r_.diags));
  }

  // The graph, renumbered into topological order, with each node's consumers.
  ResolvedGraph assemble() {
    std::vector<std::size_t> new_index(spec_.nodes.size());
    for (std::size_t k = 0; k < order_.size(); ++k) new_index[order_[k]] = k;
    ResolvedGraph g;
    g.name = spec_.name;
    g.doc = spec_.doc;
    g.seed = spec_.seed;
    g.files = spec_.files;
    for (const auto& [k, a] : spec_.args) g.args.emplace_back(k, a.value);
    for (std::size_t k : order_) {
      ResolvedNode n = std::move(nodes_[k]);
      for (auto& in : n.inputs) in.producer = new_index[in.producer];
      g.nodes.push_back(std::move(n));
    }
    for (std::size_t k = 0; k < g.nodes.size(); ++k) {
      for (const auto& in : g.nodes[k].inputs) {
        auto& cons = g.nodes[in.producer].consumers;
        if (std::find(cons.begin(), cons.end(), k) == cons.end()) cons.push_back(k);
      }
    }
    for (auto& o : outputs_) o.node = new_index[o.node];
    g.outputs = std::move(outputs_);
    return g;
  }

  const GraphSpec& spec_;
  const Registry& registry_;
  Resolver r_;
  std::map<std::string, std::size_t> index_;  // spec order
  std::vector<std::string> ids_;
  std::vector<ResolvedNode> nodes_;
  std::vector<std::vector<std::size_t>> deps_;
  std::vector<std::size_t> order_;
  std::vector<ResolvedOutput> outputs_;
};

}  // namespace

ResolvedGraph resolve(const GraphSpec& spec, const Registry& registry) {
  return Resolution(spec, registry).run();
}

std::string ResolvedGraph::to_yaml(int run_threads) const {
  detail::YamlLines y;
  y.pair_raw(0, "cmpflow", std::to_string(kGraphFormatVersion)).pair(0, "name", name);
  if (!doc.empty()) y.pair(0, "doc", doc);
  y.pair_raw(0, "seed", std::to_string(seed));
  if (!args.empty()) {
    y.key(0, "args");
    for (const auto& [k, v] : args) y.pair(1, k, v);
  }
  y.key(0, "nodes");
  for (const auto& n : nodes) {
    y.key(1, n.id).pair(2, "type", n.contract().type());
    if (n.threads > 0) {
      std::string text = std::to_string(n.threads);
      if (run_threads > 0 && n.threads_in(run_threads) != n.threads) {
        text += "  # " + std::to_string(n.threads_in(run_threads)) + " in this run (--threads " +
                std::to_string(run_threads) + ")";
      }
      y.pair_raw(2, "threads", text);
    }
    if (!n.params.all().empty()) {
      y.key(2, "params");
      for (const auto& [k, v] : n.params.all()) {
        if (const auto* list = std::get_if<std::vector<double>>(&v)) {
          std::string flow = "[";
          for (std::size_t i = 0; i < list->size(); ++i) {
            flow += (i ? ", " : "") + detail::yaml_scalar(to_string(ParamValue((*list)[i])));
          }
          y.pair_raw(3, k, flow + "]");
        } else if (std::holds_alternative<std::string>(v)) {
          y.pair_raw(3, k, detail::yaml_quoted(to_string(v)));
        } else {
          y.pair(3, k, to_string(v));
        }
      }
    }
    if (!n.inputs.empty()) {
      y.key(2, "inputs");
      for (const auto& in : n.inputs) {
        y.pair(3, in.port->name, nodes[in.producer].id + "." + in.out_port->name);
      }
    }
  }
  if (!outputs.empty()) {
    y.key(0, "outputs");
    for (const auto& o : outputs) {
      y.pair(1, o.name,
             nodes[o.node].id + "." + nodes[o.node].contract().outputs()[o.out_index].name);
    }
  }
  return y.str();
}

std::string ResolvedGraph::hash() const { return sha256_hex(to_yaml()); }

}  // namespace cmpflow
