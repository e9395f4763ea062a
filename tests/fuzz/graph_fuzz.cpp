// Fuzzes what `cmpflow check` does: graph YAML text (with `extends`/`include` of the graphs in a
// copy of graphs/, and `--set` overrides) loaded, overridden, resolved against a registry of the
// framework test plugin's and the core tree's plugins' node types, then printed as `check --print`
// does. Input: the graph text, optionally followed by a part of `--set` lines (KEY=VALUE).
#include <cmpflow/graph.hpp>
#include <cmpflow/session.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "fuzz_support.hpp"

namespace fs = std::filesystem;

namespace {

cmpflow::Session* session = nullptr;
fs::path base_dir;

// Graphs of the test plugin's node types, every feature of the format once.
const char* const kSeeds[] = {
    "cmpflow: 1\nname: add\nnodes:\n  a: {type: test.Const, params: {value: 2}}\n"
    "  b: {type: test.Const, params: {value: 3, scale: 0.5, flag: true, mode: slow, list: [1, 2]}}\n"
    "  s: {type: test.Add, inputs: {a: a.out, b: b.out}}\noutputs: {sum: s.sum}\n",
    "cmpflow: 1\nname: stream\ndoc: a stream summed\nseed: 7\nargs: {n: 5}\nnodes:\n"
    "  src: {type: test.Source, params: {count: \"${n}\"}}\n"
    "  map: {type: test.Map, inputs: {x: src.out}, params: {offset: 1}}\n"
    "  sum: {type: test.Sum, inputs: {x: map.y}}\noutputs: {sum: sum.sum, order: sum.order}\n",
    "cmpflow: 1\nextends: base.yaml\nname: child\nnodes:\n  b: {params: {value: 9}}\n"
    "  c: {type: test.Text}\nremove: [x]\n",
    "cmpflow: 1\nname: examples\nnodes:\n  r: {type: examples.Range, params: {count: 4}}\n"
    "  p: {type: examples.Power, inputs: {x: r.x}, params: {exponent: 2}}\n"
    "  s: {type: examples.Summary, inputs: {x: p.y}}\noutputs: {m: s.mean}\n",
    "cmpflow: 1\nname: sets\nargs: {v: 1}\nnodes:\n  a: {type: test.Const, params: {value: \"${v}\"}}\n"
    "outputs: {a: a.out}\n" "\n#--cmpflow-fuzz-part--\nv=4\na.value=7\na.mode=slow\n",
};

const char* const kBase =
    "cmpflow: 1\nname: base\nnodes:\n  a: {type: test.Const, params: {value: 1}}\n"
    "  b: {type: test.Const}\n  x: {type: test.Text}\n"
    "  s: {type: test.Add, inputs: {a: a.out, b: b.out}}\noutputs: {sum: s.sum}\n";

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // graphs/ copied, so that the seeds' `extends: ../deploy.yaml` and `include: [datasets/...]`
  // resolve from graphs/ablation, where base.yaml is too.
  const fs::path graphs = cmpflow::fuzz::scratch() / "graphs";
  fs::copy(CMPFLOW_FUZZ_SOURCE_DIR "/graphs", graphs, fs::copy_options::recursive);
  base_dir = graphs / "ablation";
  fs::create_directory_symlink("../datasets", base_dir / "datasets");
  cmpflow::fuzz::write_file(base_dir / "base.yaml", kBase);
  session = new cmpflow::Session({CMPFLOW_FUZZ_TEST_PLUGIN_DIR, CMPFLOW_FUZZ_PLUGIN_DIR}, false);
  int i = 0;
  for (const char* s : kSeeds) cmpflow::fuzz::emit_seed("graph-" + std::to_string(i++), s);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto parts = cmpflow::fuzz::split_parts(input);
  cmpflow::fuzz::expect_only_errors([&] {
    std::vector<cmpflow::Override> sets;
    if (parts.size() > 1) {
      std::istringstream lines{std::string(parts[1])};
      for (std::string line; std::getline(lines, line);) {
        if (!line.empty()) sets.push_back(cmpflow::parse_override(line));
      }
    }
    const cmpflow::ResolvedGraph g =
        session->check_text(std::string(parts[0]), sets, "fuzz.yaml", base_dir);
    const std::string yaml = g.to_yaml();
    if (g.hash().size() != 64 || yaml.empty()) std::abort();
  });
  return 0;
}
