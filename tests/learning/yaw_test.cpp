// The yaw from a crop (kind "yaw"): its examples (top views of the crops, the yaw labelled
// modulo the shape's symmetry) and their errors; a training on toy crops reads the yaw of held-out
// crops far better than chance; the same seed gives the same checkpoint; the Predictor refines
// a perception's yaw and passes through what it cannot refine.
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/error.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "cmpflow/learning/learning.hpp"
#include "yaw_synthetic.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::learning;
using cmpflow::common::CropSet;

constexpr int kView = 32;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("cmpflow_yaw_test_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const cmpflow::Error& e) {
    return e.what();
  }
  return "";
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(YawExamples, LabelsAreTheYawModuloTheSymmetry) {
  auto [split, crops] = yaw_test::toy_split("train", 6, 1);
  const Examples e = make_yaw_examples(split, yaw_test::crop_set({crops}), 3, kView);
  ASSERT_EQ(e.size(), 6);
  EXPECT_EQ(e.width, kView);
  EXPECT_EQ(e.images.size(), 6u * kView * kView * 3);
  EXPECT_EQ(e.crop.window, yaw_test::kWindow);
  for (int i = 0; i < 6; ++i) {
    const auto& o = split.scenes[i].objects[0];
    const int k = i % 3 == 0 ? 4 : i % 3 == 1 ? 2 : 0;
    EXPECT_EQ(e.yaw_order[i], k) << i;
    EXPECT_NEAR(e.yaw_labels(i, 0), std::cos(k * o.yaw), 1e-6) << i;
    EXPECT_NEAR(e.yaw_labels(i, 1), std::sin(k * o.yaw), 1e-6) << i;
  }
  EXPECT_EQ(e.class_shapes[0].rfind("box 0.05", 0), 0u) << e.class_shapes[0];
  EXPECT_EQ(e.class_shapes[2].rfind("cylinder 0.0", 0), 0u) << e.class_shapes[2];
}

TEST(YawExamples, TheTopViewShowsTheTargetTurnedByItsYaw) {
  // A long box (4 x 7 cm) at yaw 0 has its long side along y: across the view's columns. At
  // 90 degrees it lies along x: down the rows.
  auto extent = [](double yaw) {
    const auto o = yaw_test::target_of(1, {0.6, 0.0, 0.0}, yaw);
    const cv::Mat v = cmpflow::common::top_view(yaw_test::crop_of(o, o.position, 3), o.position,
                                                yaw_test::kWindow, kView);
    int cols = 0, rows = 0;
    for (int j = 0; j < kView; ++j) {
      cols += v.at<cv::Vec3b>(kView / 2, j)[1] > 180;  // the box's green
      rows += v.at<cv::Vec3b>(j, kView / 2)[1] > 180;
    }
    return std::make_pair(cols, rows);
  };
  const auto [c0, r0] = extent(0.0);
  const auto [c90, r90] = extent(M_PI / 2);
  EXPECT_GT(c0, r0 + 4);
  EXPECT_GT(r90, c90 + 4);
}

TEST(YawExamples, ErrorsAreModuloTheSymmetry) {
  const double a = 0.3;
  EXPECT_NEAR(yaw_error_deg(std::cos(4 * (a + M_PI / 2)), std::sin(4 * (a + M_PI / 2)), a, 4), 0,
              1e-9);
  const double d50 = 50 * M_PI / 180;
  EXPECT_NEAR(yaw_error_deg(std::cos(4 * (a + d50)), std::sin(4 * (a + d50)), a, 4), 40, 1e-9);
  EXPECT_NEAR(yaw_error_deg(std::cos(2 * (a + d50)), std::sin(2 * (a + d50)), a, 2), 50, 1e-9);
  EXPECT_TRUE(std::isnan(yaw_error_deg(1, 0, a, 0)));
  EXPECT_EQ(median_finite({3, std::nan(""), 1, 2}), 2);
  EXPECT_TRUE(std::isnan(median_finite({std::nan("")})));
}

