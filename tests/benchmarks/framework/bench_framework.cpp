// Framework benchmarks, each against a baseline in the same run:
//   - dispatch cost per node (chain and fan-out of 10,000 trivial nodes, each making a shared
//     Int payload from its input's) against the same graph in tbb::flow (function_node chain;
//     broadcast fan-out), and against a plain loop of std::function calls doing the same work.
//     cmpflow runs as `cmpflow run --no-cache` without a trace: its run directory (graph.yaml,
//     manifest, log, timings) is written each time and counted. The TBB graph is built once,
//     outside the timed loop (the stricter baseline: cmpflow makes its node instances per run);
//   - parallel speed-up of 16 independent ~10 ms CPU nodes on 2 threads vs 1 thread;
//   - `cmpflow check` (load + resolve) of a 1,000-node graph.
// Run: build/bin/bench_framework   (figures and machine in docs/benchmarks.md)
#include <benchmark/benchmark.h>
#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>

#include <chrono>
#include <functional>
#include <sstream>

#include <cmpflow/graph.hpp>
#include <filesystem>
#include <cmpflow/session.hpp>

namespace {

using cmpflow::Context;
using cmpflow::Contract;
using cmpflow::Port;

class Inc : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("bench.Inc", "x + 1")
        .optional_input("x", "Int", Port::kValue, "input")
        .output("y", "Int", Port::kValue, "x + 1");
  }
  void process(Context& ctx) override {
    const std::int64_t x = ctx.has_input("x") ? ctx.in<std::int64_t>("x") : 0;
    ctx.out<std::int64_t>("y", x + 1);
  }
};

class Spin : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("bench.Spin", "burns CPU for `ms` milliseconds")
        .output("y", "Int", Port::kValue, "checksum")
        .param_float("ms", 10.0, 0.0, 1000.0, "CPU time");
  }
  void process(Context& ctx) override { ctx.out<std::int64_t>("y", spin(ctx.params().get_float("ms"))); }
  static std::int64_t spin(double ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(ms);
    std::uint64_t x = 1;
    while (std::chrono::steady_clock::now() < end) {
      for (int i = 0; i < 2000; ++i) x = x * 6364136223846793005ull + 1442695040888963407ull;
    }
    return static_cast<std::int64_t>(x & 0xff);
  }
};

cmpflow::Registry& registry() {
  static cmpflow::Registry r;
  static bool once = [] {
    r.register_in_process("bench", [](cmpflow::Registrar& reg) {
      reg.add_node<Inc>();
      reg.add_node<Spin>();
    });
    return true;
  }();
  (void)once;
  return r;
}

std::string chain_yaml(int n) {
  std::ostringstream s;
  s << "cmpflow: 1\nname: chain\nnodes:\n  n0: {type: bench.Inc}\n";
  for (int i = 1; i < n; ++i) s << "  n" << i << ": {type: bench.Inc, inputs: {x: n" << i - 1 << ".y}}\n";
  return s.str();
}

std::string fanout_yaml(int n) {
  std::ostringstream s;
  s << "cmpflow: 1\nname: fanout\nnodes:\n  root: {type: bench.Inc}\n";
  for (int i = 1; i < n; ++i) s << "  n" << i << ": {type: bench.Inc, inputs: {x: root.y}}\n";
  return s.str();
}

cmpflow::ResolvedGraph resolve(const std::string& yaml) {
  return cmpflow::resolve(cmpflow::load_graph_text(yaml, "bench.yaml"), registry());
}

