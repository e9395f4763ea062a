// A node's `threads:` (parsed, substituted, checked), the count it sees (min of it and --threads)
// and the cache keys that count enters.
#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::string one_node(const std::string& body, const std::string& args = "") {
  return "cmpflow: 1\nname: t\n" + args + "nodes:\n  t: " + body + "\n";
}

std::int64_t threads_seen(const ResolvedGraph& g, int run_threads) {
  RunOptions o;
  o.threads = run_threads;
  const auto r = session().run(g, o);
  EXPECT_TRUE(r.ok) << r.error;
  return r.ok ? r.outputs.at("n").value.get<std::int64_t>() : -1;
}

// ---- the field ----

TEST(NodeThreads, ANonIntegerIsRefusedWithItsPlace) {
  EXPECT_THAT(
      errors(one_node("{type: test.Threads, threads: many}")),
      HasSubstr("t.yaml:4:36: error: 'threads' of node 't' (test.Threads) must be a positive "
                "integer, found 'many'"));
  EXPECT_THAT(errors(one_node("{type: test.Threads, threads: 1.5}")),
              HasSubstr("must be a positive integer, found '1.5'"));
  EXPECT_THAT(
      errors(one_node("{type: test.Threads, threads: [1, 2]}")),
      HasSubstr(
          "t.yaml:4:36: error: 'threads' of node 't' must be a positive integer, found a list"));
}

TEST(NodeThreads, LessThanOneIsRefused) {
  for (const std::string bad : {"0", "-2"}) {
    EXPECT_THAT(errors(one_node("{type: test.Threads, threads: " + bad + "}")),
                HasSubstr("t.yaml:4:36: error: 'threads' of node 't' (test.Threads) = " + bad +
                          " must be at least 1"));
  }
}

TEST(NodeThreads, AnAbsurdCountIsRefused) {
  EXPECT_EQ(errors(one_node("{type: test.Threads, threads: 4096}")), "");
  EXPECT_THAT(errors(one_node("{type: test.Threads, threads: 4097}")),
              HasSubstr("'threads' of node 't' (test.Threads) = 4097 is more than 4096"));
  EXPECT_THAT(errors(one_node("{type: test.Threads, threads: 99999999999999999999}")),
              HasSubstr("must be a positive integer, found '99999999999999999999'"));
}

TEST(NodeThreads, ANodeThatUsesNoThreadsMayNotHaveTheField) {
  EXPECT_THAT(
      errors(one_node("{type: test.Const, threads: 2}")),
      HasSubstr("t.yaml:4:34: error: node 't' (type test.Const) does not use threads; remove "
                "`threads:`"));
  EXPECT_EQ(errors(one_node("{type: test.OwnThread, threads: 2}")), "");  // own_thread() only
  EXPECT_EQ(errors(one_node("{type: test.Threads, threads: 2}")), "");    // depends_on_threads()
}

TEST(NodeThreads, AMisspelledKeySuggestsTheField) {
  EXPECT_THAT(
      errors(one_node("{type: test.Threads, thread: 2}")),
      HasSubstr("unknown key 'thread' in node 't' (did you mean 'threads'?); allowed: type, "
                "params, inputs, threads, doc"));
}

TEST(NodeThreads, AnArgumentIsSubstitutedAndSetFromTheCommandLine) {
  const std::string yaml =
      one_node("{type: test.Threads, threads: \"${cores}\"}", "args: {cores: 1}\n");
  EXPECT_EQ(graph(yaml).nodes[0].threads, 1);
  EXPECT_EQ(graph(yaml, {{"cores", "3"}}).nodes[0].threads, 3);
  EXPECT_THAT(
      errors(yaml, {{"cores", "none"}}),
      HasSubstr("'threads' of node 't' (test.Threads) must be a positive integer, found 'none'"));
  EXPECT_THAT(errors(one_node("{type: test.Threads, threads: \"${cores}\"}")),
              HasSubstr("'${cores}' does not resolve: the graph has no argument 'cores'"));
}

TEST(NodeThreads, AnOverlaySetsOverridesAndResetsIt) {
  TempDir dir;
  dir.write("base.yaml",
            one_node("{type: test.Threads, threads: 2}") + "  u: {type: test.OwnThread}\n");
  const auto child = [&](const std::string& nodes) {
    return session().check_file(
        dir.write("child.yaml", "cmpflow: 1\nextends: base.yaml\nname: c\nnodes:\n" + nodes));
  };
  const auto g = child("  t: {threads: 1}\n  u: {threads: 3}\n");
  EXPECT_EQ(g.nodes[g.index_of("t")].threads, 1);
  EXPECT_EQ(g.nodes[g.index_of("u")].threads, 3);
  const auto reset = child("  t: {threads: ~}\n");
  EXPECT_EQ(reset.nodes[reset.index_of("t")].threads, 0);
  const auto kept = child("  t: {doc: only the doc}\n");
  EXPECT_EQ(kept.nodes[kept.index_of("t")].threads, 2);
}

