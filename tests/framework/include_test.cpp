// `include:` of fragments (nodes and the args they read), resolved like `extends`, merged once.
#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;

std::string errors_of(const std::filesystem::path& file) {
  try {
    session().check_file(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Two fragments that both include the same settings, and a graph that includes both.
void write_fragments(const TempDir& dir) {
  dir.write("parts/settings.yaml", "cmpflow: 1\nargs: {n: 2, m: 7}\n");
  dir.write("parts/c.yaml",
            "cmpflow: 1\ninclude: [settings.yaml]\nnodes:\n  c: {type: test.Const, params: {value: "
            "\"${n}\"}}\n");
  dir.write("parts/d.yaml",
            "cmpflow: 1\ninclude: [settings.yaml]\nnodes:\n  d: {type: test.Const, params: {value: "
            "\"${m}\"}}\n");
}

TEST(Include, FragmentsBringTheirNodesAndArgsOnce) {
  TempDir dir;
  write_fragments(dir);
  const auto p = dir.write("g.yaml", R"(cmpflow: 1
name: g
include: [parts/c.yaml, parts/d.yaml]
args: {m: 30}
nodes:
  a: {type: test.Add, inputs: {a: c.out, b: d.out}}
outputs: {sum: a.sum}
)");
  const auto g = session().check_file(p);
  ASSERT_EQ(g.nodes.size(), 3u);
  EXPECT_EQ(g.args, (std::vector<std::pair<std::string, std::string>>{{"n", "2"}, {"m", "30"}}));
  const auto r = session().run(g);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(int_output(r, "sum"), 32);  // the graph's own m wins over the fragment's default
  EXPECT_EQ(g.files.front(), p);        // the graph first, then the fragments it read
  EXPECT_EQ(g.files.size(), 4u);
}

TEST(Include, TheGraphMergesIntoAFragmentsNodesById) {
  TempDir dir;
  write_fragments(dir);
  const auto p = dir.write("g.yaml", R"(cmpflow: 1
name: g
include: [parts/c.yaml]
nodes:
  c: {params: {value: 5}}
outputs: {out: c.out}
)");
  const auto r = session().run(session().check_file(p));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(int_output(r, "out"), 5);
}

TEST(Include, AMissingFragmentSaysWhereItWasNamed) {
  TempDir dir;
  const auto p = dir.write("g.yaml", "cmpflow: 1\nname: g\ninclude: [nowhere.yaml]\nnodes: {}\n");
  const std::string e = errors_of(p);
  EXPECT_THAT(e, HasSubstr("g.yaml:3:11: error: graph file"));
  EXPECT_THAT(e, HasSubstr("nowhere.yaml does not exist"));
}

TEST(Include, AFragmentMayNotNameOrSeedAGraph) {
  TempDir dir;
  dir.write("f.yaml", "cmpflow: 1\nname: f\nseed: 3\nnodes:\n  c: {type: test.Const}\n");
  const auto p = dir.write("g.yaml", "cmpflow: 1\nname: g\ninclude: [f.yaml]\n");
  const std::string e = errors_of(p);
  EXPECT_THAT(e, HasSubstr("f.yaml:2:1: error: unknown key 'name' in the fragment"));
  EXPECT_THAT(e, HasSubstr("allowed: cmpflow, doc, args, nodes, outputs, include"));
}

TEST(Include, FragmentsThatIncludeEachOtherAreEachMergedOnce) {
  TempDir dir;
  dir.write("a.yaml", "cmpflow: 1\ninclude: [b.yaml]\nnodes:\n  c: {type: test.Const}\n");
  dir.write("b.yaml", "cmpflow: 1\ninclude: [a.yaml]\nnodes:\n  d: {type: test.Const}\n");
  const auto p = dir.write("g.yaml", "cmpflow: 1\nname: g\ninclude: [a.yaml, b.yaml]\n");
  EXPECT_EQ(session().check_file(p).nodes.size(), 2u);
}

TEST(Include, AFragmentThatIncludesTheGraphIsALoop) {
  TempDir dir;
  dir.write("a.yaml", "cmpflow: 1\ninclude: [g.yaml]\n");
  const auto p = dir.write("g.yaml", "cmpflow: 1\nname: g\ninclude: [a.yaml]\n");
  EXPECT_THAT(errors_of(p), HasSubstr("include loop: g.yaml -> a.yaml -> g.yaml"));
}

TEST(Include, IncludeMustBeAList) {
  TempDir dir;
  const auto p = dir.write("g.yaml", "cmpflow: 1\nname: g\ninclude: a.yaml\nnodes: {}\n");
  EXPECT_THAT(errors_of(p), HasSubstr("'include' must be a list of fragment files"));
}

}  // namespace
}  // namespace cmpflow::test