void run_graph(benchmark::State& state, const cmpflow::ResolvedGraph& g, int threads,
               bool run_dir = true) {
  const auto dir = std::filesystem::temp_directory_path() / "cmpflow-bench-runs";
  cmpflow::RunOptions o;
  o.threads = threads;
  o.runs_root = dir;  // a run directory per run, as the CLI writes; no cache, no trace
  o.write_run_dir = run_dir;
  for (auto _ : state) {
    auto r = cmpflow::run_graph(g, registry(), o);
    if (!r.ok) {
      state.SkipWithError(r.error.c_str());
      break;
    }
    benchmark::DoNotOptimize(r);
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    state.ResumeTiming();
  }
  state.counters["per_node"] = benchmark::Counter(
      static_cast<double>(g.nodes.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

constexpr int kNodes = 10000;

void BM_Chain(benchmark::State& state) {
  static const auto g = resolve(chain_yaml(kNodes));
  run_graph(state, g, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_Chain)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FanOut(benchmark::State& state) {
  static const auto g = resolve(fanout_yaml(kNodes));
  run_graph(state, g, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_FanOut)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same without a run directory: the scheduler's own cost (in-process use, tests).
void BM_ChainInMemory(benchmark::State& state) {
  static const auto g = resolve(chain_yaml(kNodes));
  run_graph(state, g, static_cast<int>(state.range(0)), false);
}
BENCHMARK(BM_ChainInMemory)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FanOutInMemory(benchmark::State& state) {
  static const auto g = resolve(fanout_yaml(kNodes));
  run_graph(state, g, static_cast<int>(state.range(0)), false);
}
BENCHMARK(BM_FanOutInMemory)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same graphs in tbb::flow: each node makes a shared payload from its input's.
using Payload = std::shared_ptr<const std::int64_t>;
using TbbNode = tbb::flow::function_node<Payload, Payload>;

Payload inc(const Payload& x) { return std::make_shared<const std::int64_t>(*x + 1); }

void BM_TbbChain(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(state.range(0)));
  tbb::flow::graph g;
  std::vector<std::unique_ptr<TbbNode>> nodes;
  for (int i = 0; i < kNodes; ++i) {
    nodes.push_back(std::make_unique<TbbNode>(g, tbb::flow::serial, inc));
    if (i > 0) tbb::flow::make_edge(*nodes[i - 1], *nodes[i]);
  }
  for (auto _ : state) {
    nodes.front()->try_put(std::make_shared<const std::int64_t>(0));
    g.wait_for_all();
  }
  state.counters["per_node"] = benchmark::Counter(
      kNodes, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TbbChain)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TbbFanOut(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(state.range(0)));
  tbb::flow::graph g;
  tbb::flow::broadcast_node<Payload> root(g);
  std::vector<std::unique_ptr<TbbNode>> nodes;
  for (int i = 1; i < kNodes; ++i) {
    nodes.push_back(std::make_unique<TbbNode>(g, tbb::flow::unlimited, inc));
    tbb::flow::make_edge(root, *nodes.back());
  }
  for (auto _ : state) {
    root.try_put(inc(std::make_shared<const std::int64_t>(0)));  // the root's own node
    g.wait_for_all();
  }
  state.counters["per_node"] = benchmark::Counter(
      kNodes, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TbbFanOut)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Baseline: the same work as plain std::function calls, each producing a shared value, as the
// framework's values are; the difference per node is the dispatch overhead.
void BM_PlainCalls(benchmark::State& state) {
  std::vector<std::function<std::shared_ptr<const std::int64_t>(std::int64_t)>> fns(
      kNodes, [](std::int64_t x) { return std::make_shared<const std::int64_t>(x + 1); });
  for (auto _ : state) {
    std::shared_ptr<const std::int64_t> v = std::make_shared<const std::int64_t>(0);
    for (auto& f : fns) v = f(*v);
    benchmark::DoNotOptimize(v);
  }
  state.counters["per_node"] = benchmark::Counter(
      kNodes, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PlainCalls)->Unit(benchmark::kMillisecond)->UseRealTime();

// 16 independent nodes of ~10 ms CPU: wall time on 1 and on 2 threads (speed-up = ratio).
void BM_Parallel16(benchmark::State& state) {
  std::ostringstream s;
  s << "cmpflow: 1\nname: par\nnodes:\n";
  for (int i = 0; i < 16; ++i) s << "  s" << i << ": {type: bench.Spin, params: {ms: 10}}\n";
  const auto g = resolve(s.str());
  cmpflow::RunOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.write_run_dir = false;
  for (auto _ : state) {
    auto r = cmpflow::run_graph(g, registry(), o);
    if (!r.ok) state.SkipWithError(r.error.c_str());
  }
}
BENCHMARK(BM_Parallel16)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// `cmpflow check` of a 1,000-node graph: parse + overlays + typing + wiring + cycle check.
void BM_Check1000(benchmark::State& state) {
  const std::string yaml = chain_yaml(1000);
  for (auto _ : state) {
    auto g = resolve(yaml);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_Check1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
