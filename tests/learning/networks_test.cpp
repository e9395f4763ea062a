// The networks' building blocks: spatial soft-argmax on synthetic maps, the importance-sampled
// CLL against a closed form, checkpoint round trips and the errors of bad checkpoints.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cmpflow/error.hpp>
#include <cmpflow/learning/networks.hpp>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::learning;

fs::path temp_dir() {
  const fs::path d = cmpflow::test_support::scratch_dir("networks_test");
  fs::create_directories(d);
  return d;
}

template <class F>
void expect_error(F f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << fragment << "'";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

// A peak of height 30 at (row, col): the soft-argmax is the peak's grid coordinate.
void check_peak(int h, int w, int row, int col) {
  SpatialSoftArgmax sas(1.0, false);
  auto map = torch::zeros({1, 2, h, w});
  map.index_put_({0, 0, row, col}, 30.0);
  map.index_put_({0, 1, h - 1 - row, w - 1 - col}, 30.0);
  const auto out = sas->forward(map);
  ASSERT_EQ(out.sizes().vec(), (std::vector<std::int64_t>{1, 2, 2}));
  const double x = -1.0 + 2.0 * col / (w - 1), y = -1.0 + 2.0 * row / (h - 1);
  EXPECT_NEAR(out[0][0][0].item<double>(), x, 1e-4) << h << "x" << w;
  EXPECT_NEAR(out[0][0][1].item<double>(), y, 1e-4) << h << "x" << w;
  EXPECT_NEAR(out[0][1][0].item<double>(), -x, 1e-4);
  EXPECT_NEAR(out[0][1][1].item<double>(), -y, 1e-4);
}

TEST(SpatialSoftArgmax, FindsThePeakOnSquareAndNonSquareMaps) {
  check_peak(16, 16, 3, 11);
  check_peak(12, 20, 2, 17);  // wider than high: x runs over the width
  check_peak(20, 12, 17, 2);  // higher than wide
  check_peak(9, 31, 8, 0);
}

TEST(SpatialSoftArgmax, FlatMapGivesTheCentreAndTemperatureSharpens) {
  SpatialSoftArgmax sas(1.0, true);
  const auto centre = sas->forward(torch::zeros({1, 1, 7, 10}));
  EXPECT_NEAR(centre.abs().max().item<double>(), 0.0, 1e-6);
  // Two peaks of different height: the hotter one wins more as the temperature falls.
  auto map = torch::zeros({1, 1, 5, 5});
  map.index_put_({0, 0, 0, 0}, 2.0);
  map.index_put_({0, 0, 4, 4}, 1.0);
  SpatialSoftArgmax hot(1.0, false), cold(0.05, false);
  EXPECT_GT(hot->forward(map)[0][0][0].item<double>(), cold->forward(map)[0][0][0].item<double>());
  EXPECT_NEAR(cold->forward(map)[0][0][0].item<double>(), -1.0, 1e-3);
  // The temperature is a parameter that receives a gradient.
  auto x = torch::randn({2, 3, 6, 8});
  sas->forward(x).pow(2).sum().backward();
  ASSERT_EQ(sas->parameters().size(), 1u);
  EXPECT_TRUE(sas->parameters()[0].grad().defined());
}

NetConfig small_config(const std::string& kind) {
  NetConfig c;
  c.kind = kind;
  c.width = 24;
  c.height = 16;
  c.channels = 8;
  c.hidden = 16;
  c.latent = 2;
  c.num_classes = 3;
  c.weight_dim = kind == "ln" ? 0 : 2;
  return c;
}

// A CMP whose marginal is known: context ignored, prior N(0, I), decoder mean A z + b with
// σ = 0.5, so w_norm ~ N(b, A Aᵀ + σ² I); w = std ⊙ w_norm + mean. The proposal q is a wider
// Gaussian off-centre (q ≠ p, so every term of the estimator counts).
TEST(Cll, ImportanceSamplingMatchesTheClosedForm) {
  NetConfig c = small_config("cmp");
  c.learned_prior = false;
  torch::manual_seed(3);
  CmpNet net(c);
  torch::NoGradGuard g;
  const int h = c.hidden, l = c.latent;
  for (auto& p : net->parameters()) p.zero_();
  net->enc2->bias.copy_(torch::tensor({0.3f, -0.2f, std::log(2.0f), std::log(1.5f)}));
  const float offset = 10.0f;  // ReLU(z + 10) = z + 10 for |z| < 10
  for (int i = 0; i < l; ++i) {
    net->dec1->weight.index_put_({i, h + i}, 1.0);
    net->dec1->bias.index_put_({i}, offset);
    net->dec2->weight.index_put_({i, i}, 1.0);
  }
  const auto a = torch::tensor({{1.0f, 0.5f}, {-0.3f, 0.8f}});
  const auto b = torch::tensor({0.2f, -0.4f});
  net->dec3->weight.slice(1, 0, l).copy_(a);
  net->dec3->bias.copy_(b - offset * a.sum(1));
  net->dec_log_sigma.fill_(std::log(0.5));
  net->w_mean.copy_(torch::tensor({1.0f, -2.0f}));
  net->w_std.copy_(torch::tensor({2.0f, 0.5f}));

  const auto w = torch::tensor({{1.5f, -2.1f}, {-1.0f, -1.5f}, {2.5f, -2.2f}});
  const auto w_norm = (w - net->w_mean) / net->w_std;
  const auto h_ctx = net->embed(torch::zeros({3, 3, 16, 24}), torch::zeros({3, 3}));
  auto gen = at::detail::createCPUGenerator(5);
  const auto est = cmp_log_likelihood(net, h_ctx, w_norm, 100000, gen) - log_std_sum(net->w_std);

  // Closed form: log N(w; std ⊙ b + mean, diag(std) (A Aᵀ + σ² I) diag(std)).
  const auto cov_n = a.matmul(a.t()) + 0.25 * torch::eye(2);
  const auto s = torch::diag(net->w_std);
  const auto cov = s.matmul(cov_n).matmul(s).to(torch::kFloat64);
  const auto mu = (net->w_std * b + net->w_mean).to(torch::kFloat64);
  for (int i = 0; i < 3; ++i) {
    const auto d = (w[i].to(torch::kFloat64) - mu).unsqueeze(1);
    const double quad = d.t().matmul(torch::inverse(cov)).matmul(d).item<double>();
    const double exact =
        -0.5 * (quad + std::log(torch::det(cov).item<double>()) + 2.0 * std::log(2.0 * M_PI));
    EXPECT_NEAR(est[i].item<double>(), exact, 0.03) << "demonstration " << i;
  }
}

TEST(Densities, GaussianAndKl) {
  const auto x = torch::tensor({{0.5f, -1.0f}});
  const auto m = torch::tensor({{0.0f, 0.0f}});
  const auto lv = torch::tensor({{0.0f, std::log(4.0f)}});
  const double expected =
      -0.5 * (0.25 + std::log(2 * M_PI)) - 0.5 * (0.25 + std::log(4.0) + std::log(2 * M_PI));
  EXPECT_NEAR(gaussian_log_density(x, m, lv).item<double>(), expected, 1e-5);
  const Gaussian q{torch::tensor({{1.0f}}), torch::tensor({{0.0f}})};
  const Gaussian p{torch::tensor({{0.0f}}), torch::tensor({{std::log(2.0f)}})};
  // KL(N(1, 1) || N(0, 2)) = 0.5 (log 2 + (1 + 1) / 2 - 1)
  EXPECT_NEAR(gaussian_kl(q, p).item<double>(), 0.5 * std::log(2.0), 1e-5);
}

Network trained_like(const std::string& kind, int seed) {
  return make_network(small_config(kind), seed);
}

std::vector<torch::Tensor> parameters_of(Network& n) {
  std::vector<torch::Tensor> out;
  for (const auto& p : n.module().parameters()) out.push_back(p.detach().clone());
  return out;
}

bool same_parameters(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!torch::equal(a[i], b[i])) return false;
  }
  return true;
}

