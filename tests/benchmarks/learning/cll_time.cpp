// The time of learning.EvaluateCLL's work (evaluate_cll) with S importance samples on an
// N-demonstration split at the Table 2 shape (CMP, 96 px, a frozen trunk from an LN; both trained
// for one step on synthetic data: the time does not depend on the weights). Prints one JSON line.
//   cll_time [--samples 100] [--demos 5000] [--threads 1]
#include <unistd.h>
#include <chrono>
#include <cmpflow/learning/learning.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "synthetic.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace cmpflow::learning;
  int samples = 100, demos = 5000, threads = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (v < 1 || (k != "--samples" && k != "--demos" && k != "--threads")) {
      std::cerr << "usage: cll_time [--samples S] [--demos N] [--threads T]\n";
      return 2;
    }
    (k == "--samples" ? samples : k == "--demos" ? demos : threads) = v;
  }
  const fs::path dir = fs::temp_directory_path() / ("cmpflow_cll_time_" + std::to_string(getpid()));
  try {
    const Examples train = bench::synthetic(64, 1, 96), val = bench::synthetic(64, 2, 96);
    TrainOptions o;
    o.epochs = 1;
    o.max_steps = 1;
    o.threads = threads;
    NetConfig ln;
    ln.kind = "ln";
    o.trunk_from = cmpflow::learning::train(ln, train, val, o, dir / "ln").model.path;
    NetConfig cmp;
    cmp.kind = "cmp";
    const auto model = cmpflow::learning::train(cmp, train, val, o, dir / "cmp").model;
    const Examples test = bench::synthetic(demos, 3, 96);
    const auto t0 = std::chrono::steady_clock::now();
    const CllResult r = evaluate_cll(model, test, samples, 11, threads);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "{\"samples\": " << samples << ", \"demos\": " << demos
              << ", \"threads\": " << threads << ", \"seconds\": " << s
              << ", \"cll_per_dim\": " << r.mean_per_dim << "}" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "cll_time: " << e.what() << "\n";
    fs::remove_all(dir);
    return 1;
  }
  fs::remove_all(dir);
  return 0;
}
