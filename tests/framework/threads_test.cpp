// A node's `threads:` (parsed, substituted, checked), the count it sees (min of it and --threads),
// the cache keys that count enters, and the run's core budget that starts thread-counted nodes
// only when their threads fit (core_budget.hpp).
#include <cmpflow/describe.hpp>

#include <pthread.h>

#include <set>

#include "core_budget.hpp"
#include "helpers.hpp"
#include "pool.hpp"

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

TEST(NodeThreads, TheSchemaAllowsTheField) {
  EXPECT_THAT(
      graph_json_schema(session().registry()),
      HasSubstr("\"anyOf\": [{\"type\": \"integer\", \"minimum\": 1, \"maximum\": 4096}, "
                "{\"type\": \"string\", \"pattern\": \"\\\\$\\\\{\"}, {\"type\": \"null\"}]}"));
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

// ---- the core budget ----

struct Span {
  std::int64_t start, end;
};
// Runs test.Cores nodes `ids` (written in `nodes`) under `run_threads`: when each ran.
std::map<std::string, Span> spans(const std::vector<std::string>& ids, const std::string& nodes,
                                  int run_threads, RunResult* out = nullptr) {
  std::string yaml = "cmpflow: 1\nname: cores\nnodes:\n" + nodes + "outputs:\n";
  for (const auto& id : ids) {
    yaml += "  " + id + "_start: " + id + ".start\n  " + id + "_end: " + id + ".end\n";
  }
  RunOptions o;
  o.threads = run_threads;
  RunResult r = session().run(graph(yaml), o);
  std::map<std::string, Span> s;
  if (r.ok) {
    for (const auto& id : ids) s[id] = {int_output(r, id + "_start"), int_output(r, id + "_end")};
  }
  if (out != nullptr) *out = std::move(r);
  return s;
}

bool overlap(const Span& a, const Span& b) { return a.start < b.end && b.start < a.end; }

TEST(CoreBudget, NodesThatFitTogetherRunAtOnce) {
  const auto s = spans({"a", "b"},
                       "  a: {type: test.Cores, threads: 1, params: {ms: 300}}\n"
                       "  b: {type: test.Cores, threads: 1, params: {ms: 300}}\n",
                       2);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(overlap(s.at("a"), s.at("b")));
}

TEST(CoreBudget, NodesThatDoNotFitTogetherRunOneAfterTheOtherInGraphOrder) {
  const auto s = spans({"a", "b", "c"},
                       "  a: {type: test.Cores, threads: 2, params: {ms: 40}}\n"
                       "  b: {type: test.Cores, threads: 2, params: {ms: 40}}\n"
                       "  c: {type: test.Cores, threads: 2, params: {ms: 40}}\n",
                       2);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_LE(s.at("a").end, s.at("b").start);
  EXPECT_LE(s.at("b").end, s.at("c").start);
}

TEST(CoreBudget, WithoutTheFieldANodeTakesTheWholeRun) {
  // The oversubscription this prevents: two trainings each running --threads threads at once.
  const auto s = spans({"a", "b"},
                       "  a: {type: test.Cores, params: {ms: 40}}\n"
                       "  b: {type: test.Cores, params: {ms: 40}}\n",
                       2);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_FALSE(overlap(s.at("a"), s.at("b")));
}

TEST(CoreBudget, ANodeWaitingForCoresIsNotOvertakenByALaterOne) {
  // a holds one of two cores; b needs both and waits; c would fit beside a but is behind b.
  const auto s = spans({"a", "b", "c"},
                       "  a: {type: test.Cores, threads: 1, params: {ms: 200}}\n"
                       "  b: {type: test.Cores, threads: 2, params: {ms: 20}}\n"
                       "  c: {type: test.Cores, threads: 1, params: {ms: 20}}\n",
                       2);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_LE(s.at("a").end, s.at("b").start);
  EXPECT_LE(s.at("b").end, s.at("c").start);
}

TEST(CoreBudget, AStreamNodeHoldsItsCoresFromOpenToClose) {
  // The consumers (test.Sum, on the pool) are not counted; a and b hold the whole budget.
  const auto s = spans({"a", "b"},
                       "  a: {type: test.CoreTicks, threads: 2, params: {count: 4, ms: 10}}\n"
                       "  b: {type: test.CoreTicks, params: {count: 4, ms: 10}}\n"
                       "  sa: {type: test.Sum, inputs: {x: a.x}}\n"
                       "  sb: {type: test.Sum, inputs: {x: b.x}}\n",
                       2);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_LE(s.at("a").end, s.at("b").start);
}

TEST(CoreBudget, PoolNodesAreNotCounted) {
  // The two barrier nodes can only finish together, beside a node that holds the whole budget.
  const auto g = graph(R"(cmpflow: 1
name: mixed
nodes:
  t: {type: test.Cores, threads: 2, params: {ms: 300}}
  a: {type: test.Barrier, params: {name: budget, parties: 2, timeout: 5}}
  b: {type: test.Barrier, params: {name: budget, parties: 2, timeout: 5}}
)");
  RunOptions o;
  o.threads = 2;
  const auto r = session().run(g, o);
  EXPECT_TRUE(r.ok) << r.error;
}

TEST(CoreBudget, AfterAFailureAWaitingNodeIsNotStartedAndTheRunEnds) {
  RunResult r;
  spans({"a", "b"},
        "  a: {type: test.Cores, threads: 2, params: {ms: 20, fail: true}}\n"
        "  b: {type: test.Cores, threads: 2, params: {ms: 200}}\n",
        2, &r);
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("node 'a' (test.Cores, t.yaml:4:3) failed: failed on purpose"));
  EXPECT_EQ(r.report("a")->status, NodeReport::kFailed);
  EXPECT_EQ(r.report("b")->status, NodeReport::kNotRun);
}

