// Loading graph files: YAML → GraphSpec, with `extends` overlays, `include`d fragments and
// `remove` (--set overrides: graph_overrides.cpp; `cmpflow:NAME` lookup: graph_path.cpp).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>

#include "cmpflow/graph.hpp"
#include "cmpflow/names.hpp"
#include "keyed.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

namespace {

Location loc(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return {file, 0, 0};
  return {file, m.line + 1, m.column + 1};
}

// Collects diagnostics while reading one file.
struct Reader {
  std::string file;
  std::vector<Diagnostic>& diags;

  void error(const Location& where, std::string msg) { diags.push_back({where, std::move(msg)}); }
  void error(const YAML::Node& n, std::string msg) { error(loc(file, n), std::move(msg)); }

  // Iterates a map, reporting duplicate keys (yaml-cpp silently keeps the first).
  template <class F>
  void each_key(const YAML::Node& map, const std::string& what, F&& f) {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const YAML::Node key = it->first;
      if (!key.IsScalar()) {
        error(key, what + " keys must be plain names");
        continue;
      }
      const std::string k = key.Scalar();
      if (!seen.insert(k).second) {
        error(key, "'" + k + "' appears twice in " + what);
        continue;
      }
      f(k, key, it->second);
    }
  }

  bool expect_map(const YAML::Node& n, const std::string& what) {
    if (n.IsMap()) return true;
    if (n.IsNull()) return false;
    error(n, what + " must be a mapping (key: value)");
    return false;
  }

  bool scalar(const YAML::Node& n, const std::string& what, std::string& out) {
    if (n.IsScalar()) {
      out = n.Scalar();
      return true;
    }
    error(n, what + " must be a single value, found a " + (n.IsMap() ? "mapping" : n.IsSequence() ? "list" : "null"));
    return false;
  }

  void unknown_key(const YAML::Node& key, const std::string& k, const std::string& where,
                   const std::vector<std::string>& allowed) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    error(key, "unknown key '" + k + "' in " + where + did_you_mean(k, allowed) +
                   "; allowed: " + list);
  }

  PortRef port_ref(const YAML::Node& n, const std::string& what) {
    PortRef r;
    r.where = loc(file, n);
    if (n.IsNull()) {
      r.is_null = true;
      return r;
    }
    std::string s;
    if (!scalar(n, what, s)) return r;
    const auto dot = s.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == s.size() ||
        s.find('.', dot + 1) != std::string::npos) {
      error(n, what + " must be written 'node.port', found '" + s + "'");
      return r;
    }
    r.node = s.substr(0, dot);
    r.port = s.substr(dot + 1);
    return r;
  }

  RawParam raw_param(const YAML::Node& n, const std::string& what) {
    RawParam p;
    p.where = loc(file, n);
    if (n.IsNull()) {
      p.is_null = true;
    } else if (n.IsScalar()) {
      p.scalar = n.Scalar();
    } else if (n.IsSequence()) {
      p.is_list = true;
      for (const auto& item : n) {
        std::string s;
        if (scalar(item, "an element of " + what, s)) {
          p.items.push_back(s);
          p.item_where.push_back(loc(file, item));
        }
      }
    } else {
      error(n, what + " must be a value or a list of values, found a mapping");
    }
    return p;
  }
};

const std::vector<std::string> kTopKeys = {"cmpflow", "name",    "doc",     "seed",  "args",
                                           "nodes",   "outputs", "extends", "include", "remove"};
// A fragment (a file named by `include`) holds nodes, the args they read and the outputs they
// offer; the graph that includes it names, seeds and overlays.
const std::vector<std::string> kFragmentKeys = {"cmpflow", "doc",     "args",
                                                "nodes",   "outputs", "include"};
const std::vector<std::string> kNodeKeys = {"type", "params", "inputs", "threads", "doc"};

using detail::find_pair;
using detail::set_pair;

void read_file_text(const fs::path& file, std::string& text, const Location& from,
                    std::vector<Diagnostic>& diags) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    diags.push_back({from, "cannot read graph file " + file.string()});
    return;
  }
  std::ostringstream s;
  s << in.rdbuf();
  text = s.str();
}

}  // namespace