TEST(YawExamples, BadInputsAreClearErrors) {
  auto [split, crops] = yaw_test::toy_split("train", 4, 2);
  const int n = static_cast<int>(split.size());
  {
    auto fewer = crops;
    fewer.crops.pop_back();
    const std::string e =
        error_of([&] { make_yaw_examples(split, yaw_test::crop_set({fewer}), 3, kView); });
    EXPECT_NE(e.find("split 'train' holds " + std::to_string(n) +
                     " demonstrations but its crops hold " + std::to_string(n - 1) + " crops"),
              std::string::npos)
        << e;
  }
  {
    auto other = crops;
    other.name = "val";
    const std::string e =
        error_of([&] { make_yaw_examples(split, yaw_test::crop_set({other}), 3, kView); });
    EXPECT_NE(e.find("no split 'train' (they hold: val)"), std::string::npos) << e;
  }
  {
    auto bare = split;
    bare.scenes[1].objects[0].class_index = 2;  // demonstration 1's task is class 1
    const std::string e =
        error_of([&] { make_yaw_examples(bare, yaw_test::crop_set({crops}), 3, kView); });
    EXPECT_NE(e.find("demonstration 1: its scene has no object of its task's class 1"),
              std::string::npos)
        << e;
  }
  {
    auto empty = crops;
    empty.crops[2].rgb = cv::Mat();
    const std::string e =
        error_of([&] { make_yaw_examples(split, yaw_test::crop_set({empty}), 3, kView); });
    EXPECT_NE(e.find("split 'train', demonstration 2: its crop is empty"), std::string::npos) << e;
  }
  {
    auto no_scenes = split;
    no_scenes.scenes.clear();
    const std::string e =
        error_of([&] { make_yaw_examples(no_scenes, yaw_test::crop_set({crops}), 3, kView); });
    EXPECT_NE(e.find("scenes for"), std::string::npos) << e;
  }
}

NetConfig yaw_net(int channels) {
  NetConfig c;
  c.kind = "yaw";
  c.channels = channels;
  c.hidden = 64;
  return c;
}

// One training on toy crops, shared by the tests that need a trained model.
class YawModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto [train_split, train_crops] = yaw_test::toy_split("train", 900, 11);
    auto [val_split, val_crops] = yaw_test::toy_split("val", 150, 12);
    auto [test_split, test_crops] = yaw_test::toy_split("test", 150, 13);
    const CropSet crops = yaw_test::crop_set({train_crops, val_crops, test_crops});
    const Examples train = make_yaw_examples(train_split, crops, 3, kView);
    const Examples val = make_yaw_examples(val_split, crops, 3, kView);
    test_ = new Examples(make_yaw_examples(test_split, crops, 3, kView));
    test_split_ = new cmpflow::common::DatasetSplit(test_split);
    test_crops_ = new CropSet::Split(test_crops);
    TrainOptions o;
    o.epochs = 12;
    o.patience = 12;
    o.seed = 3;
    report_ =
        new TrainReport(cmpflow::learning::train(yaw_net(16), train, val, o, temp_dir("toy")));
  }
  static void TearDownTestSuite() {
    delete report_;
    delete test_;
    delete test_split_;
    delete test_crops_;
  }
  static TrainReport* report_;
  static Examples* test_;
  static cmpflow::common::DatasetSplit* test_split_;
  static CropSet::Split* test_crops_;
};
TrainReport* YawModel::report_ = nullptr;
Examples* YawModel::test_ = nullptr;
cmpflow::common::DatasetSplit* YawModel::test_split_ = nullptr;
CropSet::Split* YawModel::test_crops_ = nullptr;

