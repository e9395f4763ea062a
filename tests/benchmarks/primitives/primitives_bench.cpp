// Primitives benchmarks (issue 3), each against a baseline in the same run:
//   - fitting 5000 demonstrations of 100 x 3 samples with K = 15, in position and force space:
//     the batch fit (one shared projection, one matrix product) vs a naive per-demonstration
//     solve (basis, normal equations and Cholesky rebuilt for each demonstration);
//   - integrating a 3-D DMP over 1000 control steps of 10 sub-steps: the tabulated forcing
//     (the default) vs exact exponentials. The loop must not allocate: this binary replaces the
//     global operator new with a counting one, and a benchmark whose timed loop allocated fails.
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/position.hpp"
#include "paths.hpp"

namespace {
std::atomic<long> g_allocations{0};
}
// GCC 12 sees the malloc/free pair through the replaced operators and warns wrongly.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace cmpflow::primitives {
namespace {

constexpr int kDemos = 5000, kSamples = 100, kKernels = 15;
constexpr double kWidth = 1.5;

const std::vector<Eigen::MatrixXd>& demos() {
  static const std::vector<Eigen::MatrixXd> d = [] {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Eigen::VectorXd s = RbfBasis::uniform_phase(kSamples);
    std::vector<Eigen::MatrixXd> out;
    for (int n = 0; n < kDemos; ++n) {
      out.push_back(testing::curved_path(s, 0.2 * u(rng), 0.1 + 0.05 * u(rng), 0.03 * u(rng)));
    }
    return out;
  }();
  return d;
}

// Batch: stack the demonstrations and fit them all with one shared projection.
template <class Fit>
void batch_fit(benchmark::State& state) {
  const auto& d = demos();
  const Eigen::VectorXd s = RbfBasis::uniform_phase(kSamples);
  const RbfBasis basis(kKernels, kWidth, 3);
  for (auto _ : state) {
    const Fit fit(basis, s);  // the one factorisation, inside the timed region
    Eigen::MatrixXd w = fit.fit_stacked(stack_demos(d));
    benchmark::DoNotOptimize(w.data());
  }
  state.counters["demos/s"] =
      benchmark::Counter(kDemos, benchmark::Counter::kIsIterationInvariantRate);
}

// Naive: everything rebuilt for each demonstration, as a per-demo implementation would do.
template <class Fit>
void naive_fit(benchmark::State& state) {
  const auto& d = demos();
  const Eigen::VectorXd s = RbfBasis::uniform_phase(kSamples);
  const RbfBasis basis(kKernels, kWidth, 3);
  for (auto _ : state) {
    Eigen::MatrixXd w(basis.size(), kDemos);
    for (int n = 0; n < kDemos; ++n) w.col(n) = Fit(basis, s).fit(d[n]);
    benchmark::DoNotOptimize(w.data());
  }
  state.counters["demos/s"] =
      benchmark::Counter(kDemos, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_FitPositionBatch(benchmark::State& s) { batch_fit<PositionFit>(s); }
void BM_FitPositionNaive(benchmark::State& s) { naive_fit<PositionFit>(s); }
void BM_FitForceBatch(benchmark::State& s) { batch_fit<ForceFit>(s); }
void BM_FitForceNaive(benchmark::State& s) { naive_fit<ForceFit>(s); }
BENCHMARK(BM_FitPositionBatch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitPositionNaive)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitForceBatch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitForceNaive)->Unit(benchmark::kMillisecond);

// 1000 control steps of 10 sub-steps on a fitted 3-D DMP, from reset to reset.
// With `reference`, the DMP of the datasets' force fits (DmpGains::min_jerk_reference): the same
// loop plus the reference term c(s) (g - x0) at every forcing evaluation.
void integrate(benchmark::State& state, Integrator integrator, Forcing forcing,
               bool reference = false) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(kSamples);
  const RbfBasis basis(kKernels, kWidth, 3);
  const Eigen::MatrixXd& demo = demos()[0];
  const DmpGains gains{64.0, 24.0, reference};
  const Dmp dmp(basis, ForceFit(basis, s, gains).fit(demo), gains);
  const Eigen::VectorXd x0 = demo.row(0).transpose(), g = demo.row(kSamples - 1).transpose();
  constexpr double kDuration = 10.0, kDt = 0.01;  // 1000 control steps cover the phase once
  DmpStepper stepper(dmp, x0, g, kDuration, 10, integrator, forcing);
  long allocations = 0;
  for (auto _ : state) {
    const long before = g_allocations.load(std::memory_order_relaxed);
    stepper.reset(x0, g);
    for (int i = 0; i < 1000; ++i) stepper.step(kDt);
    benchmark::DoNotOptimize(stepper.position().data());
    allocations += g_allocations.load(std::memory_order_relaxed) - before;
  }
  if (stepper.distance_to_goal() > 1e-2) state.SkipWithError("rollout did not reach the goal");
  if (allocations != 0) state.SkipWithError("the integration loop allocated");
  state.counters["allocs"] = static_cast<double>(allocations);
  state.counters["substeps/s"] =
      benchmark::Counter(10000, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_IntegrateRk4Table(benchmark::State& s) { integrate(s, Integrator::kRk4, Forcing::kTable); }
void BM_IntegrateRk4Exact(benchmark::State& s) { integrate(s, Integrator::kRk4, Forcing::kExact); }
void BM_IntegrateEulerTable(benchmark::State& s) {
  integrate(s, Integrator::kSemiImplicitEuler, Forcing::kTable);
}
void BM_IntegrateEulerExact(benchmark::State& s) {
  integrate(s, Integrator::kSemiImplicitEuler, Forcing::kExact);
}
void BM_IntegrateRk4TableReference(benchmark::State& s) {
  integrate(s, Integrator::kRk4, Forcing::kTable, true);
}
BENCHMARK(BM_IntegrateRk4Table)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntegrateRk4TableReference)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntegrateRk4Exact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntegrateEulerTable)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_IntegrateEulerExact)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cmpflow::primitives

BENCHMARK_MAIN();
