// The command line's arguments, help texts and graph helpers (cli.hpp).
#include "cli.hpp"

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <stdexcept>

#include "cmpflow/cache_admin.hpp"
#include "cmpflow/data_dir.hpp"
#include "cmpflow/describe.hpp"
#include "cmpflow/executor.hpp"

namespace cmpflow::cli {

namespace {

const char* kUsageText = R"(cmpflow — Contextual Movement Primitives on a typed dataflow graph

usage: cmpflow <command> [options]

commands:
  run GRAPH       check the graph, then run it (restoring cached stages)
  launch -n N -- run GRAPH ...  run on N local ranks (docs/distributed.md)
  check GRAPH     validate a graph (after overlays and --set) without running anything
  inspect [TYPE]  list plugins, node types and value types, or print one node type's contract
  dot GRAPH       print the graph as Graphviz (cmpflow dot g.yaml | dot -Tpng > g.png)
  schema          print the JSON Schema of graph files (all registered node types)
  cache ls|du|prune  list the output cache, its size, or remove entries least recently used first
  new plugin NAME [DIR]  write a plugin project (CMake, a node, its test, a graph) into DIR
  export model|dataset SOURCE --out DIR  a model or dataset as files Python and NumPy read

common options:
  --plugin-path DIR   load plugins from DIR first (repeatable; then $CMPFLOW_PLUGIN_PATH,
                      then ../lib/cmpflow next to the binary)
  --graph-path DIR    look up `extends: cmpflow:NAME` and `include: [cmpflow:NAME]` in DIR
                      first (repeatable; then $CMPFLOW_GRAPH_PATH, then share/cmpflow/graphs)
  --help              help for a command, e.g. cmpflow run --help
  --version           print the version
)";

const char* kRunHelp = R"(usage: cmpflow run GRAPH [options]

  --set KEY=VALUE   override a graph argument (size=2000) or a param (train.epochs=5); repeatable
  --seed N          override the graph's seed
  --threads N       worker threads (default: the machine's cores); also given to nodes
  --out DIR         the run directory (default runs/<graph name>/<UTC time>)
  --cache DIR       the output cache (default $CMPFLOW_CACHE_DIR, else runs/.cache)
  --no-cache        run every node; read and write no cache
  --rerun ID        run node ID even when its outputs are cached (repeatable)
  --explain         say why each node ran, was restored or skipped
  --trace FILE      write a Chrome/Perfetto trace (chrome://tracing, ui.perfetto.dev)
  --quiet           no progress output

Over many processes (docs/distributed.md; also read from RANK/WORLD_SIZE, SLURM_PROCID/
SLURM_NTASKS, OMPI_COMM_WORLD_RANK/OMPI_COMM_WORLD_SIZE, MASTER_ADDR, MASTER_PORT, LOCAL_RANK):
  --rank R --world-size N   this process's rank of N (the flags win over the environment)
  --master-addr HOST --master-port P   where rank 0 hosts the rendezvous (port default 29500)
  --local-rank R            the rank on this machine
  --dist-interface IF       the network interface Gloo binds to (else GLOO_SOCKET_IFNAME, else
                            the one that routes to MASTER_ADDR)
  --dist-connect-timeout S  reaching the rendezvous and every rank joining (default 30)
  --dist-heartbeat-timeout S  a rank silent this long is lost and the run stops (default 10)
)";

const char* kCheckHelp = R"(usage: cmpflow check GRAPH [--set KEY=VALUE]... [--print]

Loads the plugins' contracts and validates the whole graph (after extends, include, remove and
--set) without opening or running any node. Exit 0 when valid, 2 with every problem listed
otherwise. --print writes the resolved graph (every node, every param: the graph.yaml a run
would write) and its hash, e.g. to see what an overlay changes: diff two graphs' --print.
)";

const char* kInspectHelp = R"(usage: cmpflow inspect [TYPE]

Without TYPE: the loaded plugins (each with the file it was loaded from), node types, value
types, and the plugin and graph search paths and the data directory. With TYPE: that node type's
contract — its plugin and file, doc, input and output ports (value or stream, type), params (kind,
default, range).
)";

