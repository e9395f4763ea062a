// Learning benchmarks: CMP training throughput (demonstrations/s) and achieved GFLOP/s of the
// default network (64×64 input, 32 channels, batch 64) on one and two threads in the same run,
// against the machine's measured GEMM peak (torch::mm 1024², the ceiling of what the convolutions
// can reach); inference latency image + task -> weights, one sample and a batch of 32.
#include <benchmark/benchmark.h>

#include <cmpflow/learning/environment.hpp>
#include <cmpflow/learning/networks.hpp>
#include <filesystem>
#include <random>

#include "synthetic.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::learning;

constexpr int kSize = 64, kChannels = 32;

Examples synthetic(int n, std::uint64_t seed, int size = kSize) {
  return cmpflow::learning::bench::synthetic(n, seed, size);
}

// Multiply-adds of one forward pass of the context CNN (the MLPs add < 2 %), ×2 for FLOPs.
double forward_flops() {
  auto out = [](int n, int k, int s, int p) { return (n + 2 * p - k) / s + 1; };
  const int a = out(kSize, 5, 2, 2), b = out(a, 3, 2, 1);
  const double macs = double(a) * a * 3 * 25 * kChannels + 3.0 * b * b * kChannels * 9 * kChannels;
  return 2.0 * macs;
}

void BM_GemmPeak(benchmark::State& state) {
  cmpflow::learning::set_compute_threads(static_cast<int>(state.range(0)));
  cmpflow::learning::set_blas_threads(static_cast<int>(state.range(0)));
  const auto a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
  for (auto _ : state) benchmark::DoNotOptimize(torch::mm(a, b).data_ptr<float>());
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * 1024 * 1024 * 1024 * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_GemmPeak)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One training "epoch" of 16 steps × 64 demonstrations (+ a small validation), CMP, default net.
void BM_TrainCmp(benchmark::State& state) {
  const Examples train = synthetic(1024, 1), val = synthetic(64, 2);
  NetConfig net;
  net.kind = "cmp";
  net.channels = kChannels;
  TrainOptions o;
  o.epochs = 1;
  o.batch = 64;
  o.max_steps = 16;
  o.threads = static_cast<int>(state.range(0));
  double rate = 0;
  const fs::path dir = fs::temp_directory_path() / "cmpflow_learning_bench";
  for (auto _ : state) {
    const TrainReport r = cmpflow::learning::train(net, train, val, o, dir);
    rate = r.examples_per_second;
  }
  state.counters["demos/s"] = rate;
  state.counters["GFLOP/s"] = rate * 3.0 * forward_flops() * 1e-9;  // backward ≈ 2 × forward
  state.counters["epoch5000_s"] = 5000.0 / rate;
  fs::remove_all(dir);
}
BENCHMARK(BM_TrainCmp)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

// Where a training step's time goes, per network kind (CMP, CMP - SAS, NN, LN) at its Table 2 shape
// (96 × 96 px, the default 32 channels, batch 64; 32 steps of 2048 synthetic demonstrations, a
// 128-demonstration validation): the share of data, forward, backward, optimiser, validation and
// checkpoint, as counters (docs/benchmarks.md, "Training profile").
//   build/bin/learning_benchmark --benchmark_filter=TrainPhases
void BM_TrainPhases(benchmark::State& state) {
  const int kind = static_cast<int>(state.range(0));
  constexpr int kTable2Size = 96;
  const Examples train = synthetic(2048, 1, kTable2Size), val = synthetic(128, 2, kTable2Size);
  NetConfig net;
  net.kind = kind == 3 ? "ln" : kind == 2 ? "nn" : "cmp";
  net.spatial_softmax = kind != 1;  // 1: CMP - SAS
  TrainOptions o;
  o.epochs = 1;
  o.batch = 64;
  o.max_steps = 32;
  o.threads = static_cast<int>(state.range(1));
  const fs::path dir = fs::temp_directory_path() / "cmpflow_learning_phases";
  TrainReport r;
  for (auto _ : state) r = cmpflow::learning::train(net, train, val, o, dir);
  const double total = r.seconds > 0 ? r.seconds : 1;
  const TrainPhases& p = r.phases;
  state.counters["demos/s"] = r.examples_per_second;
  state.counters["data%"] = 100 * p.data / total;
  state.counters["fwd%"] = 100 * p.forward / total;
  state.counters["bwd%"] = 100 * p.backward / total;
  state.counters["opt%"] = 100 * p.optimizer / total;
  state.counters["val%"] = 100 * p.validation / total;
  state.counters["ckpt%"] = 100 * p.checkpoint / total;
  state.SetLabel(kind == 0 ? "CMP" : kind == 1 ? "CMP - SAS" : kind == 2 ? "NN" : "LN");
  fs::remove_all(dir);
}
BENCHMARK(BM_TrainPhases)
    ->ArgsProduct({{0, 1, 2, 3}, {1, 2}})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

std::shared_ptr<const Predictor> predictor() {
  static std::shared_ptr<const Predictor> p = [] {
    NetConfig net;
    net.kind = "cmp";
    TrainOptions o;
    o.epochs = 1;
    o.max_steps = 1;
    const fs::path dir = fs::temp_directory_path() / "cmpflow_learning_bench_model";
    const TrainReport r = cmpflow::learning::train(net, synthetic(64, 3), synthetic(16, 4), o, dir);
    return Predictor::load(r.model);
  }();
  return p;
}

void BM_SampleWeights(benchmark::State& state) {
  torch::set_num_threads(2);
  const auto p = predictor();
  const int batch = static_cast<int>(state.range(0));
  std::vector<cv::Mat> images(batch, cv::Mat(96, 96, CV_8UC3, cv::Scalar(30, 60, 170)));
  std::vector<int> tasks(batch, 3);
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p->sample(images, tasks, 1, false, ++seed));
  state.counters["per image us"] = benchmark::Counter(
      batch, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleWeights)->Arg(1)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