// See cmpflow/names.hpp.
std::string plain_name_problem(const std::string& name, bool allow_dash) {
  if (name.empty()) return "is empty";
  for (std::size_t i = 0; i < name.size();) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (std::isalnum(c) != 0 && c < 0x80) {
      ++i;
      continue;
    }
    if (c == '_' || (c == '-' && allow_dash)) {
      ++i;
      continue;
    }
    // Decode one UTF-8 sequence for the message (an invalid byte is shown as itself).
    std::uint32_t cp = c;
    std::size_t len = 1;
    if (c >= 0xc0 && c < 0xe0) {
      len = 2;
      cp = c & 0x1f;
    } else if (c >= 0xe0 && c < 0xf0) {
      len = 3;
      cp = c & 0x0f;
    } else if (c >= 0xf0 && c < 0xf8) {
      len = 4;
      cp = c & 0x07;
    }
    if (i + len > name.size()) len = 1, cp = c;
    for (std::size_t k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(name[i + k]) & 0x3f);
    char code[16];
    std::snprintf(code, sizeof code, "U+%04X", cp);
    return "contains '" + name.substr(i, len) + "' (" + code +
           "); use ASCII letters, digits" + (allow_dash ? ", '_' and '-'" : " and '_'");
  }
  return "";
}

namespace {

// What one load shares across the files it reads: the chain of files being read (a file that
// extends or includes itself, directly or not, is a loop) and the fragments already included
// (a fragment is merged once, however many files include it).
struct LoadState {
  std::vector<fs::path> chain;
  std::set<fs::path> included;
  std::vector<Diagnostic>& diags;
  const GraphSearch& search;
};

// The file an `extends` or `include` value names: `cmpflow:NAME` through the graph search path,
// anything else relative to the naming file's directory. Empty (and a diagnostic at `from`) when
// a `cmpflow:` name is invalid or found nowhere.
fs::path graph_reference(const std::string& written, const fs::path& base_dir, const Location& from,
                         const char* how, LoadState& st) {
  if (written.rfind(kStockGraphPrefix, 0) != 0) return base_dir / written;
  try {
    return find_graph(written.substr(kStockGraphPrefix.size()), st.search);
  } catch (const Error& e) {
    st.diags.push_back({from, std::string(how) + ": " + e.what()});
    return {};
  }
}

// Reads one document; merges it over `parent` when it extends one.
void load_into(GraphSpec& spec, const std::string& text, const std::string& file,
               const fs::path& base_dir, LoadState& st);
void include_fragment(GraphSpec& spec, const fs::path& path, const Location& from, LoadState& st);

// Reads a file named by `extends` or `include`: nullopt (and a diagnostic) when it is missing,
// unreadable or already being read.
std::optional<std::string> open_graph_file(const fs::path& path, const Location& from,
                                           const char* how, LoadState& st, fs::path& canon) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    st.diags.push_back({from, "graph file " + path.string() + " does not exist"});
    return std::nullopt;
  }
  canon = fs::weakly_canonical(path, ec);
  if (std::find(st.chain.begin(), st.chain.end(), canon) != st.chain.end()) {
    std::string cycle;
    for (const auto& c : st.chain) cycle += c.filename().string() + " -> ";
    st.diags.push_back({from, std::string(how) + " loop: " + cycle + canon.filename().string()});
    return std::nullopt;
  }
  std::string text;
  const std::size_t before = st.diags.size();
  read_file_text(path, text, from, st.diags);
  if (st.diags.size() > before) return std::nullopt;
  return text;
}

void load_file_into(GraphSpec& spec, const fs::path& path, const Location& from, LoadState& st) {
  fs::path canon;
  const auto text = open_graph_file(path, from, "extends", st, canon);
  if (!text) return;
  st.chain.push_back(canon);
  load_into(spec, *text, path.string(), path.parent_path(), st);
  st.chain.pop_back();
}