TEST(CoreBudget, ManyCountedNodesOnThePoolAllRunAndGiveEverythingBack) {
  // test.Threads runs on the pool and is counted; a run that ends holding cores is an error.
  std::string yaml = "cmpflow: 1\nname: many\nnodes:\n";
  for (int i = 0; i < 300; ++i) {
    const std::string id = std::to_string(i);
    yaml += "  t" + id + ": {type: test.Threads" + (i % 2 ? ", threads: 1" : "") + "}\n";
    yaml += "  a" + id + ": {type: test.Add, inputs: {a: t" + id + ".out}}\n";
  }
  const auto g = graph(yaml);
  RunOptions o;
  o.threads = 2;
  for (int round = 0; round < 20; ++round) {
    const auto r = session().run(g, o);
    ASSERT_TRUE(r.ok) << "round " << round << ": " << r.error;
  }
}

TEST(CoreBudget, AFailedNodesCoresGoToTheNextInLine) {
  // The scheduler releases a node's cores on every way it ends (finish_node and fail_locked);
  // this is what a release does.
  detail::CoreBudget budget(2);
  EXPECT_EQ(budget.request(0, 2), std::vector<std::size_t>{0});
  EXPECT_TRUE(budget.request(5, 1).empty());
  EXPECT_TRUE(budget.request(3, 2).empty());  // before 5 in line: node order
  EXPECT_EQ(budget.waiting(), 2u);
  EXPECT_EQ(budget.release(0), std::vector<std::size_t>{3});
  EXPECT_TRUE(budget.release(0).empty());  // twice (a stream node failing on two ticks)
  EXPECT_EQ(budget.free(), 0);
  EXPECT_EQ(budget.release(3), std::vector<std::size_t>{5});
  EXPECT_EQ(budget.free(), 1);
  EXPECT_EQ(budget.release(5), std::vector<std::size_t>{});
  EXPECT_EQ(budget.free(), 2);
  EXPECT_EQ(budget.request(7, 64), std::vector<std::size_t>{7});  // clamped to the budget
  EXPECT_EQ(budget.free(), 0);
}

#if defined(__linux__)
TEST(Pool, ItsWorkersAreNamedForTopAndDebuggers) {
  std::mutex m;
  std::condition_variable cv;
  std::set<std::string> names;
  int ran = 0;
  {
    detail::Pool pool(2, [&](const detail::Task&) {
      char name[16] = {};
      pthread_getname_np(pthread_self(), name, sizeof name);
      std::lock_guard<std::mutex> l(m);
      names.insert(name);
      ++ran;
      cv.notify_all();
    });
    for (int i = 0; i < 64; ++i) pool.post({});
    std::unique_lock<std::mutex> l(m);
    cv.wait(l, [&] { return ran == 64; });
  }
  ASSERT_FALSE(names.empty());
  for (const auto& n : names) {
    EXPECT_TRUE(n == "cmpflow-work0" || n == "cmpflow-work1") << n;
  }
}
#endif

}  // namespace
}  // namespace cmpflow::test
