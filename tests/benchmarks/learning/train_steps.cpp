// One training of a network kind at a given shape on synthetic data, printed as one JSON line:
// the throughput of the steps (demos_per_s: demonstrations per second of setup + data + forward +
// backward + optimiser, what the Python peers' loops time; the setup -- a frozen trunk's features
// -- is counted, though here it is spread over a few epochs, not a real training's 30), that of
// the whole training (training_demos_per_s: validation and checkpoints too), where the time
// went, and every step's loss. Used by train_vs_peer.sh (the ratio to the Python
// PyTorch peers, A B A B) and by the equivalence check of a change that keeps the maths (the
// first steps' losses of two builds, compare_losses.py).
//   train_steps KIND [--size 96] [--threads 1] [--train 1024] [--val 128] [--epochs 1]
//               [--steps 0] [--trunk] [--no-cache-trunk] [--seed 7] [--profile FILE]
//               [--data-parallel]
//   KIND: cmp (CMP, spatial soft-argmax), cmp-nosas (CMP - SAS), nn, ln. --trunk: as Table 2's
//   cmp and nn models, a frozen trunk from an LN (trained for one step here). --profile: torch's
//   profiler over the training, as a Chrome trace (summarised per op by profile_ops.py).
//   --data-parallel: TrainOptions::data_parallel over the ranks torch.distributed's environment
//   names (`cmpflow launch -n 2 -- train_steps ...`; one process without it); every rank prints
//   its line, with its rank and the all-reduce's time (dp_train.sh).
#include <torch/csrc/autograd/profiler_legacy.h>
#include <unistd.h>
#include <cmpflow/learning/learning.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#ifdef CMPFLOW_TRAIN_STEPS_C10D
#include <cmpflow/c10d/c10d_communicator.hpp>
#endif
#include <cmpflow/comm.hpp>

#include "synthetic.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::learning;

struct Args {
  std::string kind;
  int size = 96, threads = 1, train = 1024, val = 128, epochs = 1, steps = 0;
  bool trunk = false, cache_trunk = true, data_parallel = false;
  std::uint64_t seed = 7;
  std::string profile;
};

int usage() {
  std::cerr << "usage: train_steps cmp|cmp-nosas|nn|ln [--size N] [--threads N] [--train N] "
               "[--val N] [--epochs N] [--steps N] [--trunk] [--no-cache-trunk] [--seed N] "
               "[--data-parallel]\n";
  return 2;
}

bool parse(int argc, char** argv, Args& a) {
  if (argc < 2) return false;
  a.kind = argv[1];
  if (a.kind != "cmp" && a.kind != "cmp-nosas" && a.kind != "nn" && a.kind != "ln") return false;
  for (int i = 2; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--trunk") {
      a.trunk = true;
    } else if (k == "--data-parallel") {
      a.data_parallel = true;
    } else if (k == "--no-cache-trunk") {
      a.cache_trunk = false;
    } else if (k == "--profile" && i + 1 < argc) {
      a.profile = argv[++i];
    } else if (i + 1 < argc) {
      const int v = std::atoi(argv[++i]);
      if (v < 0) return false;
      if (k == "--size")
        a.size = v;
      else if (k == "--threads")
        a.threads = v;
      else if (k == "--train")
        a.train = v;
      else if (k == "--val")
        a.val = v;
      else if (k == "--epochs")
        a.epochs = v;
      else if (k == "--steps")
        a.steps = v;
      else if (k == "--seed")
        a.seed = static_cast<std::uint64_t>(v);
      else
        return false;
    } else {
      return false;
    }
  }
  return a.size >= 8 && a.threads >= 1 && a.train >= 1 && a.val >= 1 && a.epochs >= 1;
}

NetConfig config(const std::string& kind) {
  NetConfig net;
  net.kind = kind == "cmp-nosas" ? "cmp" : kind;
  net.spatial_softmax = kind != "cmp-nosas";
  return net;
}