TEST_F(YawModel, ReadsTheYawOfHeldOutCrops) {
  const YawResult r = evaluate_yaw(report_->model, *test_);
  std::vector<double> cubes, boxes;
  for (std::size_t i = 0; i < r.error_deg.size(); ++i) {
    if (r.order[i] == 4) cubes.push_back(r.error_deg[i]);
    if (r.order[i] == 2) boxes.push_back(r.error_deg[i]);
    if (r.order[i] == 0) {
      EXPECT_TRUE(std::isnan(r.error_deg[i]));
    }
  }
  const double all = median_finite(r.error_deg);
  std::printf(
      "toy yaw error median: all %.2f deg, cubes %.2f (chance 22.5), boxes %.2f "
      "(chance 45); best epoch %d, %.1f s\n",
      all, median_finite(cubes), median_finite(boxes), report_->best_epoch, report_->seconds);
  EXPECT_LT(all, 6.0);
  EXPECT_LT(median_finite(cubes), 8.0);
  EXPECT_LT(median_finite(boxes), 8.0);
  // The checkpoint keeps what inference needs.
  const auto& m = report_->model;
  EXPECT_EQ(m.kind, "yaw");
  EXPECT_EQ(m.get("view_size"), std::to_string(kView));
  EXPECT_EQ(m.get("width"), std::to_string(kView));
  EXPECT_EQ(std::stod(m.get("window")), yaw_test::kWindow);
  EXPECT_EQ(std::stod(m.get("factor")), 8.0);
  EXPECT_EQ(m.get("num_classes"), "3");
  EXPECT_EQ(m.get("class_shapes").rfind("box 0.05", 0), 0u) << m.get("class_shapes");
  EXPECT_NEAR(std::stod(m.get("val_yaw_error_deg")), report_->best_score, 1e-5);
  EXPECT_TRUE(fs::exists(m.path.parent_path() / "curves.csv"));
  EXPECT_TRUE(fs::exists(m.path.parent_path() / "curves.png"));
}

cmpflow::common::Perception found_perception(const cmpflow::common::SceneObject& o,
                                             const Eigen::Vector3d& grasp_point) {
  cmpflow::common::Perception p;
  p.found = true;
  p.confidence = 0.9;
  p.source = "learned perception (model.pt)";
  p.target.shape = o.shape;
  p.target.size = o.size;
  p.target.position = o.position;
  p.target.yaw = o.yaw + 0.4;  // a wrong yaw, to be refined
  p.grasp_point = grasp_point;
  return p;
}

TEST_F(YawModel, RefinesAFoundTargetsYawAndPassesTheRestThrough) {
  const auto predictor = Predictor::load(report_->model, "yaw");
  std::vector<double> before, after;
  for (int i = 0; i < 30; ++i) {
    const auto& o = test_split_->scenes[i].objects[0];
    const cmpflow::common::Perception p = found_perception(o, test_crops_->centres[i]);
    const auto r = predictor->refine_yaw(p, test_crops_->crops[i], test_split_->tasks[i]);
    const int k = cmpflow::common::yaw_symmetry(o.shape, o.size);
    if (k == 0) {
      EXPECT_EQ(r, p) << "a round target keeps its perception";
      continue;
    }
    EXPECT_EQ(r.source, p.source + " + yaw from a crop (model model.pt)");
    EXPECT_EQ(r.grasp_point, p.grasp_point);
    EXPECT_EQ(r.target.position, p.target.position);
    EXPECT_EQ(r.found, p.found);
    before.push_back(
        yaw_error_deg(std::cos(k * p.target.yaw), std::sin(k * p.target.yaw), o.yaw, k));
    after.push_back(
        yaw_error_deg(std::cos(k * r.target.yaw), std::sin(k * r.target.yaw), o.yaw, k));
  }
  EXPECT_GT(median_finite(before), 20.0);
  EXPECT_LT(median_finite(after), 8.0);
  // Not found, or no crop: unchanged.
  const auto& o = test_split_->scenes[0].objects[0];
  cmpflow::common::Perception lost = found_perception(o, test_crops_->centres[0]);
  lost.found = false;
  lost.reason = "the target's objectness peaks at 0.2 (< 0.5)";
  EXPECT_EQ(predictor->refine_yaw(lost, test_crops_->crops[0], 0), lost);
  const cmpflow::common::Perception seen = found_perception(o, test_crops_->centres[0]);
  EXPECT_EQ(predictor->refine_yaw(seen, cmpflow::common::Image{}, 0), seen);
}

TEST_F(YawModel, AModelOfAnotherKindIsRefused) {
  cmpflow::common::Model m = report_->model;
  const std::string e = error_of([&] { Predictor::load(m, "perception"); });
  EXPECT_NE(e.find("is a 'yaw' model; this node needs a 'perception' model"), std::string::npos)
      << e;
  m.kind = "ln";
  const std::string e2 = error_of([&] { Predictor::load(m, "yaw"); });
  EXPECT_NE(e2.find("is a 'ln' model; this node needs a 'yaw' model (train it with "
                    "learning.TrainYaw)"),
            std::string::npos)
      << e2;
}