// A training builds its network while other nodes load checkpoints (which build networks too,
// then overwrite them): the seeded network stays the seed's, whatever runs beside it. Before
// every build took the generator's lock, a load on another thread drew from the generator between
// a training's seeding and its layers' draws (a resumed run's model differed from a clean run's).
TEST(Networks, ASeededNetworkIsTheSameWhileOtherThreadsLoadCheckpoints) {
  const fs::path p = temp_dir() / "concurrent.pt";
  {
    Network saved = make_network(small_config("ln"), 5);
    save_checkpoint(p, saved, {});
  }
  const NetConfig cfg = small_config("cmp");
  Network reference = make_network(cfg, 42);
  const auto expected = parameters_of(reference);
  Network other = make_network(cfg, 43);
  ASSERT_FALSE(same_parameters(expected, parameters_of(other)));  // the seed matters
  std::atomic<bool> stop{false};
  std::thread loader([&] {
    while (!stop) (void)load_checkpoint(p);
  });
  std::thread builder([&] {  // another training starting, from its own seed
    while (!stop) (void)make_network(small_config("nn"), 7);
  });
  int differing = 0;
  for (int i = 0; i < 60; ++i) {
    Network n = make_network(cfg, 42);
    if (!same_parameters(expected, parameters_of(n))) ++differing;
  }
  stop = true;
  loader.join();
  builder.join();
  EXPECT_EQ(differing, 0) << "of 60 networks built while other threads built networks";
}