std::string json(const Args& a, const TrainReport& r, int rank) {
  const TrainPhases& p = r.phases;
  const double steps = p.setup + p.data + p.forward + p.backward + p.all_reduce + p.optimizer;
  const double demos = static_cast<double>(r.examples);
  std::ostringstream s;
  s.precision(9);
  s << "{\"side\": \"cmpflow\", \"kind\": \"" << a.kind << "\", \"size\": " << a.size
    << ", \"threads\": " << a.threads << ", \"trunk\": " << (a.trunk ? "true" : "false")
    << ", \"world_size\": " << r.world_size << ", \"rank\": " << rank << ", \"steps\": " << r.steps
    << ", \"examples\": " << r.examples << ", \"all_reduce_floats\": " << r.all_reduce_floats
    << ", \"demos_per_s\": " << demos / std::max(1e-9, steps)
    << ", \"training_demos_per_s\": " << r.examples_per_second << ", \"seconds\": " << r.seconds
    << ", \"phases\": {\"setup\": " << p.setup << ", \"data\": " << p.data
    << ", \"forward\": " << p.forward << ", \"backward\": " << p.backward
    << ", \"optimizer\": " << p.optimizer << ", \"validation\": " << p.validation
    << ", \"checkpoint\": " << p.checkpoint << ", \"all_reduce\": " << p.all_reduce
    << "}, \"losses\": [";
  for (std::size_t i = 0; i < r.step_losses.size(); ++i) s << (i ? ", " : "") << r.step_losses[i];
  s << "]}";
  return s.str();
}

// --data-parallel: the ranks of the environment (c10d), or one.
std::unique_ptr<cmpflow::Communicator> communicator(const Args& a, int argc, char** argv) {
#ifdef CMPFLOW_TRAIN_STEPS_C10D
  namespace c10d = cmpflow::c10d;
  c10d::ConnectOptions o;
  o.settings = c10d::dist_settings({}, [](const char* n) { return std::getenv(n); });
  if (a.data_parallel && o.settings.distributed) {
    std::string command;
    for (int i = 1; i < argc; ++i) command += std::string(argv[i]) + " ";
    o.identity.graph_hash = "train_steps " + command;
    o.on_lost = [](const std::string& m) { std::cerr << "train_steps: " << m << std::endl; };
    return c10d::C10dCommunicator::connect(o);
  }
#else
  (void)a;
  (void)argc;
  (void)argv;
#endif
  return std::make_unique<cmpflow::LocalCommunicator>();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!parse(argc, argv, a)) return usage();
  const Examples train_set = bench::synthetic(a.train, a.seed, a.size);
  const Examples val_set = bench::synthetic(a.val, a.seed + 1, a.size);
  TrainOptions o;
  o.epochs = a.epochs;
  o.max_steps = a.steps;
  o.threads = a.threads;
  o.seed = a.seed;
  o.cache_trunk = a.cache_trunk;
  try {
    const auto comm = communicator(a, argc, argv);
    const fs::path dir =
        fs::temp_directory_path() / ("cmpflow_train_steps_" + std::to_string(getpid()));
    if (a.trunk) {
      TrainOptions ln = o;
      ln.epochs = 1;
      ln.max_steps = 1;
      o.trunk_from =
          cmpflow::learning::train(config("ln"), train_set, val_set, ln, dir / "ln").model.path;
    }
    std::optional<torch::autograd::profiler::RecordProfile> profiling;
    if (!a.profile.empty()) profiling.emplace(a.profile);
    o.data_parallel = a.data_parallel;
    o.comm = comm.get();
    const TrainReport r =
        cmpflow::learning::train(config(a.kind), train_set, val_set, o, dir / "net");
    profiling.reset();  // writes the trace
    std::cout << json(a, r, comm->rank()) << std::endl;
    fs::remove_all(dir);
    comm->finish();
  } catch (const std::exception& e) {
    std::cerr << "train_steps: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
