// The executor: parallelism (shown by a barrier, not by timing), streams, side inputs, seeds,
// first error, interrupt, run directory and trace.
#include <thread>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Regression: the main thread, starting the nodes without producers, once also started a node
// whose producer a worker had just finished — the node then ran twice ("value output set twice").
// A race: the worker's countdown over the root's consumers crosses the main thread's sweep over
// the same nodes, so a wide fan-out, many runs (≈1 s). It showed in about one run of 20 of
// bench_framework's in-memory fan-out; this test exercises the same path but did not reproduce it
// reliably here, so it guards every node running once rather than this one interleaving.
TEST(Executor, EveryNodeRunsOnceWhileProducersFinishDuringTheStart) {
  std::string yaml = "cmpflow: 1\nname: fan\nnodes:\n  root: {type: test.Const}\n";
  for (int i = 1; i < 5000; ++i) {
    yaml += "  n" + std::to_string(i) + ": {type: test.Add, inputs: {a: root.out, b: root.out}}\n";
  }
  const auto g = graph(yaml);
  RunOptions o;
  o.threads = 2;
  for (int round = 0; round < 60; ++round) {
    const auto r = session().run(g, o);
    ASSERT_TRUE(r.ok) << "round " << round << ": " << r.error;
  }
}

TEST(Executor, IndependentNodesRunInParallel) {
  const auto g = graph(R"(cmpflow: 1
name: barrier
nodes:
  a: {type: test.Barrier, params: {name: p1, parties: 2}}
  b: {type: test.Barrier, params: {name: p1, parties: 2}}
)");
  RunOptions o;
  o.threads = 2;
  const auto r = session().run(g, o);
  EXPECT_TRUE(r.ok) << r.error;
}

TEST(Executor, OneThreadCannotMeetAtTheBarrier) {
  // The control: with one thread the two barrier nodes run one after the other and time out.
  const auto g = graph(R"(cmpflow: 1
name: barrier
nodes:
  a: {type: test.Barrier, params: {name: p2, parties: 2, timeout: 0.3}}
  b: {type: test.Barrier, params: {name: p2, parties: 2, timeout: 0.3}}
)");
  RunOptions o;
  o.threads = 1;
  const auto r = session().run(g, o);
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("(test.Barrier, t.yaml:4:3) failed: barrier 'p2' timed out"));
}

TEST(Executor, ReentrantTicksRunInParallel) {
  // Two ticks of one reentrant node meet at a barrier: they can only finish concurrently.
  const auto g = graph(R"(cmpflow: 1
name: ticks
nodes:
  a: {type: test.Barrier, params: {name: p3, parties: 3}}
  b: {type: test.Barrier, params: {name: p3, parties: 3}}
  c: {type: test.Barrier, params: {name: p3, parties: 3}}
)");
  RunOptions o;
  o.threads = 3;
  EXPECT_TRUE(session().run(g, o).ok);
}

TEST(Executor, StreamsWithSideInputsAndAggregation) {
  const auto g = graph(R"(cmpflow: 1
name: stream
nodes:
  src: {type: test.Source, params: {count: 100}}
  off: {type: test.Const, params: {value: 3}}
  map: {type: test.Map, inputs: {x: src.out, offset: off.out}}
  seq: {type: test.Ticks, inputs: {x: map.y}}
  sum: {type: test.Sum, inputs: {x: seq.y}}
outputs: {sum: sum.sum, ys: map.y, order: sum.order}
)");
  const auto r = session().run(g);
  ASSERT_TRUE(r.ok) << r.error;
  std::int64_t expect = 0;
  for (int i = 0; i < 100; ++i) expect += 2 * i + 3;
  EXPECT_EQ(int_output(r, "sum"), expect);
  const auto& ys = r.outputs.at("ys");
  ASSERT_TRUE(ys.stream);
  ASSERT_EQ(ys.packets.size(), 100u);
  EXPECT_EQ(ys.packets[10].get<std::int64_t>(), 23);
  // A non-reentrant consumer sees its ticks in order.
  std::string order;
  for (int i = 0; i < 100; ++i) order += std::to_string(i) + " ";
  EXPECT_EQ(r.outputs.at("order").value.get<std::string>(), order);
  EXPECT_EQ(r.report("map")->ticks, 100);
}

TEST(Executor, EmptyStream) {
  const auto g = graph(R"(cmpflow: 1
name: empty
nodes:
  src: {type: test.Source, params: {count: 0}}
  sum: {type: test.Sum, inputs: {x: src.out}}
outputs: {sum: sum.sum}
)");
  const auto r = session().run(g);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(int_output(r, "sum"), 0);
}