const char* kCacheHelp = R"(usage: cmpflow cache ls | du | prune [options]

  ls              one line per entry, least recently used first: key, node id, node type, size,
                  when it was written, when a run last restored it
  du              total size and entry count, and per node type
  prune           remove entries, least recently used first; entries a running cmpflow is
                  restoring are left alone (say what to remove with one or both of):
    --older-than D  entries not used for D: 30m, 12h, 7d, 2w, or sums such as 1d12h
    --max-size S    then least recently used entries until the total fits in S: 500M, 2G
                    (K, M, G, T are powers of 1024; --max-size 0 removes every entry not kept)
    --keep-run DIR  never remove an entry run directory DIR restored or produced (repeatable)
    --dry-run       print what would be removed, remove nothing

  --cache DIR     the output cache (default $CMPFLOW_CACHE_DIR, else runs/.cache)

The last use is recorded by the cache itself on every restore (the entry's last_use file), not
taken from the file system's access times.
)";

const char* kNewHelp = R"(usage: cmpflow new plugin NAME [DIR]

Writes a plugin project into DIR (default ./NAME, which must not exist) that builds against this
installed cmpflow: CMakeLists.txt (find_package(cmpflow), cmpflow_add_plugin), src/NAME.cpp (the
node NAME.Scale with its contract), tests/NAME_test.cpp (GoogleTest with cmpflow/testing.hpp),
graphs/NAME.yaml (the node between stock nodes) and a README. NAME holds ASCII letters, digits
and '_', starting with a letter (it is the plugin's C++ namespace and library name).

  cmpflow new plugin mytool && cd mytool
  cmake -S . -B build -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build && ctest --test-dir build
)";

const char* kDotHelp = "usage: cmpflow dot GRAPH [--set KEY=VALUE]...\n\nPrints Graphviz.\n";
const char* kExportHelp = R"(usage: cmpflow export model SOURCE --out DIR [--cache DIR]
       cmpflow export dataset FILE --format npz --out DIR

  model    SOURCE: a model.pt, a run directory's node (RUN_DIR/NODE: its folder, or its cache
           entry when the run restored it) or a cache entry; writes DIR/model.pt (torch.load:
           a dict of named tensors) and DIR/model.json (the network's shape and config)
  dataset  FILE: a dataset .h5; writes DIR/<split>.npz per split and DIR/dataset.json
  --cache DIR   where RUN_DIR/NODE's cache entry is (default $CMPFLOW_CACHE_DIR, runs/.cache,
                and RUN_DIR/../../.cache)

KIND is exported by the plugin node type named <plugin>.Export<Kind> (learning.ExportModel,
common.ExportDataset); DIR is replaced only when the export succeeds. docs/python.md.
)";

const char* kSchemaHelp =
    "usage: cmpflow [--plugin-path DIR]... schema [--out FILE]\n\nPrints (or writes) the JSON Schema "
    "(draft-07, for the YAML language server of editors) of graph files, with every node type of the\n"
    "plugins loaded (those in --plugin-path DIRs and $CMPFLOW_PLUGIN_PATH too).\n";


}  // namespace

const char* usage_text() { return kUsageText; }

const char* help_of(const std::string& command) {
  return command == "run"       ? kRunHelp
         : command == "check"   ? kCheckHelp
         : command == "inspect" ? kInspectHelp
         : command == "dot"     ? kDotHelp
         : command == "cache"   ? kCacheHelp
         : command == "new"     ? kNewHelp
         : command == "export"  ? kExportHelp
         : command == "schema"  ? kSchemaHelp
                                : "";
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "cmpflow: " << msg << "\n(see cmpflow --help)\n";
  std::exit(kUsage);
}

long long parse_number(const std::string& flag, const std::string& v, long long min,
                       long long max) {
  try {
    std::size_t used = 0;
    const long long x = std::stoll(v, &used);
    if (used != v.size() || x < min || x > max) throw std::invalid_argument(v);
    return x;
  } catch (const std::exception&) {
    usage_error(flag + " expects an integer in [" + std::to_string(min) + ", " +
                std::to_string(max) + "], got '" + v + "'");
  }
}