torch::Tensor outputs(Network& n) {
  torch::manual_seed(0);
  const auto x = torch::rand({4, 3, 16, 24}) - 0.5;
  const auto t = torch::one_hot(torch::tensor({0, 1, 2, 1}), 3).to(torch::kFloat32);
  torch::NoGradGuard g;
  n.module().eval();
  if (n.cmp) {
    const auto h = n.cmp->embed(x, t);
    const auto p = n.cmp->prior(h);
    return torch::cat({n.cmp->decode(h, p.mean), n.cmp->posterior(h, torch::ones({4, 2})).mean}, 1);
  }
  if (n.nn) return n.nn->forward(x, t);
  return n.ln->forward(x, t).flatten(1);
}

TEST(Checkpoint, SaveThenLoadGivesIdenticalOutputs) {
  for (const std::string kind : {"cmp", "nn", "ln"}) {
    Network a = trained_like(kind, 11);
    const fs::path p = temp_dir() / (kind + ".pt");
    std::map<std::string, std::string> meta{{"grasp_height", "0.1,0.2,0.3"}, {"note", "x"}};
    save_checkpoint(p, a, meta);
    std::map<std::string, std::string> read;
    Network b = load_checkpoint(p, &read);
    EXPECT_EQ(read.at("note"), "x");
    EXPECT_EQ(read.at("kind"), kind);
    EXPECT_TRUE(torch::equal(outputs(a), outputs(b))) << kind;
    Network c = trained_like(kind, 12);  // another init: outputs differ (the test can fail)
    EXPECT_FALSE(torch::equal(outputs(a), outputs(c))) << kind;
  }
}

