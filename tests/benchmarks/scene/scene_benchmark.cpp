// Throughput of dataset generation: scene sampling + rendering + planning one demonstration, per
// second, on 1 thread and on 2 threads in the same run (the ratio survives a noisy machine), for
// both object sets; and the HDF5 write of the result. Bar (issue 4): 5,000 demonstrations in
// under 2 minutes on two cores.
//   scene_benchmark --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <atomic>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/scene/planner.hpp>
#include <cmpflow/scene/random.hpp>
#include <cmpflow/scene/renderer.hpp>
#include <cmpflow/scene/sampler.hpp>
#include <cmpflow/session.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <filesystem>
#include <thread>

namespace {

using namespace cmpflow::scene;

constexpr int kBatch = 200;

const ObjectSet& set_of(int which) {
  static const ObjectSet cubes = load_object_set("cubes");
  static const ObjectSet ycb = load_object_set("ycb");
  return which == 0 ? cubes : ycb;
}

// One demonstration, as the nodes make it.
double one(const ObjectSet& set, std::uint64_t seed) {
  const SamplerConfig scfg;
  const auto s = sample_scene(set, scfg, derive_seed(seed, 0));
  const auto r = render_scene(s.scene, s.task.target_class, RenderConfig(), derive_seed(seed, 1));
  const auto d =
      plan_demonstration(s.scene, s.task.target_class, PlannerConfig(), derive_seed(seed, 2));
  return d.positions(0, 0) + r.image.rgb.data[0];
}

void BM_Demonstrations(benchmark::State& state) {
  const ObjectSet& set = set_of(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  std::uint64_t base = 0;
  for (auto _ : state) {
    std::atomic<int> next{0};
    std::vector<std::thread> pool;
    std::atomic<double> sink{0};
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&] {
        double local = 0;
        for (int i = next++; i < kBatch; i = next++) local += one(set, base + i);
        sink = sink + local;
      });
    }
    for (auto& th : pool) th.join();
    benchmark::DoNotOptimize(sink.load());
    base += kBatch;
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.SetLabel(set.name + ", " + std::to_string(threads) + " thread(s)");
}
BENCHMARK(BM_Demonstrations)
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->ArgNames({"set", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3.0);

// Each stage alone, single thread (where the time goes).
void BM_Stage(benchmark::State& state) {
  const ObjectSet& set = set_of(0);
  const auto s = sample_scene(set, SamplerConfig(), 7);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    ++seed;
    switch (state.range(0)) {
      case 0:
        benchmark::DoNotOptimize(sample_scene(set, SamplerConfig(), seed).scene.objects.size());
        break;
      case 1:
        benchmark::DoNotOptimize(
            render_scene(s.scene, s.task.target_class, RenderConfig(), seed).bbox);
        break;
      case 2:
        benchmark::DoNotOptimize(
            plan_demonstration(s.scene, s.task.target_class, PlannerConfig(), seed).length);
        break;
    }
  }
  state.SetLabel(state.range(0) == 0 ? "sample" : state.range(0) == 1 ? "render" : "plan");
}
BENCHMARK(BM_Stage)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// Writing a dataset of 1,000 demonstrations (128 x 128 images, T = 100, 45 weights per space).
void BM_WriteDataset(benchmark::State& state) {
  using namespace cmpflow::common;
  const ObjectSet& set = set_of(0);
  DatasetContents c;
  c.object_set = set.name;
  for (const auto& k : set.classes) {
    c.class_names.push_back(k.name);
    c.class_labels.push_back(k.label);
  }
  const SamplerConfig scfg;
  c.camera = scfg.workspace.camera();
  c.table = scfg.workspace.table;
  c.start = scfg.workspace.start;
  DatasetSplit s;
  s.name = "train";
  s.phase = Eigen::VectorXd::LinSpaced(100, 0, 1);
  s.weights_position.space = "position";
  s.weights_force.space = "force";
  for (int i = 0; i < 1000; ++i) {
    const auto sc = sample_scene(set, scfg, i);
    const auto r = render_scene(sc.scene, sc.task.target_class, RenderConfig(), i);
    const auto d = plan_demonstration(sc.scene, sc.task.target_class, PlannerConfig(), i);
    s.append(r.image.rgb, r.mask, sc.task.target_class, d.positions, Eigen::VectorXd::Ones(45),
             Eigen::VectorXd::Ones(45), d.goal, r.bbox, sc.scene);
  }
  c.splits.push_back(std::move(s));
  const auto path = std::filesystem::temp_directory_path() /
                    ("cmpflow_bench_" + std::to_string(::getpid()) + ".h5");
  for (auto _ : state) write_dataset(path, c);
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_WriteDataset)->Unit(benchmark::kMillisecond)->Iterations(3);

// The whole pipeline as a graph (sample -> render -> plan -> BuildDataset writing HDF5), 5,000
// demonstrations of cubes, through the framework's executor on 1 and on 2 threads.
void BM_Graph5000(benchmark::State& state) {
  static cmpflow::Session* session = [] {
    auto* s = new cmpflow::Session;
    if (s->registry().find_type("Trajectory") == nullptr) {  // until common registers them
      s->registry().register_in_process("bench-types", [](cmpflow::Registrar& r) {
        r.add_type<cmpflow::common::Trajectory>("Trajectory", "stand-in");
        r.add_type<cmpflow::common::Goal>("Goal", "stand-in");
      });
    }
    return s;
  }();
  if (session->registry().find_node("scene.SampleScenes") == nullptr) {
    state.SkipWithError("scene plugin not found (set CMPFLOW_PLUGIN_PATH=<build>/lib/cmpflow)");
    return;
  }
  const std::string yaml = R"(cmpflow: 1
name: bench-5000
seed: 1
nodes:
  scenes: {type: scene.SampleScenes, params: {objects: cubes, count: 5000}}
  render: {type: scene.Render, inputs: {scene: scenes.scene, task: scenes.task}}
  plan: {type: scene.PlanDemonstration, inputs: {scene: scenes.scene, task: scenes.task}}
  data:
    type: scene.BuildDataset
    inputs: {scene: scenes.scene, task: scenes.task, image: render.image, trajectory: plan.trajectory}
    params: {train: 4000, val: 500, test: 500}
outputs: {dataset: data.dataset}
)";
  const auto graph = session->check_text(yaml);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("cmpflow_bench_graph_" + std::to_string(::getpid()));
  for (auto _ : state) {
    cmpflow::RunOptions o;
    o.threads = static_cast<int>(state.range(0));
    o.run_dir = dir;
    o.use_cache = false;
    const auto r = session->run(graph, o);
    if (!r.ok) state.SkipWithError(r.error.c_str());
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(state.iterations() * 5000);
}
BENCHMARK(BM_Graph5000)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
