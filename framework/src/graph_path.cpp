// The graph search path: where `cmpflow:NAME` (in `extends` and `include`) is looked up.
#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "cmpflow/data_dir.hpp"
#include "cmpflow/graph.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

namespace {

constexpr std::string_view kNameChars = " (a name holds ASCII letters, digits, '_', '-', '.', '/')";

// The graphs under `dir` as names (relative paths of its .yaml files), for "did you mean".
void collect_names(const fs::path& dir, std::vector<std::string>& names) {
  constexpr std::size_t kMaxNames = 2000;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (names.size() >= kMaxNames) return;
    if (it->path().extension() == ".yaml" && it->is_regular_file(ec)) {
      names.push_back(it->path().lexically_relative(dir).generic_string());
    }
  }
}

}  // namespace

std::vector<GraphDir> graph_directories(const GraphSearch& search) {
  std::vector<GraphDir> dirs;
  for (const auto& d : search.explicit_dirs) dirs.push_back({d, "--graph-path"});
  if (search.use_environment) {
    if (const char* env = std::getenv("CMPFLOW_GRAPH_PATH"); env != nullptr) {
      const std::string s = env;
      std::size_t start = 0;
      while (start <= s.size()) {
        const auto colon = s.find(':', start);
        const std::string part =
            s.substr(start, colon == std::string::npos ? s.npos : colon - start);
        if (!part.empty()) dirs.push_back({part, "$CMPFLOW_GRAPH_PATH"});
        if (colon == std::string::npos) break;
        start = colon + 1;
      }
    }
  }
  if (search.use_stock) {
    if (const fs::path data = find_data_dir(); !data.empty()) {
      dirs.push_back({data / "graphs", "stock graphs"});
    }
  }
  return dirs;
}

std::string graph_name_problem(const std::string& name) {
  if (name.empty()) return "is empty (write e.g. cmpflow:deploy.yaml)";
  if (name.front() == '/')
    return "is an absolute path (a name is relative to the graph search path)";
  std::size_t start = 0;
  while (start <= name.size()) {
    const auto slash = name.find('/', start);
    const std::string part =
        name.substr(start, slash == std::string::npos ? name.npos : slash - start);
    if (part.empty()) return "has an empty path component ('//' or a trailing '/')";
    if (part == "..") return "leaves the graph search path ('..' is not allowed)";
    if (part == ".") return "has a '.' component (write the name without it)";
    for (char c : part) {
      const auto u = static_cast<unsigned char>(c);
      if (u >= 0x80) return "contains a non-ASCII character" + std::string(kNameChars);
      if (std::isalnum(u) == 0 && c != '_' && c != '-' && c != '.') {
        return "contains '" + std::string(1, c) + "'" + std::string(kNameChars);
      }
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return "";
}

fs::path find_graph(const std::string& name, const GraphSearch& search) {
  const std::string written = std::string(kStockGraphPrefix) + name;
  if (const std::string problem = graph_name_problem(name); !problem.empty()) {
    throw Error("graph name '" + written + "' " + problem);
  }
  const std::vector<GraphDir> dirs = graph_directories(search);
  std::string looked;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& d : dirs) {
    const fs::path file = d.dir / name;
    if (fs::is_regular_file(file, ec)) return file;
    looked += (looked.empty() ? "" : ", ") + file.string() + " (" + d.origin + ")";
    collect_names(d.dir, names);
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  if (dirs.empty()) {
    throw Error("graph '" + written + "' not found: the graph search path is empty (no " +
                "--graph-path, no $CMPFLOW_GRAPH_PATH, no share/cmpflow/graphs; set " +
                "CMPFLOW_DATA_DIR or give --graph-path DIR)");
  }
  throw Error("graph '" + written + "' not found in the graph search path: looked for " + looked +
              did_you_mean(name, names));
}

}  // namespace cmpflow
