// Plugin loading: the good one registers; the bad ones are refused with what was expected/found.
#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

fs::path dir(const std::string& name) { return fs::path(CMPFLOW_TEST_PLUGIN_ROOT) / name; }

std::string load_error(const std::vector<fs::path>& dirs) {
  try {
    Registry r;
    PluginSearch s;
    s.explicit_dirs = dirs;
    s.use_environment = false;
    load_plugins(r, s);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Plugins, GoodPluginRegistersItsTypes) {
  const Registry& r = session().registry();
  ASSERT_NE(r.find_node("test.Const"), nullptr);
  EXPECT_EQ(r.find_node("test.Const")->plugin->name, "test");
  EXPECT_NE(r.find_type("Blob"), nullptr);
  EXPECT_NE(r.find_type("Int"), nullptr);  // built in
  EXPECT_EQ(r.find_node("test.Const")->contract.params().size(), 5u);
}

TEST(Plugins, OtherAbiIsRefused) {
  const auto e = load_error({dir("bad_abi")});
  EXPECT_THAT(e, HasSubstr("refusing plugin"));
  EXPECT_THAT(e, HasSubstr("libcmpflow_bad_abi.so: built against framework ABI 2.0, expected 1.1"));
}

TEST(Plugins, MissingEntryIsRefused) {
  const auto e = load_error({dir("no_entry")});
  EXPECT_THAT(e, HasSubstr("libcmpflow_no_entry.so: it does not export the entry symbol 'cmpflow_plugin_entry'"));
}

TEST(Plugins, DuplicateNodeTypeNamesBothFiles) {
  const auto e = load_error({dir("good"), dir("duplicate")});
  EXPECT_THAT(e, HasSubstr("node type 'test.Const' is registered twice"));
  EXPECT_THAT(e, HasSubstr("good/libcmpflow_test.so"));
  EXPECT_THAT(e, HasSubstr("duplicate/libcmpflow_duplicate.so"));
}

TEST(Plugins, PluginPathMustBeADirectory) {
  EXPECT_THAT(load_error({dir("nonexistent")}), HasSubstr("is not a directory"));
}

TEST(Plugins, EnvironmentPathIsSearched) {
  ::setenv("CMPFLOW_PLUGIN_PATH", (dir("nonexistent").string() + ":" + dir("good").string()).c_str(), 1);
  PluginSearch s;
  const auto dirs = plugin_directories(s);
  ::unsetenv("CMPFLOW_PLUGIN_PATH");
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_EQ(dirs[1], dir("good"));
}

TEST(Plugins, ContractsAreAvailableWithoutInstances) {
  // The registry holds contracts; `inspect` prints them without creating a node.
  const NodeType* t = session().registry().find_node("test.Map");
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->contract.is_reentrant());
  EXPECT_EQ(t->contract.inputs()[1].optional, true);
}

}  // namespace
}  // namespace cmpflow::test

namespace cmpflow::test {
namespace {

TEST(Plugins, ReadmeExampleBuildsAndRuns) {
  Session s({std::filesystem::path(CMPFLOW_TEST_PLUGIN_ROOT) / "hello"}, false);
  const auto g = s.check_text(R"(cmpflow: 1
name: hello
nodes:
  greet: {type: hello.Greet, params: {times: 2, style: loud}}
outputs: {greeting: greet.greeting}
)");
  const auto r = s.run(g);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.outputs.at("greeting").value.get<std::string>(), "HELLO WORLD! HELLO WORLD! ");
}

}  // namespace
}  // namespace cmpflow::test
