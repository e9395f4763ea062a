// Simulation speed of the Baxter world at 240 Hz with 50 solver iterations: one step of the arm
// alone (the baseline), one step with the table and five resting cubes, and whole episodes (IK of a
// 49-waypoint approach, approach, grasp, lift, return; 8.8 simulated seconds) on one and two
// threads. Counters: realtime_factor = simulated seconds per CPU second of the thread (bar: >= 50),
// episodes_per_s (wall, all threads together).
#include <benchmark/benchmark.h>
#include <time.h>

#include "cmpflow/baxter/execute.hpp"

namespace cmpflow::baxter {
namespace {

const RobotModel& model() {
  static const RobotModel m = RobotModel::from_file(default_urdf_path());
  return m;
}

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

ObjectSpec cube(double x, double y) {
  ObjectSpec c;
  c.pose.translation() << x, y, -0.13;
  c.mass = 0.2;
  return c;
}

void BM_StepArmOnly(benchmark::State& state) {
  World w(model());
  w.reset_arm(neutral_pose());
  for (auto _ : state) w.step();
  state.counters["realtime_factor"] =
      benchmark::Counter(w.options().dt, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_StepWithScene(benchmark::State& state) {
  World w(model());
  w.reset_arm(neutral_pose());
  w.add_table({0.65, 0.3, -0.155}, {0.9, 0.9});
  for (int k = 0; k < 5; ++k) w.add_object(cube(0.5 + 0.07 * k, 0.1 + 0.05 * k));
  for (auto _ : state) w.step();
  state.counters["realtime_factor"] =
      benchmark::Counter(w.options().dt, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Episode(benchmark::State& state) {
  EpisodeScene scene;
  scene.objects = {cube(0.70, 0.15), cube(0.55, 0.60), cube(0.45, 0.25), cube(0.62, 0.0)};
  scene.grasp_point = scene.objects[0].pose.translation();
  const Eigen::Vector3d start(0.55, 0.45, 0.10),
      above = scene.grasp_point + Eigen::Vector3d(0, 0, 0.12);
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < 25; ++i) path.push_back(start + (above - start) * i / 24.0);
  for (int i = 1; i < 25; ++i) path.push_back(above + (scene.grasp_point - above) * i / 24.0);
  double simulated = 0.0, cpu = 0.0;
  long episodes = 0;
  for (auto _ : state) {
    const double t0 = cpu_seconds();
    const EpisodeResult r = execute_path(model(), scene, perceive_ground_truth(scene), path);
    cpu += cpu_seconds() - t0;
    if (r.verdict != Verdict::kSuccess) state.SkipWithError(r.reason.c_str());
    simulated += r.simulated_seconds;
    ++episodes;
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(simulated / cpu, benchmark::Counter::kAvgThreads);
  state.counters["episodes_per_s"] =
      benchmark::Counter(static_cast<double>(episodes), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_StepArmOnly)->MinTime(1.0);
BENCHMARK(BM_StepWithScene)->MinTime(1.0);
BENCHMARK(BM_Episode)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_Episode)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime()->Threads(2);

}  // namespace
}  // namespace cmpflow::baxter

BENCHMARK_MAIN();
