// cmpflow export: the plugin's exporter node run in a scratch run directory beside --out, its
// artifacts then renamed to --out (an earlier export there is replaced only on success).
#include "export_command.hpp"

#include <unistd.h>

#include <fstream>
#include <iostream>

#include "cmpflow/executor.hpp"
#include "cmpflow/graph.hpp"

namespace cmpflow::cli {
namespace fs = std::filesystem;

namespace {

std::string capitalised(std::string s) {
  if (!s.empty() && s[0] >= 'a' && s[0] <= 'z') s[0] = static_cast<char>(s[0] - 'a' + 'A');
  return s;
}

// The node type <plugin>.Export<Kind>, the one that exports `kind`.
const NodeType& find_exporter(const std::string& kind, const Registry& registry) {
  const std::string suffix = ".Export" + capitalised(kind);
  std::vector<std::string> found, kinds;
  for (const auto& name : registry.node_type_names()) {
    const auto dot = name.find(".Export");
    if (dot == std::string::npos) continue;
    std::string k = name.substr(dot + 7);
    if (!k.empty()) k[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(k[0])));
    kinds.push_back(k);
    if (name.size() > suffix.size() && name.ends_with(suffix)) found.push_back(name);
  }
  if (found.empty()) {
    std::string list;
    for (const auto& k : kinds) list += (list.empty() ? "" : ", ") + k;
    throw UsageProblem("no plugin exports '" + kind + "' (no node type named <plugin>" + suffix +
                       "); the loaded plugins export: " + (list.empty() ? "nothing" : list) +
                       did_you_mean(kind, kinds));
  }
  if (found.size() > 1) {
    throw UsageProblem("two plugins export '" + kind + "': " + found[0] + " and " + found[1]);
  }
  return *registry.find_node(found.front());
}

// The `key:` of node `id` in a manifest (its nodes: map, two-space indented entries).
std::string manifest_key(const fs::path& manifest, const std::string& id, bool* listed) {
  std::ifstream in(manifest);
  bool in_nodes = false, in_node = false;
  for (std::string line; std::getline(in, line);) {
    if (line == "nodes:") {
      in_nodes = true;
    } else if (in_nodes && !line.empty() && line[0] != ' ') {
      in_nodes = false;
    } else if (in_nodes && line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ') {
      in_node = line == "  " + id + ":";
      *listed = *listed || in_node;
    } else if (in_node && line.rfind("    key: ", 0) == 0) {
      return line.substr(9);
    }
  }
  return {};
}

// SOURCE as a path the exporter reads: an existing file or folder as it is; RUN_DIR/NODE of a
// node the run restored from the cache (so it wrote no folder) as its cache entry.
fs::path resolve_source(const ExportRequest& r) {
  const fs::path source(r.source);
  std::error_code ec;
  if (fs::exists(source, ec)) return fs::absolute(source);
  const fs::path run = source.parent_path(), manifest = run / "manifest.yaml";
  if (!fs::is_regular_file(manifest, ec)) {
    throw Error(r.source + " does not exist (nor is it RUN_DIR/NODE: " + run.string() +
                " has no manifest.yaml)");
  }
  const std::string id = source.filename().string();
  bool listed = false;
  const std::string key = manifest_key(manifest, id, &listed);
  if (!listed) throw Error("run " + run.string() + " has no node '" + id + "'");
  if (key.size() < 3) {
    throw Error("node '" + id + "' of run " + run.string() +
                " wrote no folder and has no cache key; rerun the graph with the node");
  }
  std::vector<fs::path> dirs = r.cache_dirs;
  dirs.push_back(run.parent_path().parent_path() / ".cache");
  std::string looked;
  for (const auto& d : dirs) {
    const fs::path entry = d / key.substr(0, 2) / key;
    if (fs::is_directory(entry, ec)) return fs::absolute(entry);
    looked += (looked.empty() ? "" : ", ") + d.string();
  }
  throw Error("node '" + id + "' of run " + run.string() + " was restored from the cache (key " +
              key + "), whose entry is in none of: " + looked + "; pass --cache DIR");
}

std::string yaml_quoted(const std::string& s) {
  std::string o = "'";
  for (const char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

void move_into_place(const fs::path& made, const fs::path& out) {
  const fs::path old = out.string() + ".old-" + std::to_string(::getpid());
  std::error_code ec;
  const bool had = fs::exists(out, ec);
  if (had) fs::rename(out, old);
  fs::rename(made, out, ec);
  if (ec) {
    if (had) fs::rename(old, out);
    throw Error("cannot move the export to " + out.string() + ": " + ec.message());
  }
  if (had) fs::remove_all(old, ec);
}

}  // namespace

int export_command(const ExportRequest& r, const Registry& registry) {
  const NodeType& exporter = find_exporter(r.kind, registry);
  if (r.out.empty()) throw UsageProblem("export " + r.kind + " needs --out DIR");
  const bool has_format = exporter.contract.find_param("format") != nullptr;
  if (!r.format.empty() && !has_format) {
    throw UsageProblem("--format means nothing to `cmpflow export " + r.kind + "`");
  }
  const fs::path source = resolve_source(r);
  const fs::path out = fs::absolute(r.out).lexically_normal();
  const fs::path parent = out.parent_path();
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw Error("--out " + out.string() + " is a file, not a directory");
  }
  fs::create_directories(parent, ec);
  const fs::path scratch =
      parent / ("." + out.filename().string() + ".export-" + std::to_string(::getpid()));
  // A folder the export cannot be written into is refused before anything runs.
  if (ec || !fs::create_directory(scratch, ec) || ec) {
    throw Error("--out " + out.string() + ": cannot write into " + parent.string() + " (" +
                (ec ? ec.message() : std::string("not a directory")) + ")");
  }
  fs::remove(scratch, ec);
  std::string graph = "cmpflow: 1\nname: export-" + r.kind +
                      "\nnodes:\n  export:\n    type: " + exporter.contract.type() +
                      "\n    params: {source: " + yaml_quoted(source.string());
  if (!r.format.empty()) graph += ", format: " + yaml_quoted(r.format);
  graph += "}\n";
  const ResolvedGraph g = resolve(load_graph_text(graph, "<export " + r.kind + ">"), registry);
  RunOptions opt;
  opt.threads = 1;
  opt.run_dir = scratch;
  opt.use_cache = false;
  const RunResult result = run_graph(g, registry, opt);
  if (!result.ok) {
    fs::remove_all(scratch, ec);
    const auto at = result.error.find("failed: ");
    throw Error("export " + r.kind + " " + r.source + ": " +
                (at == std::string::npos ? result.error : result.error.substr(at + 8)));
  }
  try {
    move_into_place(scratch / "export", out);
  } catch (...) {
    fs::remove_all(scratch, ec);
    throw;
  }
  fs::remove_all(scratch, ec);
  std::cout << "exported " << r.kind << " " << r.source << " to " << out.string() << "\n";
  for (const auto& e : fs::directory_iterator(out, ec)) {
    std::cout << "  " << e.path().filename().string() << "\n";
  }
  return 0;
}

}  // namespace cmpflow::cli
