// Training through the public, torch-free API: a CVAE learns both modes of a bimodal conditional
// distribution where NN lands between them; LN finds a target; training is repeatable; NaNs,
// SIGINT and bad models are handled.
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/error.hpp>
#include <cmpflow/learning/learning.hpp>
#include <cstdio>
#include <filesystem>
#include <random>

#include "synthetic.hpp"

#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::learning;

fs::path temp_dir(const std::string& name) {
  const fs::path d = cmpflow::test_support::scratch_dir("training_test") / name;
  fs::create_directories(d);
  return d;
}

// Flat grey 16×16 images, two tasks; w0 = ±2 by task, w1 = ±1.5 by a fair coin (the mode).
Examples bimodal(int n, std::uint64_t seed) {
  Examples e;
  e.width = e.height = e.source_width = e.source_height = 16;
  e.num_classes = 2;
  e.images.assign(static_cast<std::size_t>(n) * 16 * 16 * 3, 128);
  e.masks.assign(static_cast<std::size_t>(n) * 16 * 16, 0);
  e.weights.resize(n, 2);
  e.goals = Eigen::MatrixXd::Zero(n, 3);
  e.boxes = Eigen::MatrixXd::Zero(n, 4);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.1f);
  for (int i = 0; i < n; ++i) {
    const int t = static_cast<int>(rng() % 2);
    e.tasks.push_back(t);
    e.weights(i, 0) = (t ? 2.0f : -2.0f) + noise(rng);
    e.weights(i, 1) = ((rng() % 2) ? 1.5f : -1.5f) + noise(rng);
  }
  e.basis = {{"space", "position"}};
  return e;
}

NetConfig tiny(const std::string& kind) {
  NetConfig c;
  c.kind = kind;
  c.channels = 8;
  c.hidden = 32;
  c.latent = 2;
  // The toys' images are flat grey: the task is all the context, so it enters the MLP alone
  // (late), as these tests were calibrated; the graphs' tests run the default, early fusion.
  c.task_fusion = "late";
  return c;
}

TrainOptions quick(int epochs, double lr = 3e-3) {
  TrainOptions o;
  o.epochs = epochs;
  o.patience = epochs;
  o.lr = lr;
  o.batch = 64;
  o.seed = 7;
  o.threads = 1;
  return o;
}

// The toy of docs/learning.md, "Posterior collapse": the context (the task) sets w0, a fair coin
// sets w1, so p(w1 | c, t) has two modes the CVAE must carry in z. Samples from the prior land
// near both modes while NN lands between them, and CMP's CLL beats NN's.
TEST(Training, CvaeLearnsBothModesWhileNnAveragesThem) {
  const Examples train = bimodal(512, 1), val = bimodal(128, 2);
  const TrainReport cmp =
      cmpflow::learning::train(tiny("cmp"), train, val, quick(30), temp_dir("cmp"));
  const TrainReport nn =
      cmpflow::learning::train(tiny("nn"), train, val, quick(30), temp_dir("nn"));
  const auto pc = Predictor::load(cmp.model, "cmp");
  const auto pn = Predictor::load(nn.model, "nn");
  const cv::Mat grey(16, 16, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int task : {0, 1}) {
    const Eigen::MatrixXd s = pc->sample({grey}, {task}, 400, false, 3);
    int up = 0, down = 0, on_w0 = 0;
    for (int i = 0; i < s.rows(); ++i) {
      up += std::abs(s(i, 1) - 1.5) < 0.6;
      down += std::abs(s(i, 1) + 1.5) < 0.6;
      on_w0 += std::abs(s(i, 0) - (task ? 2.0 : -2.0)) < 0.6;
    }
    std::printf("task %d: %d of 400 samples near w1 = +1.5, %d near -1.5, %d near w0\n", task, up,
                down, on_w0);
    EXPECT_GT(up, 120) << "task " << task << ": samples near +1.5";
    EXPECT_GT(down, 120) << "task " << task << ": samples near -1.5";
    EXPECT_GT(up + down, 300) << "task " << task << ": most samples on a mode, not between";
    EXPECT_GT(on_w0, 380) << "task " << task << ": w0 follows the task";
    const Eigen::MatrixXd p = pn->sample({grey}, {task}, 1, true, 0);
    EXPECT_LT(std::abs(p(0, 1)), 0.5) << "NN lands between the modes";
    EXPECT_NEAR(p(0, 0), task ? 2.0 : -2.0, 0.3);
  }
  // Both modes are likely under CMP; NN's one wide Gaussian is not. The ideal gap is about
  // 2 nats per demonstration (NN: -0.95; two Gaussians of σ 0.1: +1.07).
  const CllResult lc = evaluate_cll(cmp.model, val, 100, 1);
  const CllResult ln = evaluate_cll(nn.model, val, 1, 1);
  std::printf(
      "CLL per demonstration: CMP %.3f +- %.3f, NN %.3f +- %.3f; CMP KL %.3f nats per w "
      "dimension (last epoch)\n",
      lc.mean, lc.stderr_, ln.mean, ln.stderr_, cmp.curve.back().train_kl);
  EXPECT_GT(lc.mean, ln.mean + 0.8) << lc.mean << " vs " << ln.mean;
  EXPECT_GT(cmp.curve.back().train_kl, 0.2) << "the KL did not collapse";
  EXPECT_EQ(lc.per_demo.size(), 128u);
  EXPECT_GT(lc.stderr_, 0.0);
  EXPECT_TRUE(fs::exists(temp_dir("cmp") / "curves.csv"));
  EXPECT_TRUE(fs::exists(temp_dir("cmp") / "curves.png"));
  EXPECT_EQ(static_cast<int>(cmp.curve.size()), 30);
}

