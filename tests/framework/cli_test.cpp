// The command line: exit codes (0 ok, 1 run failed, 2 usage or invalid graph) and messages.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;

TEST(Cli, VersionAndUsage) {
  EXPECT_EQ(cli("--version").code, 0);
  const auto none = cli("");
  EXPECT_EQ(none.code, 2);
  EXPECT_THAT(none.text, HasSubstr("usage: cmpflow <command>"));
  const auto bad = cli("rnu");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.text, HasSubstr("unknown command 'rnu' (did you mean 'run'?)"));
  EXPECT_THAT(cli("run --help").text, HasSubstr("--rerun ID"));
  EXPECT_EQ(cli("run --threads zero g.yaml").code, 2);
}

TEST(Cli, CheckRunAndExitCodes) {
  TempDir dir;
  const auto ok = dir.write("ok.yaml", R"(cmpflow: 1
name: ok
nodes:
  src: {type: test.Source, params: {count: 4}}
  sum: {type: test.Sum, inputs: {x: src.out}}
)");
  const auto invalid = dir.write("invalid.yaml", "cmpflow: 1\nname: bad\nnodes:\n  c: {type: test.Cosnt}\n");
  const auto failing = dir.write("fail.yaml", "cmpflow: 1\nname: f\nnodes:\n  f: {type: test.Fail}\n");
  EXPECT_EQ(cli("check " + ok.string()).code, 0);
  const auto inv = cli("check " + invalid.string());
  EXPECT_EQ(inv.code, 2);
  EXPECT_THAT(inv.text, HasSubstr("invalid.yaml:4:13: error: node 'c': unknown node type 'test.Cosnt' (did you mean 'test.Const'?)"));
  const std::string common = " --out " + (dir.path() / "run").string() + " --cache " + (dir.path() / "cache").string();
  const auto run = cli("run " + ok.string() + common + " --explain");
  EXPECT_EQ(run.code, 0) << run.text;
  EXPECT_THAT(run.text, HasSubstr("not in the cache"));
  const auto again = cli("run " + ok.string() + " --out " + (dir.path() / "run2").string() + " --cache " + (dir.path() / "cache").string() + " --explain");
  EXPECT_THAT(again.text, HasSubstr("skipped"));
  EXPECT_THAT(again.text, HasSubstr("cached, and nothing that runs needs its outputs"));
  const auto f = cli("run " + failing.string() + " --out " + (dir.path() / "run3").string());
  EXPECT_EQ(f.code, 1);
  EXPECT_THAT(f.text, HasSubstr("node 'f' (test.Fail, "));
  EXPECT_THAT(f.text, HasSubstr("fail.yaml:4:3) failed: boom"));
  EXPECT_EQ(cli("run " + ok.string() + " --set nope=1").code, 2);
}

TEST(Cli, GraphPathFindsStockNamesAndIsChecked) {
  TempDir dir;
  dir.write("mine/base.yaml",
            "cmpflow: 1\nname: base\nnodes:\n  c: {type: test.Const, params: {value: 1}}\n");
  const auto g = dir.write("user/g.yaml", "cmpflow: 1\nextends: cmpflow:base.yaml\nname: g\n");
  const std::string mine = (dir.path() / "mine").string();
  const auto ok = cli("check " + g.string() + " --graph-path " + mine);
  EXPECT_EQ(ok.code, 0) << ok.text;
  EXPECT_THAT(ok.text, HasSubstr("g.yaml: ok (1 nodes)"));
  const auto missing = cli("check " + g.string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.text, HasSubstr("g.yaml:2:10: error: extends: graph 'cmpflow:base.yaml' not "
                                      "found in the graph search path: looked for "));
  EXPECT_THAT(missing.text, HasSubstr("base.yaml (stock graphs)"));
  const auto typo = cli("check " + g.string() + " --graph-path " + mine + "-typo");
  EXPECT_EQ(typo.code, 2);
  EXPECT_THAT(typo.text, HasSubstr("--graph-path " + mine + "-typo is not a directory"));
  const auto paths = cli("inspect --graph-path " + mine);
  EXPECT_THAT(paths.text, HasSubstr("Graph search path (cmpflow:NAME):\n  " + mine +
                                    "  (--graph-path)\n"));
  EXPECT_THAT(paths.text, HasSubstr("(stock graphs)"));
  EXPECT_THAT(paths.text, HasSubstr("Plugin search path:\n  " CMPFLOW_TEST_PLUGIN_ROOT "/good\n"));
}