TEST(Checkpoint, BadFilesAreClearErrors) {
  const fs::path dir = temp_dir();
  Network a = trained_like("cmp", 1);
  const fs::path good = dir / "good.pt";
  save_checkpoint(good, a, {});
  expect_error([&] { load_checkpoint(dir / "missing.pt"); }, "does not exist");
  {  // truncated
    std::ifstream in(good, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream out(dir / "truncated.pt", std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  expect_error([&] { load_checkpoint(dir / "truncated.pt"); }, "truncated or not a torch archive");
  {
    std::ofstream out(dir / "text.pt");
    out << "not a checkpoint\n";
  }
  expect_error([&] { load_checkpoint(dir / "text.pt"); }, "truncated or not a torch archive");
  {  // a torch archive, but not ours
    torch::serialize::OutputArchive ar;
    ar.write("x", torch::ones({2}));
    ar.save_to((dir / "foreign.pt").string());
  }
  expect_error([&] { load_checkpoint(dir / "foreign.pt"); }, "not a cmpflow learning checkpoint");
  {  // another version
    torch::serialize::OutputArchive ar;
    ar.write("format", c10::IValue(std::string(kCheckpointFormat)));
    ar.write("version", c10::IValue(static_cast<std::int64_t>(kCheckpointVersion + 1)));
    ar.save_to((dir / "v2.pt").string());
  }
  expect_error([&] { load_checkpoint(dir / "v2.pt"); },
               "has checkpoint version " + std::to_string(kCheckpointVersion + 1) +
                   ", this build reads version " + std::to_string(kCheckpointVersion));
  {  // tensors of another shape than the config says: latent 3 written under a latent-2 config
    NetConfig c3 = small_config("cmp");
    c3.latent = 3;
    Network n3 = make_network(c3, 3);
    n3.config = small_config("cmp");
    save_checkpoint(dir / "shape.pt", n3, {});
  }
  expect_error([&] { load_checkpoint(dir / "shape.pt"); },
               "has shape [6x16], its config implies [4x16]");
}

}  // namespace

namespace {

// The convolution of the features with the one-hot tiled in, as the networks computed it before
// task_conv: the reference.
torch::Tensor tiled_conv(torch::nn::Conv2d& conv, const torch::Tensor& f,
                         const torch::Tensor& onehot) {
  const auto t = onehot.unsqueeze(-1).unsqueeze(-1).expand({-1, -1, f.size(2), f.size(3)});
  return conv->forward(torch::cat({f, t}, 1).contiguous());
}

}  // namespace

// task_conv splits the task's maps off the convolution: the same outputs and the same gradients
// of the kernel, the bias and the features as convolving the concatenation (borders included,
// where the zero padding cuts the task's constant maps), channels-last or not.
TEST(TaskConv, EqualsTheConvolutionOfTheTiledOneHot) {
  torch::manual_seed(3);
  const int c = 8, k = 5;
  torch::nn::Conv2d conv(torch::nn::Conv2dOptions(c + k, 6, 3).padding(1));
  for (const bool channels_last : {false, true}) {
    auto f = torch::randn({4, c, 7, 9});
    if (channels_last) f = f.contiguous(at::MemoryFormat::ChannelsLast);
    f.set_requires_grad(true);
    const auto onehot =
        torch::one_hot(torch::tensor({0, 4, 2, 2}, torch::kInt64), k).to(torch::kFloat32);
    const auto g = torch::randn({4, 6, 7, 9});

    const auto want = tiled_conv(conv, f, onehot);
    (want * g).sum().backward();
    const auto want_dw = conv->weight.grad().clone(), want_db = conv->bias.grad().clone();
    const auto want_df = f.grad().clone();
    conv->zero_grad();
    f.mutable_grad().zero_();

    const auto got = task_conv(conv, f, onehot);
    (got * g).sum().backward();
    EXPECT_EQ(got.sizes(), want.sizes());
    EXPECT_TRUE(torch::allclose(got, want, 1e-5, 1e-5)) << channels_last;
    EXPECT_TRUE(torch::allclose(conv->weight.grad(), want_dw, 1e-4, 1e-4)) << channels_last;
    EXPECT_TRUE(torch::allclose(conv->bias.grad(), want_db, 1e-4, 1e-4)) << channels_last;
    EXPECT_TRUE(torch::allclose(f.grad(), want_df, 1e-5, 1e-5)) << channels_last;
    // The task's part is there: another task gives other outputs.
    const auto other =
        torch::one_hot(torch::tensor({1, 3, 0, 4}, torch::kInt64), k).to(torch::kFloat32);
    EXPECT_FALSE(torch::allclose(task_conv(conv, f, other), got, 1e-3, 1e-3));
    conv->zero_grad();
  }
}

// The image batch: N×3×H×W floats in [-0.5, 0.5], contiguous (NCHW), the same values as the
// bytes (pixel (y, x), channel c of image i = data.images[((i·H + y)·W + x)·3 + c] / 255 - 0.5).
TEST(ImageBatch, FloatsOfTheBytes) {
  Examples e;
  e.width = 5;
  e.height = 3;
  e.num_classes = 1;
  e.images.resize(4 * 5 * 3 * 3);
  for (std::size_t i = 0; i < e.images.size(); ++i) e.images[i] = static_cast<std::uint8_t>(i * 7);
  e.tasks.assign(4, 0);
  const auto b = image_batch(e, torch::tensor({2, 0}, torch::kInt64));
  ASSERT_EQ(b.sizes().vec(), (std::vector<std::int64_t>{2, 3, 3, 5}));
  EXPECT_TRUE(b.is_contiguous());
  const auto a = b.accessor<float, 4>();
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      for (int c = 0; c < 3; ++c) {
        const auto byte = e.images[((2 * 3 + y) * 5 + x) * 3 + c];
        EXPECT_FLOAT_EQ(a[0][c][y][x], byte / 255.0f - 0.5f);
      }
    }
  }
}
