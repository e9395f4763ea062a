// The command line: exit codes (0 ok, 1 run failed, 2 usage or invalid graph) and messages.
#include <sys/wait.h>

#include <array>
#include <cstdio>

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

TEST(Cli, InspectDotSchema) {
  const auto i = cli("inspect test.Const");
  EXPECT_EQ(i.code, 0);
  EXPECT_THAT(i.text, HasSubstr("value  (int, default 0, range [-1000000, 1000000])  what to emit"));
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

}  // namespace
}  // namespace cmpflow::test