TEST(Training, SameSeedSameModelOtherSeedOtherModel) {
  const Examples train = bimodal(128, 1), val = bimodal(32, 2);
  const cv::Mat grey(16, 16, CV_8UC3, cv::Scalar(128, 128, 128));
  auto run = [&](std::uint64_t seed, const std::string& dir) {
    TrainOptions o = quick(2);
    o.seed = seed;
    const TrainReport r = cmpflow::learning::train(tiny("cmp"), train, val, o, temp_dir(dir));
    return std::make_pair(r.curve.back().train_loss,
                          Predictor::load(r.model)->sample({grey}, {1}, 4, false, 9));
  };
  const auto a = run(5, "a"), b = run(5, "b"), c = run(6, "c");
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, c.first);
}

// lr_drop: on a plateau of lr_patience epochs (counted from the best epoch or the last drop) the
// learning rate is multiplied by lr_drop. At lr 1e-30 the float weights cannot change, so every
// epoch after the first is on the plateau: with lr_patience 2 the drops come at epochs 3 and 5.
TEST(Training, LearningRateDropsOnAPlateau) {
  const Examples train = bimodal(128, 1), val = bimodal(32, 2);
  TrainOptions o = quick(6, 1e-30);
  o.lr_drop = 0.5;
  o.lr_patience = 2;
  std::vector<std::string> drops;
  int epoch = 0;
  TrainCallbacks cb;
  cb.progress = [&](double done, double, const std::string&) { epoch = static_cast<int>(done); };
  cb.log = [&](const std::string& m) {
    if (m.rfind("learning rate now", 0) == 0) drops.push_back(std::to_string(epoch) + ": " + m);
  };
  const TrainReport r = cmpflow::learning::train(tiny("nn"), train, val, o, temp_dir("drop"), cb);
  EXPECT_EQ(r.best_epoch, 1);
  ASSERT_EQ(drops.size(), 2u);
  EXPECT_EQ(drops[0], "3: learning rate now 5e-31 (no better validation score for 2 epochs)");
  EXPECT_EQ(drops[1], "5: learning rate now 2.5e-31 (no better validation score for 2 epochs)");
  // Off by default: the same run without it logs no drop.
  drops.clear();
  o.lr_drop = 1.0;
  cmpflow::learning::train(tiny("nn"), train, val, o, temp_dir("nodrop"), cb);
  EXPECT_TRUE(drops.empty());
}