// The options each command takes; any other is refused (it would mean nothing there).
const std::vector<std::pair<std::string, std::vector<std::string>>> kCommandOptions = {
    {"run", {"--set", "--seed", "--threads", "--out", "--cache", "--no-cache", "--rerun",
             "--explain", "--trace", "--quiet", "--rank", "--world-size", "--master-addr",
             "--master-port", "--local-rank", "--dist-interface", "--dist-connect-timeout",
             "--dist-heartbeat-timeout"}},
    {"check", {"--set", "--seed", "--print"}},
    {"dot", {"--set", "--seed"}},
    {"inspect", {}},
    {"schema", {"--out"}},
    {"new", {}},
    {"cache", {"--cache", "--older-than", "--max-size", "--keep-run", "--dry-run"}},
    {"export", {"--out", "--format", "--cache"}},
};

// The options of `cmpflow cache prune` (`value` is empty for --dry-run).
void parse_cache_option(Args& a, const std::string& s, const std::string& v) {
  if (s == "--older-than") {
    a.older_than = cmpflow::parse_duration(v);
    if (!a.older_than) {
      usage_error("--older-than expects a duration such as 30m, 12h, 7d or 1d12h, got '" + v + "'");
    }
  } else if (s == "--max-size") {
    a.max_size = cmpflow::parse_size(v);
    if (!a.max_size) {
      usage_error("--max-size expects a size such as 500M, 2G or 123456 (bytes), got '" + v + "'");
    }
  } else if (s == "--keep-run") {
    a.keep_runs.emplace_back(v);
  } else {
    a.dry_run = true;
  }
}

// Each option used must mean something to its command.
void check_options_of_command(const Args& a) {
  for (const auto& [command, allowed] : kCommandOptions) {
    if (command != a.command) continue;
    for (const auto& o : a.given) {
      if (std::find(allowed.begin(), allowed.end(), o) == allowed.end()) {
        usage_error("option " + o + " means nothing to `cmpflow " + command + "`");
      }
    }
  }
}

const std::vector<std::string> kAllOptions = {
    "--help", "--version", "--plugin-path", "--graph-path", "--set", "--seed", "--threads",
    "--out", "--cache", "--trace", "--rerun", "--no-cache", "--explain", "--quiet", "--print",
    "--older-than", "--max-size", "--keep-run", "--dry-run", "--format", "--rank", "--world-size",
    "--master-addr", "--master-port", "--local-rank", "--dist-interface",
    "--dist-connect-timeout", "--dist-heartbeat-timeout"};

// --rank, --world-size, ...: the options of a run over many ranks (cmpflow/c10d/dist_settings.hpp).
bool is_dist_flag(const std::string& s) {
  const auto& names = cmpflow::c10d::dist_flag_names();
  return s.rfind("--", 0) == 0 && std::find(names.begin(), names.end(), s.substr(2)) != names.end();
}

