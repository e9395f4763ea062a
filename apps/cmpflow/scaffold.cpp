#include "scaffold.hpp"

#include <unistd.h>

#include <cctype>
#include <fstream>
#include <set>
#include <system_error>
#include <utility>

#include "cmpflow/error.hpp"
#include "cmpflow/names.hpp"

namespace cmpflow::scaffold {
namespace fs = std::filesystem;
namespace {

// The project's files: path (relative to DIR) and text, @NAME@ standing for the plugin's name.
const std::vector<std::pair<std::string, std::string>> kFiles = {
    {"CMakeLists.txt", R"tpl(# The @NAME@ cmpflow plugin, built against an installed cmpflow:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/cmpflow && cmake --build build
#   ctest --test-dir build
cmake_minimum_required(VERSION 3.22)
project(cmpflow_@NAME@ VERSION 0.1.0 LANGUAGES CXX)

find_package(cmpflow 0.2 REQUIRED)  # cmpflow::framework, cmpflow_add_plugin, cmpflow_EXECUTABLE

# build/lib/cmpflow/libcmpflow_@NAME@.so: give `cmpflow --plugin-path build/lib/cmpflow`.
cmpflow_add_plugin(@NAME@ SOURCES src/@NAME@.cpp)

enable_testing()
find_package(GTest REQUIRED)
add_executable(@NAME@_test tests/@NAME@_test.cpp)
target_link_libraries(@NAME@_test PRIVATE cmpflow::framework GTest::gtest_main)
add_dependencies(@NAME@_test cmpflow_@NAME@)
target_compile_definitions(@NAME@_test PRIVATE PLUGIN_FILE="$<TARGET_FILE:cmpflow_@NAME@>")
add_test(NAME @NAME@_test COMMAND @NAME@_test)

# The graph, run by the installed cmpflow with this plugin.
add_test(NAME @NAME@_graph
  COMMAND ${cmpflow_EXECUTABLE} run ${CMAKE_CURRENT_SOURCE_DIR}/graphs/@NAME@.yaml
          --plugin-path $<TARGET_FILE_DIR:cmpflow_@NAME@> --threads 2 --quiet
          --out ${CMAKE_CURRENT_BINARY_DIR}/run --cache ${CMAKE_CURRENT_BINARY_DIR}/cache)
)tpl"},
    {"src/@NAME@.cpp",
     R"tpl(// The @NAME@ plugin: one node, @NAME@.Scale, that multiplies a stream of numbers by a factor.
#include <cmpflow/plugin.hpp>

namespace @NAME@ {

struct Options {  // the node's settings: each default is written once, here
  double factor = 2.0;
};

class Scale : public cmpflow::Node {
 public:
  // The contract: what the node takes and gives, readable without the body.
  static cmpflow::Contract contract() {
    return cmpflow::Contract("@NAME@.Scale", "Multiplies each number of a stream by a factor")
        .input("x", "Float", cmpflow::Port::kStream, "numbers, one per tick")
        .output("y", "Float", cmpflow::Port::kStream, "factor * x")
        .param("factor", &Options::factor, -1e6, 1e6, "what each number is multiplied by");
  }

  void open(cmpflow::Context& ctx) override { factor_ = ctx.options<Options>().factor; }

  void process(cmpflow::Context& ctx) override {  // once per tick
    ctx.out<double>("y", factor_ * ctx.in<double>("x"));
  }

 private:
  double factor_ = 0.0;
};

}  // namespace @NAME@

CMPFLOW_PLUGIN("@NAME@", "0.1.0", registrar) { registrar.add_node<@NAME@::Scale>(); }
)tpl"},
    {"tests/@NAME@_test.cpp",
     R"tpl(// @NAME@.Scale through cmpflow's node testing helper (cmpflow/testing.hpp): params checked as a
// graph's are, packets in, packets out.
#include <gtest/gtest.h>

#include <cmpflow/registry.hpp>
#include <cmpflow/testing.hpp>

namespace {

const cmpflow::Registry& registry() {
  static cmpflow::Registry r;
  static const bool loaded = (cmpflow::load_plugin_file(r, PLUGIN_FILE), true);
  (void)loaded;
  return r;
}

TEST(Scale, MultipliesEachPacket) {
  auto out = cmpflow::testkit::NodeRun(registry(), "@NAME@.Scale")
                 .param("factor", 3.0)
                 .packets_of<double>("x", {1.0, -2.0, 0.5})
                 .run();
  ASSERT_EQ(out.ticks(), 3);
  EXPECT_EQ(out.packet<double>("y", 0), 3.0);
  EXPECT_EQ(out.packet<double>("y", 1), -6.0);
  EXPECT_EQ(out.packet<double>("y", 2), 1.5);
}

TEST(Scale, ParamsAreCheckedAgainstTheContract) {
  EXPECT_THROW(cmpflow::testkit::NodeRun(registry(), "@NAME@.Scale").param("factor", 1e9),
               cmpflow::Error);
  EXPECT_THROW(cmpflow::testkit::NodeRun(registry(), "@NAME@.Scale").param("fator", 1.0),
               cmpflow::Error);
}

}  // namespace
)tpl"},
    {"graphs/@NAME@.yaml",
     R"tpl(# Stock nodes around @NAME@.Scale: a range of numbers, scaled, summarised in a report
# (RUN_DIR/report/report.md).
#   cmpflow run graphs/@NAME@.yaml --plugin-path build/lib/cmpflow
cmpflow: 1
name: @NAME@
seed: 1
args: {count: 100, factor: 2.0}
nodes:
  range:
    type: examples.Range
    params: {count: "${count}", start: 0.0, step: 1.0, noise: 0.0}
  scale:
    type: @NAME@.Scale
    inputs: {x: range.x}
    params: {factor: "${factor}"}
  summary:
    type: examples.Summary
    inputs: {x: scale.y}
  report:
    type: examples.Report
    inputs: {mean: summary.mean, std: summary.std, count: summary.count}
    params: {title: "@NAME@: numbers scaled by ${factor}"}
outputs:
  mean: summary.mean
  report: report.path
)tpl"},
    {"README.md", R"tpl(# @NAME@ — a cmpflow plugin

Made by `cmpflow new plugin @NAME@`. One node, `@NAME@.Scale` (`src/@NAME@.cpp`): its contract
(ports, params with their ranges and docs) at the top of the class, then `process`.

    cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/cmpflow   # the prefix cmpflow is installed in
    cmake --build build
    ctest --test-dir build                                     # the node's test and the graph
    cmpflow inspect @NAME@.Scale --plugin-path build/lib/cmpflow
    cmpflow run graphs/@NAME@.yaml --plugin-path build/lib/cmpflow

Instead of `--plugin-path`, `export CMPFLOW_PLUGIN_PATH=$PWD/build/lib/cmpflow`. cmpflow's SDK
page (`docs/sdk.md`) says what a plugin may rely on; `tests/@NAME@_test.cpp` shows the node
testing helper (`cmpflow/testing.hpp`).
)tpl"},
};

std::string with_name(std::string text, const std::string& name) {
  const std::string key = "@NAME@";
  for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + name.size())) {
    text.replace(at, key.size(), name);
  }
  return text;
}

}  // namespace