TEST(Training, NonFiniteLossNamesEpochAndStep) {
  Examples train = bimodal(128, 1);
  const Examples val = bimodal(32, 2);
  train.weights(5, 1) = std::numeric_limits<float>::quiet_NaN();
  try {
    cmpflow::learning::train(tiny("nn"), train, val, quick(2), temp_dir("nan"));
    ADD_FAILURE() << "no error";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("the loss became nan at epoch 1, step 1 of 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(Training, StopKeepsTheBestCheckpoint) {
  const Examples train = bimodal(128, 1), val = bimodal(32, 2);
  TrainCallbacks cb;
  int epochs = 0;
  // A report when the epochs start (done = 0: the pace of the progress line starts there), then
  // one per epoch; the remaining time is the progress line's, not the message's.
  cb.progress = [&](double done, double total, const std::string& m) {
    EXPECT_EQ(total, 50);
    EXPECT_EQ(m.rfind("epoch ", 0), 0u) << m;
    EXPECT_EQ(m.find("left"), std::string::npos) << m;
    if (done >= 1) ++epochs;
  };
  cb.stop = [&] { return epochs >= 2; };
  EXPECT_THROW(cmpflow::learning::train(tiny("cmp"), train, val, quick(50), temp_dir("stop"), cb),
               cmpflow::Cancelled);
  EXPECT_EQ(epochs, 2);
  cmpflow::common::Model m;
  m.path = temp_dir("stop") / "model.pt";
  m.kind = "cmp";
  m.format_version = kCheckpointVersion;
  NetConfig c = tiny("cmp");
  c.width = c.height = 16;
  c.num_classes = 2;
  c.weight_dim = 2;
  m.config = c.to_map();
  EXPECT_NO_THROW(Predictor::load(m, "cmp"));
}

TEST(Training, LocalizationNetworkFindsTheTarget) {
  const auto camera = learning_test::test_camera(48);
  const Examples train =
      make_examples(learning_test::synthetic_split("train", 256, 48, 3, 1), camera, 3, 48, "");
  const Examples val =
      make_examples(learning_test::synthetic_split("val", 64, 48, 3, 2), camera, 3, 48, "");
  NetConfig c;
  c.kind = "ln";
  c.channels = 16;
  TrainOptions o = quick(40, 3e-3);
  o.batch = 32;
  const TrainReport r = cmpflow::learning::train(c, train, val, o, temp_dir("ln"));
  const LocalizationResult e = evaluate_localization(r.model, val);
  EXPECT_LT(e.mean_px, 2.5) << "mean error " << e.mean_px << " px";
  EXPECT_LT(e.mean_cm, 2.0);
  // Through the Predictor: one image, its camera, the goal in the base frame.
  const auto split = learning_test::synthetic_split("one", 1, 48, 3, 99);
  const auto p = Predictor::load(r.model, "ln");
  const Eigen::Vector3d g = p->localize(split.image(0), camera, split.tasks[0]);
  EXPECT_LT((g - split.goals.row(0).transpose()).norm(), 0.06);  // ~3 px at 1.8 cm/px
  EXPECT_NEAR(g.z(), learning_test::kGraspHeight, 1e-9);
  // A model of another kind is refused by name.
  try {
    Predictor::load(r.model, "cmp");
    ADD_FAILURE();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a 'ln' model; this node needs a 'cmp' model"),
              std::string::npos)
        << e.what();
  }
  auto tampered = r.model;
  tampered.config["channels"] = "32";
  try {
    Predictor::load(tampered);
    ADD_FAILURE();
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(
        std::string(e.what()).find("says channels=32 but the checkpoint file has channels=16"),
        std::string::npos)
        << e.what();
  }
  auto old = r.model;
  old.format_version = 0;
  EXPECT_THROW(Predictor::load(old), cmpflow::Error);
}

}  // namespace

// The context network's first convolutions from a localization network (TrainOptions::
// trunk_from): a matching LN is taken, another kind of model or another shape is refused by name.
TEST(Training, LocalizationSummaryHasTheTailOfTheErrors) {
  LocalizationResult r;
  for (int i = 1; i <= 10; ++i) {  // 1 .. 10 cm
    r.error_m.push_back(0.01 * i);
    r.error_px.push_back(i);
  }
  summarise_localization(r);
  EXPECT_NEAR(r.mean_cm, 5.5, 1e-9);
  EXPECT_NEAR(r.median_cm, 6.0, 1e-9);  // the upper median of an even count
  EXPECT_NEAR(r.p90_cm, 10.0, 1e-9);
  EXPECT_NEAR(r.over_2cm, 0.8, 1e-9);  // 3 .. 10 cm; exactly 2 cm is within the tolerance
  EXPECT_NEAR(r.mean_px, 5.5, 1e-9);
  LocalizationResult empty;
  summarise_localization(empty);
  EXPECT_EQ(empty.over_2cm, 0.0);
  EXPECT_EQ(empty.p90_cm, 0.0);
}

// An LN trained for one epoch on `n` synthetic 32-px demonstrations (three classes), and the same
// train and validation splits with their position weights, for the models that take its trunk.
struct WithTrunk {
  TrainReport ln;
  Examples train, val;
};

WithTrunk with_trunk(int n, const std::string& name) {
  const auto camera = learning_test::test_camera(32);
  const auto train_split = learning_test::synthetic_split("train", n, 32, 3, 1);
  const auto val_split = learning_test::synthetic_split("val", 32, 32, 3, 2);
  WithTrunk w;
  w.ln = cmpflow::learning::train(tiny("ln"), make_examples(train_split, camera, 3, 32, ""),
                                  make_examples(val_split, camera, 3, 32, ""), quick(1),
                                  temp_dir(name));
  w.train = make_examples(train_split, camera, 3, 32, "position");
  w.val = make_examples(val_split, camera, 3, 32, "position");
  return w;
}

