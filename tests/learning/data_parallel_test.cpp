// Data-parallel training (TrainOptions::data_parallel, plugins/learning/src/data_parallel.cpp) on
// ranks that are threads of this process: two ranks train the model one rank trains (the same
// steps, the parameters within float rounding), both ranks end with the same model bit for bit,
// uneven shards and a last batch smaller than the world are handled, and a missing communicator
// is a clear error. The same over processes and sockets: tests/dist/dp_cases.sh.
#include <gtest/gtest.h>

#include <barrier>
#include <cmpflow/comm.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/learning/learning.hpp>
#include <cmpflow/learning/networks.hpp>
#include <filesystem>
#include <random>
#include <thread>

#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::learning;

fs::path temp_dir(const std::string& name) {
  const fs::path d = cmpflow::test_support::scratch_dir("data_parallel_test") / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The ranks of one group, each a thread: collectives meet at a barrier; the sum of an all-reduce
// is taken in rank order by every rank (so every rank gets the same bits, as Gloo's ring gives).
struct Group {
  explicit Group(int n) : size(n), sync(n), floats(n), bytes(n) {}
  int size;
  std::barrier<> sync;
  std::vector<std::vector<float>> floats;
  std::vector<cmpflow::Bytes> bytes;
};

class ThreadCommunicator final : public cmpflow::Communicator {
 public:
  ThreadCommunicator(Group& g, int rank) : g_(g), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return g_.size; }
  std::string describe() const override {
    return "rank " + std::to_string(rank_) + " of " + std::to_string(g_.size) + " (thread)";
  }
  void barrier() override { g_.sync.arrive_and_wait(); }
  void broadcast(cmpflow::Bytes& bytes, int root) override {
    if (rank_ == root) g_.bytes[root] = bytes;
    g_.sync.arrive_and_wait();
    bytes = g_.bytes[root];
    g_.sync.arrive_and_wait();
  }
  std::vector<cmpflow::Bytes> all_gather(const cmpflow::Bytes& mine) override {
    g_.bytes[rank_] = mine;
    g_.sync.arrive_and_wait();
    auto all = g_.bytes;
    g_.sync.arrive_and_wait();
    return all;
  }
  void all_reduce_sum(std::span<float> data) override {
    g_.floats[rank_].assign(data.begin(), data.end());
    g_.sync.arrive_and_wait();
    for (std::size_t i = 0; i < data.size(); ++i) {
      float s = g_.floats[0][i];
      for (int r = 1; r < g_.size; ++r) s += g_.floats[r][i];
      data[i] = s;
    }
    g_.sync.arrive_and_wait();
  }
  void send(std::span<const std::uint8_t>, int, std::uint32_t) override {
    throw cmpflow::CommError("no point-to-point here");
  }
  cmpflow::Bytes recv(int, std::uint32_t, std::size_t) override {
    throw cmpflow::CommError("no point-to-point here");
  }
  void set_current_activity(const std::string&) override {}
  void abort(const std::string&) noexcept override {}
  void finish() override {}

 private:
  Group& g_;
  int rank_;
};

// Random 16×16 images, two tasks, w = a function of the task plus noise: a CMP has something to
// fit, and every layer (the convolutions too) gets a gradient.
Examples toy(int n, std::uint64_t seed) {
  Examples e;
  e.width = e.height = e.source_width = e.source_height = 16;
  e.num_classes = 2;
  std::mt19937_64 rng(seed);
  e.images.resize(static_cast<std::size_t>(n) * 16 * 16 * 3);
  for (auto& p : e.images) p = static_cast<std::uint8_t>(rng() % 256);
  e.masks.assign(static_cast<std::size_t>(n) * 16 * 16, 0);
  e.weights.resize(n, 3);
  e.goals = Eigen::MatrixXd::Zero(n, 3);
  e.boxes = Eigen::MatrixXd::Zero(n, 4);
  std::normal_distribution<float> noise(0.0f, 0.3f);
  for (int i = 0; i < n; ++i) {
    const int t = static_cast<int>(rng() % 2);
    e.tasks.push_back(t);
    for (int d = 0; d < 3; ++d) e.weights(i, d) = (t ? 1.0f : -1.0f) * (d + 1) + noise(rng);
  }
  e.basis = {{"space", "position"}};
  return e;
}

NetConfig tiny() {
  NetConfig c;
  c.kind = "cmp";
  c.channels = 8;
  c.hidden = 16;
  c.latent = 2;
  return c;
}

// 37 demonstrations in batches of 16: 16, 16, 5 (shards 8/8 and 2/3); batch 1 on 2 ranks leaves
// one rank an empty shard at every step.
TrainOptions options(int batch) {
  TrainOptions o;
  o.epochs = 3;
  o.patience = 3;
  o.batch = batch;
  o.lr = 1e-3;  // the default; at 3e-3 this toy is chaotic (docs/learning.md)
  o.seed = 11;
  o.threads = 1;
  o.gsnn_weight = 0.5;  // the prior's noise stream too
  o.val_samples = 3;
  o.data_parallel = true;
  return o;
}