// Augmented views (mirrored, turned by 90°) carry their labels with them: trained on yaws in
// [0°, 45°) only, the model reads every yaw of the held-out crops; without the augmentation it
// cannot read the yaws it never saw.
TEST(YawTraining, AugmentedViewsTeachTheYawsTheTrainingSplitLacks) {
  auto [train_split, train_crops] = yaw_test::toy_split("train", 600, 51, 0.0, M_PI / 4);
  auto [val_split, val_crops] = yaw_test::toy_split("val", 150, 52);
  const CropSet crops = yaw_test::crop_set({train_crops, val_crops});
  const Examples train = make_yaw_examples(train_split, crops, 3, kView);
  const Examples val = make_yaw_examples(val_split, crops, 3, kView);
  auto median_error = [&](bool augment, const std::string& dir) {
    TrainOptions o;
    o.epochs = 12;
    o.patience = 12;
    o.seed = 4;
    o.augment = augment;
    const TrainReport r = cmpflow::learning::train(yaw_net(16), train, val, o, temp_dir(dir));
    return median_finite(evaluate_yaw(r.model, val).error_deg);
  };
  const double with = median_error(true, "augmented"), without = median_error(false, "plain");
  std::printf("trained on yaws in [0, 45) deg: median error %.2f deg augmented, %.2f plain\n", with,
              without);
  EXPECT_LT(with, 6.0);
  EXPECT_GT(without, 2.0 * with);
}

TEST(YawTraining, SameSeedSameCheckpoint) {
  auto [train_split, train_crops] = yaw_test::toy_split("train", 96, 21);
  auto [val_split, val_crops] = yaw_test::toy_split("val", 32, 22);
  const CropSet crops = yaw_test::crop_set({train_crops, val_crops});
  const Examples train = make_yaw_examples(train_split, crops, 3, 16);
  const Examples val = make_yaw_examples(val_split, crops, 3, 16);
  auto run = [&](std::uint64_t seed, const std::string& dir) {
    TrainOptions o;
    o.epochs = 2;
    o.batch = 32;
    o.seed = seed;
    return cmpflow::learning::train(yaw_net(8), train, val, o, temp_dir(dir));
  };
  const TrainReport a = run(5, "same_a"), b = run(5, "same_b"), c = run(6, "other");
  EXPECT_EQ(a.step_losses, b.step_losses);
  EXPECT_EQ(a.best_score, b.best_score);
  EXPECT_EQ(file_bytes(a.model.path), file_bytes(b.model.path));
  EXPECT_NE(a.step_losses, c.step_losses);
  const auto pa = Predictor::load(a.model), pb = Predictor::load(b.model);
  std::vector<cv::Mat> views;
  for (int i = 0; i < 4; ++i) {
    views.push_back(
        cv::Mat(16, 16, CV_8UC3, const_cast<std::uint8_t*>(val.images.data()) + i * 16 * 16 * 3)
            .clone());
  }
  EXPECT_EQ(pa->yaw_readout(views, {0, 1, 2, 0}), pb->yaw_readout(views, {0, 1, 2, 0}));
}

TEST(YawTraining, AValidationSplitOfRoundTargetsOnlyIsAClearError) {
  auto [train_split, train_crops] = yaw_test::toy_split("train", 12, 31);
  auto [val_split, val_crops] = yaw_test::toy_split("val", 3, 32);
  for (auto& s : val_split.scenes) s.objects[0] = yaw_test::target_of(2, {0.6, 0, 0}, 0);
  for (int i = 0; i < 3; ++i) val_split.tasks[i] = 2;
  const CropSet crops = yaw_test::crop_set({train_crops, val_crops});
  const Examples train = make_yaw_examples(train_split, crops, 3, 16);
  const Examples val = make_yaw_examples(val_split, crops, 3, 16);
  TrainOptions o;
  o.epochs = 1;
  const std::string e =
      error_of([&] { cmpflow::learning::train(yaw_net(4), train, val, o, temp_dir("round")); });
  EXPECT_NE(e.find("the validation split has no target with a yaw"), std::string::npos) << e;
}

}  // namespace
