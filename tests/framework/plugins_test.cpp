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

// The README's hello plugin, loaded in `s`, greets as the README shows.
void expect_hello_runs(Session& s) {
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
  EXPECT_THAT(e, HasSubstr("libcmpflow_bad_abi.so: built against framework ABI 2.0, expected 1.2"));
}

TEST(Plugins, AnotherStandardLibraryIsRefusedWithTheReason) {
  const auto e = load_error({dir("other_stdlib")});
  EXPECT_THAT(e, HasSubstr("libcmpflow_other_stdlib.so: built with clang-14/libc++-14000, whose C++ "
                           "standard library (libc++-14000) is not the framework's (" +
                           std::string(CMPFLOW_STDLIB_ID) + ", built with " CMPFLOW_COMPILER_ID));
}

TEST(Plugins, AnotherCompilerWithTheSameStandardLibraryIsAccepted) {
  Registry r;
  PluginSearch s;
  s.explicit_dirs = {dir("other_compiler")};
  s.use_environment = false;
  load_plugins(r, s);
  ASSERT_NE(r.find_node("other.Node"), nullptr);
  EXPECT_EQ(r.find_node("other.Node")->plugin->compiler, "othercc-3/" CMPFLOW_STDLIB_ID);
}

#ifdef CMPFLOW_TEST_CLANG_PLUGIN
TEST(Plugins, APluginBuiltByClangLoadsAndRuns) {
  const fs::path file(CMPFLOW_TEST_CLANG_PLUGIN);
  Session s({file.parent_path()}, false);
  const auto* t = s.registry().find_node("hello.Greet");
  ASSERT_NE(t, nullptr);
  EXPECT_THAT(t->plugin->compiler, ::testing::StartsWith("clang-"));
  EXPECT_NE(std::string(CMPFLOW_COMPILER_ID).rfind("clang-", 0), 0u);  // the framework's is not
  expect_hello_runs(s);
}
#endif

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
  expect_hello_runs(s);
}

}  // namespace
}  // namespace cmpflow::test