// Parses a document; nullopt (and a diagnostic) when it is not YAML, not a mapping, or of another
// format version: nothing else is read from such a file.
// Where flow collections ([ ] and { }, outside quotes and comments) nest deeper than `limit`
// (yaml-cpp recurses once per level and fails without saying why), or nullopt.
std::optional<Location> too_deep(const std::string& file, const std::string& text, int limit) {
  int depth = 0, line = 1, column = 0;
  char quote = 0;
  bool comment = false;
  for (char c : text) {
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      comment = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return Location{file, line, column};
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

std::optional<YAML::Node> parse_document(Reader& r, const std::string& text, const char* what,
                                         const char* needs) {
  constexpr int kMaxNesting = 64;
  if (const auto where = too_deep(r.file, text, kMaxNesting)) {
    r.error(*where, "nested too deep: more than " + std::to_string(kMaxNesting) +
                        " levels of [ ] and { } (a graph needs a few)");
    return std::nullopt;
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Location where{r.file, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column + 1};
    r.error(where, "malformed YAML: " + e.msg);
    return std::nullopt;
  }
  if (!root.IsMap()) {
    r.error(Location{r.file, 1, 1}, std::string(what) + " must be a mapping with 'cmpflow: " +
                                        std::to_string(kGraphFormatVersion) + "'" + needs);
    return std::nullopt;
  }
  const YAML::Node version = root["cmpflow"];
  if (!version) {
    r.error(Location{r.file, 1, 1}, "missing required key 'cmpflow' (the format version; this "
                                    "cmpflow reads 'cmpflow: " +
                                        std::to_string(kGraphFormatVersion) + "')");
    return std::nullopt;
  }
  if (!version.IsScalar() || version.Scalar() != std::to_string(kGraphFormatVersion)) {
    r.error(version, "unsupported graph format version '" +
                         (version.IsScalar() ? version.Scalar() : std::string("?")) +
                         "': this cmpflow reads version " + std::to_string(kGraphFormatVersion));
    return std::nullopt;
  }
  return root;
}

void check_keys(Reader& r, const YAML::Node& root, const std::string& what,
                const std::vector<std::string>& allowed) {
  r.each_key(root, what, [&](const std::string& k, const YAML::Node& key, const YAML::Node&) {
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      r.unknown_key(key, k, what, allowed);
    }
  });
}

// `include: [a.yaml, ...]`: each fragment's args and nodes, merged before the file's own.
void read_includes(GraphSpec& spec, Reader& r, const YAML::Node& root, const fs::path& base_dir,
                   LoadState& st) {
  const YAML::Node inc = root["include"];
  if (!inc) return;
  if (!inc.IsSequence()) {
    r.error(inc, "'include' must be a list of fragment files, e.g. [datasets/cubes-5000.yaml]");
    return;
  }
  for (const auto& item : inc) {
    std::string name;
    if (r.scalar(item, "an element of 'include'", name)) {
      const Location from = loc(r.file, item);
      const fs::path path = graph_reference(name, base_dir, from, "include", st);
      if (!path.empty()) include_fragment(spec, path, from, st);
    }
  }
}

// `args`; a fragment's only fill in what is not set yet (the including graph's own win).
void read_args(GraphSpec& spec, Reader& r, const YAML::Node& root, bool defaults_only) {
  const YAML::Node args = root["args"];
  if (!args || !r.expect_map(args, "'args'")) return;
  r.each_key(args, "'args'", [&](const std::string& k, const YAML::Node&, const YAML::Node& v) {
    std::string value;
    if (!r.scalar(v, "argument '" + k + "'", value)) return;
    if (defaults_only && find_pair(spec.args, k) != nullptr) return;
    set_pair(spec.args, k, ArgSpec{value, loc(r.file, v)});
  });
}

void read_remove(GraphSpec& spec, Reader& r, const YAML::Node& root) {
  const YAML::Node rm = root["remove"];
  if (!rm) return;
  if (!rm.IsSequence()) {
    r.error(rm, "'remove' must be a list of node ids");
    return;
  }
  for (const auto& item : rm) {
    std::string id;
    if (!r.scalar(item, "an element of 'remove'", id)) continue;
    auto it = std::find_if(spec.nodes.begin(), spec.nodes.end(),
                           [&](const NodeSpec& n) { return n.id == id; });
    if (it == spec.nodes.end()) {
      std::vector<std::string> ids;
      for (const auto& n : spec.nodes) ids.push_back(n.id);
      r.error(item, "'remove' names node '" + id + "', which the graphs it extends do not have" +
                        did_you_mean(id, ids));
    } else {
      spec.nodes.erase(it);
    }
  }
}

// `threads: N` (typed when resolved: it may be "${arg}"); `~` in an overlay: back to the run's.
void read_threads(NodeSpec& node, Reader& r, const std::string& id, const YAML::Node& v) {
  if (!v.IsNull() && !v.IsScalar()) {
    r.error(v, "'threads' of node '" + id + "' must be a positive integer, found a " +
                   (v.IsMap() ? "mapping" : "list"));
    return;
  }
  node.threads = r.raw_param(v, "'threads'");
}

// One node's body merged into `node` (a new node, or the parent's of the same id).
void read_node_body(NodeSpec& node, Reader& r, const std::string& id, const YAML::Node& body) {
  r.each_key(body, "node '" + id + "'",
             [&](const std::string& k, const YAML::Node& kk, const YAML::Node& v) {
               std::string sv;
               if (k == "type") {
                 if (r.scalar(v, "'type'", sv)) {
                   node.type = sv;
                   node.type_where = loc(r.file, v);
                 }
               } else if (k == "doc") {
                 if (r.scalar(v, "'doc'", sv)) node.doc = sv;
               } else if (k == "params") {
                 if (!r.expect_map(v, "'params' of node '" + id + "'")) return;
                 r.each_key(v, "the params of node '" + id + "'",
                            [&](const std::string& pk, const YAML::Node&, const YAML::Node& pv) {
                              set_pair(node.params, pk, r.raw_param(pv, "param '" + pk + "'"));
                            });
               } else if (k == "threads") {
                 read_threads(node, r, id, v);
               } else if (k == "inputs") {
                 if (!r.expect_map(v, "'inputs' of node '" + id + "'")) return;
                 r.each_key(v, "the inputs of node '" + id + "'",
                            [&](const std::string& ik, const YAML::Node&, const YAML::Node& iv) {
                              set_pair(node.inputs, ik,
                                       r.port_ref(iv, "input '" + ik + "' of node '" + id + "'"));
                            });
               } else {
                 r.unknown_key(kk, k, "node '" + id + "'", kNodeKeys);
               }
             });
}

void read_nodes(GraphSpec& spec, Reader& r, const YAML::Node& root) {
  const YAML::Node nodes = root["nodes"];
  if (!nodes || !r.expect_map(nodes, "'nodes'")) return;
  std::unordered_map<std::string, std::size_t> by_id;  // the nodes so far, for merge by id
  for (std::size_t i = 0; i < spec.nodes.size(); ++i) by_id.emplace(spec.nodes[i].id, i);
  std::vector<std::string> inherited;  // the ids this file overlays (from extends or include)
  for (const auto& n : spec.nodes) inherited.push_back(n.id);
  r.each_key(nodes, "'nodes'", [&](const std::string& id, const YAML::Node& key,
                                   const YAML::Node& body) {
    NodeSpec* node = nullptr;
    if (auto it = by_id.find(id); it != by_id.end()) {
      node = &spec.nodes[it->second];  // merge by id
    } else {
      if (!inherited.empty() && body.IsMap() && !body["type"]) {
        r.error(key, "node '" + id + "' has no 'type', and the graphs it overlays have no node '" +
                         id + "' to merge into" + did_you_mean(id, inherited));
      }
      by_id.emplace(id, spec.nodes.size());
      spec.nodes.push_back(NodeSpec{});
      node = &spec.nodes.back();
      node->id = id;
    }
    node->where = loc(r.file, key);
    if (id.find('.') != std::string::npos) {
      r.error(key, "node id '" + id + "' may not contain '.' (inputs are written 'node.port')");
    } else if (const std::string problem = plain_name_problem(id); !problem.empty()) {
      r.error(key, "node id '" + id + "' " + problem);
    }
    if (!body.IsMap()) {
      if (!body.IsNull()) r.error(body, "node '" + id + "' must be a mapping with 'type'");
      return;
    }
    read_node_body(*node, r, id, body);
  });
}

void read_outputs(GraphSpec& spec, Reader& r, const YAML::Node& root) {
  const YAML::Node outs = root["outputs"];
  if (!outs || !r.expect_map(outs, "'outputs'")) return;
  r.each_key(outs, "'outputs'", [&](const std::string& k, const YAML::Node&, const YAML::Node& v) {
    set_pair(spec.outputs, k, r.port_ref(v, "output '" + k + "'"));
  });
}

void read_header(GraphSpec& spec, Reader& r, const YAML::Node& root) {
  std::string s;
  if (const YAML::Node n = root["name"]; n && r.scalar(n, "'name'", s)) {
    if (const std::string problem = plain_name_problem(s); !problem.empty()) {
      r.error(n, "graph name '" + s + "' " + problem + " (it names the run directory)");
    }
    spec.name = s;
  }
  if (const YAML::Node n = root["doc"]; n && r.scalar(n, "'doc'", s)) spec.doc = s;
  if (const YAML::Node n = root["seed"]; n && r.scalar(n, "'seed'", s)) {
    try {
      std::size_t used = 0;
      const unsigned long long v = std::stoull(s, &used);
      if (used != s.size() || s[0] == '-') throw std::invalid_argument(s);
      spec.seed = v;
    } catch (const std::exception&) {
      r.error(n, "'seed' must be a non-negative integer, found '" + s + "'");
    }
  }
}

// Overlay nulls have done their job once merged: drop them.
void drop_nulls(GraphSpec& spec) {
  for (auto& n : spec.nodes) {
    std::erase_if(n.params, [](const auto& p) { return p.second.is_null; });
    std::erase_if(n.inputs, [](const auto& p) { return p.second.is_null; });
    if (n.threads && n.threads->is_null) n.threads.reset();
  }
  std::erase_if(spec.outputs, [](const auto& p) { return p.second.is_null; });
}

void include_fragment(GraphSpec& spec, const fs::path& path, const Location& from, LoadState& st) {
  fs::path canon;
  std::error_code ec;
  if (st.included.count(fs::weakly_canonical(path, ec))) return;  // merged once already
  const auto text = open_graph_file(path, from, "include", st, canon);
  if (!text) return;
  Reader r{path.string(), st.diags};
  const auto root = parse_document(r, *text, "a fragment", " and 'nodes'");
  if (!root) return;
  check_keys(r, *root, "the fragment", kFragmentKeys);
  st.included.insert(canon);
  st.chain.push_back(canon);
  read_includes(spec, r, *root, path.parent_path(), st);
  st.chain.pop_back();
  spec.files.push_back(path);
  read_args(spec, r, *root, /*defaults_only=*/true);
  read_nodes(spec, r, *root);
  read_outputs(spec, r, *root);
}

void load_into(GraphSpec& spec, const std::string& text, const std::string& file,
               const fs::path& base_dir, LoadState& st) {
  Reader r{file, st.diags};
  const auto root = parse_document(r, text, "a graph file", ", 'name' and 'nodes'");
  if (!root) return;
  const std::size_t before = st.diags.size();
  check_keys(r, *root, "the graph", kTopKeys);
  if (const YAML::Node ext = (*root)["extends"]) {
    std::string parent;
    if (r.scalar(ext, "'extends'", parent)) {
      const fs::path path = graph_reference(parent, base_dir, loc(file, ext), "extends", st);
      if (!path.empty()) load_file_into(spec, path, loc(file, ext), st);
    }
  }
  if (st.diags.size() > before) return;
  spec.files.insert(spec.files.begin(), fs::path(file));
  spec.where = Location{file, 1, 1};
  read_header(spec, r, *root);
  read_includes(spec, r, *root, base_dir, st);
  read_args(spec, r, *root, /*defaults_only=*/false);
  read_remove(spec, r, *root);
  read_nodes(spec, r, *root);
  read_outputs(spec, r, *root);
  drop_nulls(spec);
}

}  // namespace

GraphSpec load_graph_file(const fs::path& file, const GraphSearch& search) {
  GraphSpec spec;
  std::vector<Diagnostic> diags;
  LoadState st{{}, {}, diags, search};
  load_file_into(spec, file, Location{file.string(), 0, 0}, st);
  if (!diags.empty()) throw GraphError(std::move(diags));
  return spec;
}

GraphSpec load_graph_text(const std::string& text, const std::string& file,
                          const fs::path& base_dir, const GraphSearch& search) {
  GraphSpec spec;
  std::vector<Diagnostic> diags;
  LoadState st{{}, {}, diags, search};
  load_into(spec, text, file, base_dir, st);
  if (!diags.empty()) throw GraphError(std::move(diags));
  return spec;
}

}  // namespace cmpflow