TEST(Cli, InspectDotSchema) {
  const auto i = cli("inspect test.Const");
  EXPECT_EQ(i.code, 0);
  EXPECT_THAT(i.text, HasSubstr("value  (int, default 0, range [-1000000, 1000000])  what to emit"));
  EXPECT_THAT(i.text, HasSubstr("  file: " CMPFLOW_TEST_PLUGIN_ROOT "/good/libcmpflow_test.so\n"));
  EXPECT_THAT(i.text, HasSubstr("  compiler: " CMPFLOW_COMPILER_ID "\n"));
  EXPECT_THAT(cli("inspect test.Cnst").text, HasSubstr("did you mean 'test.Const'"));
  EXPECT_THAT(cli("inspect").text, HasSubstr("test.Map"));
  TempDir dir;
  const auto g = dir.write("g.yaml", "cmpflow: 1\nname: g\nnodes:\n  s: {type: test.Source}\n  m: {type: test.Map, inputs: {x: s.out}}\n");
  const auto dot = cli("dot " + g.string());
  EXPECT_THAT(dot.text, HasSubstr("digraph \"g\""));
  EXPECT_THAT(dot.text, HasSubstr("\"s\" -> \"m\""));
  const auto schema = cli("schema");
  EXPECT_THAT(schema.text, HasSubstr("\"const\": \"test.Const\""));
}

TEST(Cli, NewPluginWritesAProjectAndRefusesBadNamesAndExistingDirs) {
  TempDir dir;
  const auto project = dir.path() / "proj";
  const auto ok = cli("new plugin my_tool " + project.string());
  ASSERT_EQ(ok.code, 0) << ok.text;
  EXPECT_THAT(ok.text, HasSubstr("wrote the plugin project my_tool in " + project.string()));
  for (const char* f : {"CMakeLists.txt", "src/my_tool.cpp", "tests/my_tool_test.cpp",
                        "graphs/my_tool.yaml", "README.md"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(project / f)) << f;
  }
  std::ifstream source(project / "src/my_tool.cpp");
  const std::string text((std::istreambuf_iterator<char>(source)), {});
  EXPECT_THAT(text, HasSubstr("cmpflow::Contract(\"my_tool.Scale\""));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("@NAME@")));

  const auto again = cli("new plugin other " + project.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_THAT(again.text, HasSubstr(project.string() + " already exists; give a new directory"));
  const auto dash = cli("new plugin my-tool " + (dir.path() / "dash").string());
  EXPECT_EQ(dash.code, 2);
  EXPECT_THAT(dash.text, HasSubstr("plugin name 'my-tool' contains '-' (U+002D); use ASCII letters, digits and '_'"));
  const auto digit = cli("new plugin 9lives " + (dir.path() / "digit").string());
  EXPECT_EQ(digit.code, 2);
  EXPECT_THAT(digit.text, HasSubstr("plugin name '9lives' starts with '9'"));
  const auto keyword = cli("new plugin int " + (dir.path() / "keyword").string());
  EXPECT_EQ(keyword.code, 2);
  EXPECT_THAT(keyword.text, HasSubstr("plugin name 'int' is a C++ keyword"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "keyword"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "dash"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "digit"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);  // proj only
  EXPECT_THAT(cli("new --help").text, HasSubstr("usage: cmpflow new plugin NAME [DIR]"));
}

}  // namespace
}  // namespace cmpflow::test