TEST(NodeThreads, TheResolvedGraphShowsTheFieldAndWhatARunMakesOfIt) {
  const auto g = graph(one_node("{type: test.Threads, threads: 4}"));
  EXPECT_THAT(g.to_yaml(), HasSubstr("  t:\n    type: test.Threads\n    threads: 4\n"));
  EXPECT_THAT(g.to_yaml(2), HasSubstr("    threads: 4  # 2 in this run (--threads 2)\n"));
  EXPECT_THAT(g.to_yaml(8), HasSubstr("    threads: 4\n"));
  const auto plain = graph(one_node("{type: test.Threads}"));
  EXPECT_THAT(plain.to_yaml(), Not(HasSubstr("threads")));
  EXPECT_EQ(plain.to_yaml(2), plain.to_yaml());

  TempDir dir;
  RunOptions o;
  o.threads = 2;
  o.write_run_dir = true;
  o.run_dir = dir.path() / "run";
  ASSERT_TRUE(session().run(g, o).ok);
  EXPECT_THAT(read_text(dir.path() / "run" / "graph.yaml"),
              HasSubstr("threads: 4  # 2 in this run (--threads 2)"));
  EXPECT_THAT(read_text(dir.path() / "run" / "manifest.yaml"),
              HasSubstr("graph_hash: " + g.hash()));
}

// ---- what the node sees, and its cache key ----

TEST(NodeThreads, TheNodeSeesTheSmallerOfItsCountAndTheRuns) {
  const std::string outputs = "outputs: {n: t.out}\n";
  EXPECT_EQ(threads_seen(graph(one_node("{type: test.Threads, threads: 1}") + outputs), 2), 1);
  EXPECT_EQ(threads_seen(graph(one_node("{type: test.Threads, threads: 4}") + outputs), 2), 2);
  EXPECT_EQ(threads_seen(graph(one_node("{type: test.Threads, threads: 2}") + outputs), 3), 2);
  EXPECT_EQ(threads_seen(graph(one_node("{type: test.Threads}") + outputs), 3), 3);
  const auto with_arg =
      graph(one_node("{type: test.Threads, threads: \"${c}\"}", "args: {c: 4}\n") + outputs,
            {{"c", "1"}});
  EXPECT_EQ(threads_seen(with_arg, 2), 1);
}

TEST(NodeThreads, TheKeyHasTheCountTheNodeSees) {
  const auto capped = graph(one_node("{type: test.Threads, threads: 1}"));
  const auto plain = graph(one_node("{type: test.Threads}"));
  const auto wide = graph(one_node("{type: test.Threads, threads: 8}"));
  EXPECT_EQ(cache_keys(capped, 2)[0], cache_keys(plain, 1)[0]);
  EXPECT_EQ(cache_keys(capped, 2)[0], cache_keys(capped, 1)[0]);
  EXPECT_EQ(cache_keys(wide, 2)[0], cache_keys(plain, 2)[0]);
  EXPECT_NE(cache_keys(capped, 2)[0], cache_keys(plain, 2)[0]);
  // A node whose outputs do not depend on the count: the field changes nothing in its key.
  const auto own = graph(one_node("{type: test.OwnThread, threads: 1}"));
  EXPECT_EQ(cache_keys(own, 2)[0], cache_keys(graph(one_node("{type: test.OwnThread}")), 2)[0]);
}

TEST(NodeThreads, RunsThatGiveTheNodeTheSameCountShareItsEntry) {
  TempDir dir;
  RunOptions o;
  o.cache_dir = dir.path() / "cache";
  o.threads = 2;
  const auto capped = graph(one_node("{type: test.Threads, threads: 1}") + "outputs: {n: t.out}\n");
  const auto first = session().run(capped, o);
  ASSERT_TRUE(first.ok) << first.error;
  EXPECT_THAT(first.report("t")->reason, HasSubstr("; threads: 1 of --threads 2"));
  o.threads = 1;
  const auto second =
      session().run(graph(one_node("{type: test.Threads}") + "outputs: {n: t.out}\n"), o);
  ASSERT_TRUE(second.ok) << second.error;
  EXPECT_EQ(second.report("t")->status, NodeReport::kRestored);
  EXPECT_EQ(int_output(second, "n"), 1);
}

}  // namespace
}  // namespace cmpflow::test
