// extends + merge by id + remove + --set, and the errors of each.
#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;

const char* kBase = R"(cmpflow: 1
name: base
doc: the base graph
seed: 3
args: {n: 2}
nodes:
  c: {type: test.Const, params: {value: "${n}", scale: 2.0}}
  d: {type: test.Const, params: {value: 10}}
  a: {type: test.Add, inputs: {a: c.out, b: d.out}}
outputs: {sum: a.sum}
)";

ResolvedGraph load(const TempDir& dir, const std::string& child, const std::vector<Override>& sets = {}) {
  dir.write("base.yaml", kBase);
  const auto p = dir.write("sub/child.yaml", child);
  return session().check_file(p, sets);
}

TEST(Overlays, ParamsMergeKeyByKeyAndInputsPortByPort) {
  TempDir dir;
  const auto g = load(dir, R"(cmpflow: 1
extends: ../base.yaml
name: child
nodes:
  c: {params: {value: 5}}
  e: {type: test.Const, params: {value: 100}}
  a: {inputs: {b: e.out}}
)");
  EXPECT_EQ(g.name, "child");
  EXPECT_EQ(g.doc, "the base graph");
  EXPECT_EQ(g.seed, 3u);
  const auto& c = g.nodes[g.index_of("c")];
  EXPECT_EQ(c.params.get_int("value"), 5);
  EXPECT_DOUBLE_EQ(c.params.get_float("scale"), 2.0);  // kept from the base
  const auto& a = g.nodes[g.index_of("a")];
  EXPECT_EQ(g.nodes[a.find_input("a")->producer].id, "c");  // kept
  EXPECT_EQ(g.nodes[a.find_input("b")->producer].id, "e");  // replaced
  const auto r = session().run(g);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(int_output(r, "sum"), 105);
}

TEST(Overlays, TypeReplacesAndRemoveDrops) {
  TempDir dir;
  const auto g = load(dir, R"(cmpflow: 1
extends: ../base.yaml
remove: [d]
nodes:
  a: {inputs: {b: ~}}
  c: {type: test.Const, params: {value: 8, scale: ~}}
)");
  EXPECT_THROW(g.index_of("d"), Error);
  const auto& c = g.nodes[g.index_of("c")];
  EXPECT_DOUBLE_EQ(c.params.get_float("scale"), 1.0);  // `~` resets to the default
  const auto r = session().run(g);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(int_output(r, "sum"), 8);
}

TEST(Overlays, RemovingANodeStillWiredIsAnError) {
  TempDir dir;
  try {
    load(dir, "cmpflow: 1\nextends: ../base.yaml\nremove: [d]\n");
    FAIL() << "expected an error";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("reads from node 'd', which the graph does not have"));
  }
}

TEST(Overlays, SetOverridesArgumentsAndParams) {
  TempDir dir;
  const auto g = load(dir, "cmpflow: 1\nextends: ../base.yaml\n",
                      {{"n", "7"}, {"d.value", "1"}, {"c.list", "[3, 4]"}});
  EXPECT_EQ(g.nodes[g.index_of("c")].params.get_int("value"), 7);
  EXPECT_EQ(g.nodes[g.index_of("d")].params.get_int("value"), 1);
  EXPECT_EQ(g.nodes[g.index_of("c")].params.get_floats("list"), (std::vector<double>{3, 4}));
}

TEST(Overlays, SetErrorsSuggest) {
  TempDir dir;
  try {
    load(dir, "cmpflow: 1\nextends: ../base.yaml\n", {{"m", "7"}, {"cc.value", "1"}});
    FAIL() << "expected an error";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--set m=7: the graph has no argument 'm' (did you mean 'n'?)"));
    EXPECT_THAT(e.what(), HasSubstr("--set cc.value=1: the graph has no node 'cc' (did you mean 'c'?)"));
  }
  try {
    load(dir, "cmpflow: 1\nextends: ../base.yaml\n", {{"c.valeu", "1"}});
    FAIL() << "expected an error";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("has no param 'valeu' (did you mean 'value'?)"));
  }
  EXPECT_THROW(parse_override("novalue"), Error);
}

TEST(Overlays, ExtendsMissingFile) {
  TempDir dir;
  const auto p = dir.write("g.yaml", "cmpflow: 1\nname: g\nextends: nowhere.yaml\n");
  try {
    session().check_file(p);
    FAIL() << "expected an error";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("g.yaml:3:10: error: graph file"));
    EXPECT_THAT(e.what(), HasSubstr("nowhere.yaml does not exist"));
  }
}

TEST(Overlays, ExtendsLoop) {
  TempDir dir;
  dir.write("a.yaml", "cmpflow: 1\nname: a\nextends: b.yaml\n");
  const auto b = dir.write("b.yaml", "cmpflow: 1\nname: b\nextends: a.yaml\n");
  try {
    session().check_file(b);
    FAIL() << "expected an error";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("extends loop: b.yaml -> a.yaml -> b.yaml"));
  }
}

TEST(Overlays, RemoveUnknownSuggests) {
  TempDir dir;
  try {
    load(dir, "cmpflow: 1\nextends: ../base.yaml\nremove: [dd]\n");
    FAIL() << "expected an error";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("child.yaml:3:10: error: 'remove' names node 'dd', which the graphs it extends do not have (did you mean 'd'?)"));
  }
}

TEST(Overlays, ResolvedYamlReloadsToTheSameGraph) {
  TempDir dir;
  const auto g = load(dir, "cmpflow: 1\nextends: ../base.yaml\nnodes:\n  c: {params: {value: 9}}\n");
  const auto again = session().check_text(g.to_yaml());
  EXPECT_EQ(g.to_yaml(), again.to_yaml());
  EXPECT_EQ(g.hash(), again.hash());
}

}  // namespace
}  // namespace cmpflow::test