std::vector<std::int64_t> draws(std::uint64_t seed, int threads) {
  const auto g = graph("cmpflow: 1\nname: s\nseed: " + std::to_string(seed) +
                       "\nnodes:\n  s: {type: test.Seeds, params: {count: 16}}\n  t: {type: test.Seeds, params: {count: 16}}\noutputs: {s: s.out, t: t.out}\n");
  RunOptions o;
  o.threads = threads;
  const auto r = session().run(g, o);
  EXPECT_TRUE(r.ok) << r.error;
  std::vector<std::int64_t> v;
  for (const auto* name : {"s", "t"})
    for (const auto& p : r.outputs.at(name).packets) v.push_back(p.get<std::int64_t>());
  return v;
}

TEST(Executor, SeedsAreDeterministicPerNodeAndTick) {
  const auto a = draws(7, 2), b = draws(7, 1), c = draws(8, 2);
  EXPECT_EQ(a, b);  // same seed: same draws, whatever the thread count
  EXPECT_NE(a, c);  // another graph seed: other draws
  EXPECT_NE(std::vector<std::int64_t>(a.begin(), a.begin() + 16),
            std::vector<std::int64_t>(a.begin() + 16, a.end()));  // node ids differ
  EXPECT_NE(a[0], a[1]);                                          // ticks differ
}

TEST(Executor, FirstErrorStopsTheRunAndNamesTheNode) {
  const auto g = graph(R"(cmpflow: 1
name: fail
nodes:
  stall: {type: test.Stall}
  c: {type: test.Const}
  f: {type: test.Fail, inputs: {after: c.out}, params: {message: "disk on fire"}}
)");
  const auto start = std::chrono::steady_clock::now();
  const auto r = session().run(g);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.error, "node 'f' (test.Fail, t.yaml:6:3) failed: disk on fire");
  EXPECT_EQ(r.report("stall")->status, NodeReport::kCancelled);
  EXPECT_LT(seconds, 10.0);  // the stall was stopped, not waited out (its limit is 20 s)
}

TEST(Executor, ErrorOnATickNamesTheTick) {
  const auto g = graph(R"(cmpflow: 1
name: tickfail
nodes:
  src: {type: test.Source, params: {count: 10}}
  map: {type: test.Map, inputs: {x: src.out}, params: {fail_at: 4}}
)");
  const auto r = session().run(g);
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("node 'map' (test.Map, t.yaml:5:3) failed: on tick 4: bad packet"));
}

TEST(Executor, InterruptStopsCleanly) {
  const auto g = graph("cmpflow: 1\nname: int\nnodes:\n  stall: {type: test.Stall}\n");
  std::atomic<bool> flag{false};
  RunOptions o;
  o.interrupt = &flag;
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    flag = true;
  });
  const auto r = session().run(g, o);
  t.join();
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.interrupted);
  EXPECT_THAT(r.error, HasSubstr("interrupted (SIGINT)"));
}

TEST(Executor, OwnThreadNodesRun) {
  const auto g = graph("cmpflow: 1\nname: own\nnodes:\n  o: {type: test.OwnThread}\noutputs: {o: o.out}\n");
  RunOptions o;
  o.threads = 1;
  const auto r = session().run(g, o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(int_output(r, "o"), 1);
}

TEST(Executor, RunDirectoryHoldsManifestGraphLogTimingsAndTrace) {
  TempDir dir;
  const auto g = graph(R"(cmpflow: 1
name: rundir
nodes:
  src: {type: test.Source, params: {count: 3}}
  sum: {type: test.Sum, inputs: {x: src.out}}
)");
  RunOptions o;
  o.run_dir = dir.path() / "run";
  o.trace_file = dir.path() / "trace.json";
  const auto r = session().run(g, o);
  ASSERT_TRUE(r.ok) << r.error;
  for (const char* f : {"manifest.yaml", "graph.yaml", "log.txt", "timings.csv"}) {
    EXPECT_TRUE(fs::exists(o.run_dir / f)) << f;
  }
  std::ifstream m(o.run_dir / "manifest.yaml");
  const std::string manifest((std::istreambuf_iterator<char>(m)), {});
  EXPECT_THAT(manifest, HasSubstr("status: ok"));
  EXPECT_THAT(manifest, HasSubstr("graph_hash: " + g.hash()));
  EXPECT_THAT(manifest, HasSubstr("name: test"));
  std::ifstream t(o.trace_file);
  const std::string trace((std::istreambuf_iterator<char>(t)), {});
  EXPECT_THAT(trace, HasSubstr("\"traceEvents\""));
  EXPECT_THAT(trace, HasSubstr("\"name\":\"sum #2\""));
}

}  // namespace
}  // namespace cmpflow::test