// `--opt value` and `--opt=value` both work; every option is checked against its command.
Args parse(int argc, char** argv) {
  Args a;
  std::vector<std::string>& given = a.given;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    std::optional<std::string> inline_value;
    if (s.rfind("--", 0) == 0 && s.find('=') != std::string::npos) {
      inline_value = s.substr(s.find('=') + 1);
      s = s.substr(0, s.find('='));
    }
    auto value = [&](const std::string& flag) -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= argc) usage_error(flag + " needs a value");
      return argv[++i];
    };
    if (s.size() > 1 && s[0] == '-' && s != "--help" && s != "-h" && s != "--version" &&
        s != "--plugin-path" && s != "--graph-path") {
      given.push_back(s == "-q" ? "--quiet" : s);
    }
    if (s == "--help" || s == "-h") {
      a.help = true;
    } else if (s == "--version") {
      std::cout << "cmpflow " << CMPFLOW_VERSION << "\n";
      std::exit(kOk);
    } else if (s == "--plugin-path") {
      a.plugin_paths.emplace_back(value(s));
    } else if (s == "--graph-path") {
      a.graph_paths.emplace_back(value(s));
    } else if (s == "--set") {
      try {
        a.sets.push_back(cmpflow::parse_override(value(s)));
      } catch (const cmpflow::Error& e) {
        usage_error(e.what());
      }
    } else if (s == "--seed") {
      a.seed = static_cast<std::uint64_t>(
          parse_number(s, value(s), 0, std::numeric_limits<long long>::max()));
    } else if (s == "--threads") {
      a.threads = static_cast<int>(parse_number(s, value(s), 1, kMaxThreads));
    } else if (s == "--out") {
      a.out = value(s);
      a.schema_out = a.out;
    } else if (s == "--cache") {
      a.cache = value(s);
    } else if (s == "--format") {
      a.format = value(s);
    } else if (s == "--trace") {
      a.trace = value(s);
    } else if (s == "--rerun") {
      a.rerun.push_back(value(s));
    } else if (s == "--no-cache") {
      a.no_cache = true;
    } else if (s == "--explain") {
      a.explain = true;
    } else if (s == "--quiet" || s == "-q") {
      a.quiet = true;
    } else if (s == "--print") {
      a.print = true;
    } else if (is_dist_flag(s)) {
      a.dist[s.substr(2)] = value(s);
    } else if (s == "--older-than" || s == "--max-size" || s == "--keep-run" || s == "--dry-run") {
      parse_cache_option(a, s, s == "--dry-run" ? std::string() : value(s));
    } else if (!s.empty() && s[0] == '-') {
      usage_error("unknown option '" + s + "'" + cmpflow::did_you_mean(s, kAllOptions));
    } else if (a.command.empty()) {
      a.command = s;
    } else {
      a.positional.push_back(s);
    }
    if (inline_value && (s == "--no-cache" || s == "--explain" || s == "--quiet" ||
                         s == "--print" || s == "--help" || s == "--dry-run")) {
      usage_error(s + " takes no value");
    }
  }
  check_options_of_command(a);
  return a;
}


fs::path binary_plugin_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path dir = exe.parent_path().parent_path() / "lib" / "cmpflow";
  return fs::is_directory(dir, ec) ? dir : fs::path();
}

// --graph-path DIRs must be directories (a typo would otherwise only show as a graph not found).
cmpflow::GraphSearch graph_search(const Args& a) {
  cmpflow::GraphSearch search;
  search.explicit_dirs = a.graph_paths;
  std::error_code ec;
  for (const auto& d : a.graph_paths) {
    if (!fs::is_directory(d, ec)) usage_error("--graph-path " + d.string() + " is not a directory");
  }
  return search;
}

// --cache, else $CMPFLOW_CACHE_DIR, else runs/.cache.
fs::path cache_dir(const Args& a) {
  if (!a.cache.empty()) return a.cache;
  const char* env = std::getenv("CMPFLOW_CACHE_DIR");
  return env && *env ? fs::path(env) : fs::path("runs") / ".cache";
}

int with_graph(const Args& a, cmpflow::Registry& registry, cmpflow::ResolvedGraph& out) {
  if (a.positional.size() != 1) usage_error(a.command + " takes one graph file");
  try {
    cmpflow::GraphSpec spec = cmpflow::load_graph_file(a.positional[0], graph_search(a));
    cmpflow::apply_overrides(spec, a.sets);
    if (a.seed) spec.seed = *a.seed;
    out = cmpflow::resolve(spec, registry);
    (void)cmpflow::cache_keys(out);  // reads what nodes fingerprint: a missing data file fails here
    return kOk;
  } catch (const cmpflow::GraphError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
    std::cerr << e.diagnostics().size() << " problem" << (e.diagnostics().size() == 1 ? "" : "s")
              << " in " << a.positional[0] << "\n";
    return kUsage;
  } catch (const cmpflow::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kUsage;
  }
}


}  // namespace cmpflow::cli