std::string plugin_name_problem(const std::string& name) {
  if (std::string p = plain_name_problem(name, /*allow_dash=*/false); !p.empty()) {
    return p + " (the name is also the plugin's C++ namespace and library name)";
  }
  if (std::isalpha(static_cast<unsigned char>(name[0])) == 0) {
    return "starts with '" + name.substr(0, 1) + "'; a plugin name starts with an ASCII letter";
  }
  // The name becomes a C++ namespace: a keyword (or an alternative token) would not compile.
  static const std::set<std::string> keywords = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break",
      "case", "catch", "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept",
      "const", "consteval", "constexpr", "constinit", "const_cast", "continue", "co_await",
      "co_return", "co_yield", "decltype", "default", "delete", "do", "double", "dynamic_cast",
      "else", "enum", "explicit", "export", "extern", "false", "float", "for", "friend", "goto",
      "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
      "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register",
      "reinterpret_cast", "requires", "return", "short", "signed", "sizeof", "static",
      "static_assert", "static_cast", "struct", "switch", "template", "this", "thread_local",
      "throw", "true", "try", "typedef", "typeid", "typename", "union", "unsigned", "using",
      "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq", "std", "cmpflow"};
  if (keywords.count(name) != 0) {
    return "is a C++ keyword or a namespace cmpflow uses (the name is also the plugin's C++ "
           "namespace); choose another";
  }
  return "";
}

std::vector<std::string> new_plugin(const std::string& name, const fs::path& dir) {
  if (const std::string p = plugin_name_problem(name); !p.empty()) {
    throw Error("plugin name '" + name + "' " + p);
  }
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir, ec))) {
    throw Error(dir.string() + " already exists; give a new directory: cmpflow new plugin " + name +
                " DIR");
  }
  const fs::path parent = fs::absolute(dir).parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw Error("cannot write " + dir.string() + ": directory " + parent.string() +
                " does not exist");
  }
  const fs::path tmp =
      parent / ("." + dir.filename().string() + ".new-" + std::to_string(getpid()));
  std::vector<std::string> written;
  try {
    for (const auto& [path, text] : kFiles) {
      const std::string rel = with_name(path, name);
      const fs::path file = tmp / rel;
      fs::create_directories(file.parent_path());
      std::ofstream out(file, std::ios::binary);
      out << with_name(text, name);
      out.close();
      if (!out) throw Error("cannot write " + file.string());
      written.push_back(rel);
    }
    fs::rename(tmp, dir);
  } catch (const std::exception& e) {
    fs::remove_all(tmp, ec);
    throw Error("cannot write " + dir.string() + ": " + e.what());
  }
  return written;
}

}  // namespace cmpflow::scaffold
