// The graph search path (`extends: cmpflow:NAME`, `include: [cmpflow:NAME]`) and the data
// directory it ends in: order, precedence, the errors for a name found nowhere or leaving the path.
#include <cmpflow/data_dir.hpp>
#include <cmpflow/graph.hpp>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const char* kStock = R"(cmpflow: 1
name: stock
seed: 4
nodes:
  c: {type: test.Const, params: {value: 1}}
)";

// Sets an environment variable for one scope.
class Env {
 public:
  Env(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~Env() {
    if (old_.empty()) {
      unsetenv(name_);
    } else {
      setenv(name_, old_.c_str(), 1);
    }
  }

 private:
  const char* name_;
  std::string old_;
};

GraphSearch only(std::vector<fs::path> dirs) {
  GraphSearch s;
  s.explicit_dirs = std::move(dirs);
  s.use_environment = false;
  s.use_stock = false;
  return s;
}

std::string load_errors(const fs::path& file, const GraphSearch& search) {
  try {
    load_graph_file(file, search);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(GraphPath, ExtendsAStockGraphByNameFromAnotherFolder) {
  TempDir stock, user;
  const fs::path parent = stock.write("sub/base.yaml", kStock);
  const fs::path child = user.write("mine.yaml", R"(cmpflow: 1
extends: cmpflow:sub/base.yaml
name: mine
nodes:
  c: {params: {value: 7}}
)");
  const GraphSpec g = load_graph_file(child, only({stock.path()}));
  EXPECT_EQ(g.name, "mine");
  EXPECT_EQ(g.seed, 4u);
  ASSERT_EQ(g.files.size(), 2u);
  EXPECT_EQ(g.files[1], parent);
  ASSERT_EQ(g.nodes.size(), 1u);
  EXPECT_EQ(g.nodes[0].params.at(0).second.scalar, "7");
}

TEST(GraphPath, TheFirstDirectoryWinsAndTheEnvironmentComesAfterGraphPath) {
  TempDir first, second, user;
  first.write("base.yaml", std::string(kStock) + "doc: first\n");
  second.write("base.yaml", std::string(kStock) + "doc: second\n");
  second.write("only-second.yaml", std::string(kStock) + "doc: only second\n");
  const fs::path child = user.write("c.yaml", "cmpflow: 1\nextends: cmpflow:base.yaml\nname: c\n");
  EXPECT_EQ(load_graph_file(child, only({first.path(), second.path()})).doc, "first");
  EXPECT_EQ(load_graph_file(child, only({second.path(), first.path()})).doc, "second");

  const Env env("CMPFLOW_GRAPH_PATH", second.path().string() + "::" + first.path().string());
  GraphSearch with_env = only({});
  with_env.use_environment = true;
  EXPECT_EQ(load_graph_file(child, with_env).doc, "second");
  with_env.explicit_dirs = {first.path()};  // --graph-path before $CMPFLOW_GRAPH_PATH
  EXPECT_EQ(load_graph_file(child, with_env).doc, "first");
  const auto dirs = graph_directories(with_env);
  ASSERT_EQ(dirs.size(), 3u);  // the empty element between "::" is skipped
  EXPECT_EQ(dirs[0].origin, "--graph-path");
  EXPECT_EQ(dirs[1].dir, second.path());
  EXPECT_EQ(dirs[2].origin, "$CMPFLOW_GRAPH_PATH");
  const fs::path other =
      user.write("o.yaml", "cmpflow: 1\nextends: cmpflow:only-second.yaml\nname: o\n");
  EXPECT_EQ(load_graph_file(other, with_env).doc, "only second");
}

TEST(GraphPath, IncludeTakesStockFragmentsByName) {
  TempDir stock, user;
  stock.write(
      "frag/one.yaml",
      "cmpflow: 1\nargs: {v: 3}\nnodes:\n  f: {type: test.Const, params: {value: \"${v}\"}}\n");
  const fs::path g =
      user.write("g.yaml", "cmpflow: 1\nname: g\ninclude: [cmpflow:frag/one.yaml]\n");
  const GraphSpec spec = load_graph_file(g, only({stock.path()}));
  ASSERT_EQ(spec.nodes.size(), 1u);
  EXPECT_EQ(spec.nodes[0].id, "f");
  ASSERT_EQ(spec.args.size(), 1u);
  EXPECT_EQ(spec.args[0].second.value, "3");
}

TEST(GraphPath, AMissingNameSaysWhereItWasWrittenAndWhereItLooked) {
  TempDir a, b, user;
  a.write("deploy.yaml", kStock);
  const fs::path g = user.write("g.yaml", "cmpflow: 1\nname: g\nextends: cmpflow:deplyo.yaml\n");
  const std::string e = load_errors(g, only({a.path(), b.path()}));
  EXPECT_THAT(e, HasSubstr(g.string() +
                           ":3:10: error: extends: graph 'cmpflow:deplyo.yaml' not "
                           "found in the graph search path: looked for " +
                           (a.path() / "deplyo.yaml").string() + " (--graph-path), " +
                           (b.path() / "deplyo.yaml").string() + " (--graph-path)"));
  EXPECT_THAT(e, HasSubstr("(did you mean 'deploy.yaml'?)"));
  const fs::path inc = user.write("i.yaml", "cmpflow: 1\nname: i\ninclude: [cmpflow:nope.yaml]\n");
  EXPECT_THAT(load_errors(inc, only({})),
              HasSubstr(inc.string() + ":3:11: error: include: graph 'cmpflow:nope.yaml' not "
                                       "found: the graph search path is empty"));
}

TEST(GraphPath, ANameMayNotLeaveTheSearchPath) {
  TempDir stock, user;
  stock.write("base.yaml", kStock);
  user.write("secret.yaml", kStock);
  for (const std::string name : {"../secret.yaml", "sub/../../secret.yaml", "/etc/passwd", "",
                                 "a//b.yaml", "./base.yaml", "b\xc3\xa4se.yaml", "a b.yaml"}) {
    const fs::path g =
        user.write("g.yaml", "cmpflow: 1\nname: g\nextends: \"cmpflow:" + name + "\"\n");
    const std::string e = load_errors(g, only({stock.path()}));
    EXPECT_THAT(e,
                HasSubstr(g.string() + ":3:10: error: extends: graph name 'cmpflow:" + name + "' "))
        << name;
  }
  EXPECT_EQ(graph_name_problem("../x.yaml"), "leaves the graph search path ('..' is not allowed)");
  EXPECT_EQ(graph_name_problem("ablation/nn.yaml"), "");
  EXPECT_EQ(graph_name_problem("deploy.v2.yaml"), "");
}

TEST(GraphPath, PathsWithoutThePrefixStayRelativeToTheFile) {
  TempDir user;
  user.write("base.yaml", kStock);
  const fs::path g = user.write("g.yaml", "cmpflow: 1\nextends: base.yaml\nname: g\n");
  EXPECT_EQ(load_graph_file(g, only({})).seed, 4u);
}

TEST(DataDir, TheBuildTreeHasTheInstalledLayout) {
  // The framework library is build/lib/libcmpflow_framework.so: build/share/cmpflow is its data.
  const fs::path dir = data_dir();
  EXPECT_EQ(fs::canonical(dir), fs::canonical(fs::path(CMPFLOW_BUILD_TREE) / "share" / "cmpflow"));
  EXPECT_TRUE(fs::is_regular_file(dir / "graphs" / "examples" / "numbers.yaml"));
  EXPECT_TRUE(fs::is_regular_file(dir / "graph.schema.json"));
  GraphSearch stock;
  stock.use_environment = false;
  const auto dirs = graph_directories(stock);
  ASSERT_EQ(dirs.size(), 1u);
  EXPECT_EQ(dirs[0].origin, "stock graphs");
  EXPECT_EQ(dirs[0].dir, dir / "graphs");
}

TEST(DataDir, TheEnvironmentOverridesAndIsCheckedItself) {
  TempDir d;
  {
    const Env env("CMPFLOW_DATA_DIR", d.path().string());
    EXPECT_EQ(data_dir(), d.path());
  }
  const Env env("CMPFLOW_DATA_DIR", (d.path() / "missing").string());
  try {
    data_dir();
    FAIL() << "a CMPFLOW_DATA_DIR that is not a directory was taken";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("cmpflow's data directory (share/cmpflow) not found: looked in " +
                          (d.path() / "missing").string() + " ($CMPFLOW_DATA_DIR)"));
  }
  EXPECT_TRUE(find_data_dir().empty());
}

TEST(DataDir, ModuleFileNamesTheLibraryHoldingAnAddress) {
  const fs::path lib = module_file(reinterpret_cast<const void*>(&data_dir));
  EXPECT_EQ(lib.filename(), "libcmpflow_framework.so");
  EXPECT_TRUE(module_file(nullptr).empty());
}

}  // namespace
}  // namespace cmpflow::test