TEST(Training, TrunkFromALocalizationNetwork) {
  const WithTrunk w = with_trunk(64, "trunk_ln");
  const TrainReport& l = w.ln;
  const Examples &train = w.train, &val = w.val;
  TrainOptions o = quick(2);
  o.trunk_from = l.model.path;
  const TrainReport n = cmpflow::learning::train(tiny("nn"), train, val, o, temp_dir("trunk_nn"));
  EXPECT_EQ(n.curve.size(), 2u);

  o.trunk_from = n.model.path;  // an nn model has no trunk to give
  try {
    cmpflow::learning::train(tiny("cmp"), train, val, o, temp_dir("trunk_bad_kind"));
    ADD_FAILURE() << "no error";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("is a 'nn' model"), std::string::npos) << e.what();
  }
  NetConfig wide = tiny("nn");
  wide.channels = 16;  // the LN has 8
  o.trunk_from = l.model.path;
  try {
    cmpflow::learning::train(wide, train, val, o, temp_dir("trunk_bad_shape"));
    ADD_FAILURE() << "no error";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("has 8 channels at 32x32 px; this model needs 16"),
              std::string::npos)
        << e.what();
  }
}

// A frozen trunk's features computed once per split (TrainOptions::cache_trunk) train the same
// network as the trunk run at every step: the same losses step by step, the same validation
// scores, for cmp and nn, with the task tiled into the convolutions (early fusion).
TEST(Training, CachedTrunkFeaturesTrainTheSameNetwork) {
  const WithTrunk w = with_trunk(96, "cached_ln");
  const TrainReport& l = w.ln;
  const Examples &train = w.train, &val = w.val;
  for (const std::string kind : {"cmp", "nn"}) {
    NetConfig net = tiny(kind);
    net.task_fusion = "early";
    TrainOptions o = quick(2);
    o.batch = 16;
    o.trunk_from = l.model.path;
    o.cache_trunk = false;
    const TrainReport every_step =
        cmpflow::learning::train(net, train, val, o, temp_dir(kind + "_a"));
    o.cache_trunk = true;
    const TrainReport cached = cmpflow::learning::train(net, train, val, o, temp_dir(kind + "_b"));
    ASSERT_EQ(cached.step_losses.size(), 12u) << kind;  // 2 epochs of 96 / 16
    ASSERT_EQ(every_step.step_losses.size(), cached.step_losses.size()) << kind;
    for (std::size_t i = 0; i < cached.step_losses.size(); ++i) {
      EXPECT_NEAR(cached.step_losses[i], every_step.step_losses[i],
                  1e-5 * std::abs(every_step.step_losses[i]))
          << kind << " step " << i + 1;
    }
    ASSERT_EQ(cached.curve.size(), 2u);
    EXPECT_NEAR(cached.curve[1].val_score, every_step.curve[1].val_score,
                1e-4 * std::abs(every_step.curve[1].val_score))
        << kind;
    EXPECT_TRUE(cached.trunk_cached) << kind;
    EXPECT_FALSE(every_step.trunk_cached) << kind;
  }
}

// Sohn et al.'s hybrid objective (TrainOptions::gsnn_weight): the decoder also reconstructs w from
// a prior sample. On the bimodal toy the samples still follow the task (w0) and the loss stays
// finite. It costs likelihood: the GSNN term pulls prior samples towards the mean of the modes
// (measured here: CLL -1.3 per demonstration against NN's -0.4; docs/learning.md), which is why
// only the position-space CVAEs executed without a goal use it (graphs/table2-ablation.yaml).
TEST(Training, HybridObjectiveKeepsTheContextAndTheModes) {
  const Examples train = bimodal(512, 1), val = bimodal(128, 2);
  TrainOptions o = quick(30);
  o.gsnn_weight = 0.5;
  const TrainReport cmp = cmpflow::learning::train(tiny("cmp"), train, val, o, temp_dir("gsnn"));
  for (const auto& e : cmp.curve) EXPECT_TRUE(std::isfinite(e.train_loss));
  const auto pc = Predictor::load(cmp.model, "cmp");
  const cv::Mat grey(16, 16, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int task : {0, 1}) {
    const Eigen::MatrixXd s = pc->sample({grey}, {task}, 200, false, 5);
    int on_w0 = 0;
    for (int i = 0; i < s.rows(); ++i) on_w0 += std::abs(s(i, 0) - (task ? 2.0 : -2.0)) < 0.6;
    EXPECT_GT(on_w0, 190) << "task " << task << ": w0 follows the task";
  }
  EXPECT_TRUE(std::isfinite(evaluate_cll(cmp.model, val, 100, 1).mean));
}