using Tensors = std::vector<std::pair<std::string, torch::Tensor>>;

Tensors tensors(const fs::path& checkpoint) {
  Network n = load_checkpoint(checkpoint);
  Tensors out;
  for (const auto& p : n.module().named_parameters()) out.emplace_back(p.key(), p.value().detach());
  for (const auto& b : n.module().named_buffers()) out.emplace_back(b.key(), b.value().detach());
  return out;
}

struct Ranks {
  std::vector<TrainReport> ranks;
};

Ranks train_on(int world, int batch, const std::string& name) {
  const Examples train = toy(37, 1), val = toy(12, 2);
  Group g(world);
  Ranks run;
  run.ranks.resize(world);
  std::vector<std::thread> threads;
  std::vector<std::string> errors(world);
  for (int r = 0; r < world; ++r) {
    threads.emplace_back([&, r] {
      ThreadCommunicator comm(g, r);
      TrainOptions o = options(batch);
      o.comm = &comm;
      try {
        run.ranks[r] = cmpflow::learning::train(tiny(), train, val, o,
                                                temp_dir(name + "_rank" + std::to_string(r)));
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int r = 0; r < world; ++r) EXPECT_EQ(errors[r], "") << "rank " << r;
  return run;
}

// The largest max |a - b| / max |a| over the tensors, and its tensor's name.
std::pair<double, std::string> max_relative_difference(const Tensors& a, const Tensors& b) {
  std::pair<double, std::string> worst{0.0, ""};
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double scale = std::max(a[i].second.abs().max().item<double>(), 1e-12);
    const double d = (a[i].second - b[i].second).abs().max().item<double>() / scale;
    if (d > worst.first) worst = {d, a[i].first};
  }
  return worst;
}

TEST(DataParallel, TwoRanksTrainTheModelOfOneRank) {
  const Ranks one = train_on(1, 16, "one"), two = train_on(2, 16, "two");
  ASSERT_EQ(two.ranks.size(), 2u);
  const TrainReport& a = one.ranks[0];
  const TrainReport& b = two.ranks[0];
  EXPECT_EQ(a.world_size, 1);
  EXPECT_EQ(b.world_size, 2);
  EXPECT_EQ(a.steps, 9);  // 3 epochs of 3 batches
  EXPECT_EQ(b.steps, a.steps);
  ASSERT_EQ(b.curve.size(), a.curve.size());
  EXPECT_EQ(b.best_epoch, a.best_epoch);
  for (std::size_t i = 0; i < a.step_losses.size(); ++i) {
    EXPECT_NEAR(b.step_losses[i], a.step_losses[i], 1e-4 * std::abs(a.step_losses[i]))
        << "step " << i + 1;
  }
  const auto ta = tensors(a.model.path), tb = tensors(b.model.path);
  ASSERT_EQ(ta.size(), tb.size());
  const auto [worst, name] = max_relative_difference(ta, tb);
  // The tolerance of docs/learning.md, "Data-parallel training": 1e-3 of each tensor's largest
  // magnitude (measured here: 4e-4 in conv4.bias, a bias the soft-argmax ignores, whose gradient is
  // rounding noise that Adam turns into steps; about 1e-6 in every other tensor).
  EXPECT_LT(worst, 1e-3) << name;
  // Rank 1's model is rank 0's, bit for bit.
  const auto t1 = tensors(two.ranks[1].model.path);
  for (std::size_t i = 0; i < tb.size(); ++i) {
    EXPECT_TRUE(torch::equal(tb[i].second, t1[i].second)) << tb[i].first;
  }
}

TEST(DataParallel, AnEmptyShardStillSteps) {
  const Ranks two = train_on(2, 1, "empty");  // one row per batch: rank 1's shard is always empty
  ASSERT_EQ(two.ranks.size(), 2u);
  EXPECT_EQ(two.ranks[0].steps, 3 * 37);
  const auto t0 = tensors(two.ranks[0].model.path), t1 = tensors(two.ranks[1].model.path);
  for (std::size_t i = 0; i < t0.size(); ++i) {
    EXPECT_TRUE(torch::equal(t0[i].second, t1[i].second)) << t0[i].first;
  }
}

TEST(DataParallel, NeedsACommunicator) {
  const Examples train = toy(8, 1), val = toy(4, 2);
  TrainOptions o = options(4);
  try {
    cmpflow::learning::train(tiny(), train, val, o, temp_dir("no_comm"));
    FAIL() << "trained without a communicator";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("data-parallel training needs a communicator"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
