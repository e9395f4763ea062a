// The yaw nodes one at a time (testkit::NodeRun) on toy crops: learning.TrainYaw's params reach
// the checkpoint, learning.EvaluateYaw's table has a row per class (the round one saying so),
// learning.RefineYaw sets a found target's yaw and passes a lost target and an empty crop
// through unchanged; a model of another kind and crops without a split are clear errors.
#include <gtest/gtest.h>

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/report/table.hpp>
#include <cmpflow/session.hpp>
#include <cmpflow/testing.hpp>
#include <cmpflow/types/crop.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/model.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/task.hpp>
#include <filesystem>

#include "yaw_synthetic.hpp"

namespace {

namespace fs = std::filesystem;
using cmpflow::common::CropSet;
using cmpflow::common::Model;
using cmpflow::common::Perception;
using cmpflow::testkit::NodeRun;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("cmpflow_yaw_nodes_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

cmpflow::Session& session() {
  static cmpflow::Session* s = new cmpflow::Session;
  return *s;
}

struct Toy {
  cmpflow::common::Dataset dataset;
  CropSet crops;
  cmpflow::common::DatasetSplit val;
};

const Toy& toy() {
  static const Toy* t = [] {
    auto [train, train_crops] = yaw_test::toy_split("train", 96, 41);
    auto [val, val_crops] = yaw_test::toy_split("val", 30, 42);
    cmpflow::common::DatasetContents c;
    c.object_set = "toy";
    c.class_names = {"cube", "long_box", "cylinder"};
    c.class_labels = {"", "", ""};
    c.camera = yaw_test::scene_camera();
    c.splits = {train, val};
    auto* toy = new Toy;
    toy->dataset = cmpflow::common::write_dataset(temp_dir("data") / "toy.h5", c);
    toy->crops = yaw_test::crop_set({train_crops, val_crops});
    toy->val = val;
    return toy;
  }();
  return *t;
}

const Model& trained() {
  static const Model m = NodeRun(session().registry(), "learning.TrainYaw")
                             .param("view_size", 16)
                             .param("channels", 4)
                             .param("hidden", 16)
                             .param("epochs", 2)
                             .param("patience", 2)
                             .param("batch", 32)
                             .param("lr", 1e-3)
                             .input<cmpflow::common::Dataset>("dataset", toy().dataset)
                             .input<CropSet>("crops", toy().crops)
                             .artifacts_dir(temp_dir("train"))
                             .run()
                             .value<Model>("model");
  return m;
}

bool have_plugin() { return session().registry().find_node("learning.TrainYaw") != nullptr; }

TEST(YawNodes, TrainYawBindsItsParams) {
  if (!have_plugin()) GTEST_SKIP() << "learning plugin not found next to the build";
  const Model& m = trained();
  EXPECT_EQ(m.kind, "yaw");
  EXPECT_EQ(m.get("view_size"), "16");
  EXPECT_EQ(m.get("width"), "16");
  EXPECT_EQ(m.get("channels"), "4");
  EXPECT_EQ(m.get("hidden"), "16");
  EXPECT_EQ(m.get("num_classes"), "3");
  EXPECT_EQ(std::stod(m.get("window")), yaw_test::kWindow);
}

TEST(YawNodes, EvaluateYawHasARowPerClass) {
  if (!have_plugin()) GTEST_SKIP();
  const auto out = NodeRun(session().registry(), "learning.EvaluateYaw")
                       .param("split", "val")
                       .param("tolerance", 10.0)
                       .input<cmpflow::common::Dataset>("dataset", toy().dataset)
                       .input<CropSet>("crops", toy().crops)
                       .input<Model>("model", trained())
                       .run();
  const auto& t = out.value<cmpflow::common::Table>("table");
  ASSERT_EQ(t.columns(), (std::vector<std::string>{"target", "n", "k", "yaw error median",
                                                   "yaw error p90", "yaw beyond tolerance %"}));
  ASSERT_EQ(t.rows().size(), 4u);
  EXPECT_EQ(t.rows()[0][0].str(), "all");
  EXPECT_EQ(t.rows()[0][1].number(), 20);  // the cubes and the long boxes
  EXPECT_EQ(t.row("cube")[1].number(), 10);
  EXPECT_EQ(t.row("cube")[2].number(), 4);
  EXPECT_EQ(t.row("long_box")[2].number(), 2);
  EXPECT_EQ(t.row("cylinder (round: no yaw)")[2].number(), 0);
  EXPECT_FALSE(t.row("cylinder (round: no yaw)")[3].is_number());
  const double median = t.row("all")[3].number(), p90 = t.row("all")[4].number();
  EXPECT_GE(median, 0.0);
  EXPECT_LE(median, p90);
  EXPECT_LE(p90, 90.0);
  EXPECT_LE(t.row("cube")[4].number(), 45.0);  // modulo 90 degrees: at most 45 off
}

TEST(YawNodes, RefineYawSetsAFoundTargetsYawAndPassesTheRestThrough) {
  if (!have_plugin()) GTEST_SKIP();
  const auto& val = toy().val;
  const auto& crops = toy().crops.split("val");
  const auto& cube = val.scenes[0].objects[0];  // demonstration 0: a cube
  Perception p;
  p.found = true;
  p.source = "learned perception (model.pt)";
  p.target.shape = cube.shape;
  p.target.size = cube.size;
  p.target.yaw = 1.234;
  p.grasp_point = crops.centres[0];
  Perception lost = p;
  lost.found = false;
  lost.reason = "not seen";
  cmpflow::common::Task task;
  task.target_class = 0;
  task.num_classes = 3;
  const auto out = NodeRun(session().registry(), "learning.RefineYaw")
                       .input<Model>("model", trained())
                       .packets_of<Perception>("perception", {p, lost, p})
                       .packets_of<cmpflow::common::Image>(
                           "crop", {crops.crops[0], crops.crops[0], cmpflow::common::Image{}})
                       .packets_of<cmpflow::common::Task>("task", {task, task, task})
                       .run();
  const auto& refined = out.packet<Perception>("perception", 0);
  EXPECT_NE(refined.target.yaw, p.target.yaw);
  EXPECT_LE(std::abs(refined.target.yaw), M_PI / 4 + 1e-9);  // atan2 / 4
  EXPECT_EQ(refined.source, p.source + " + yaw from a crop (model model.pt)");
  Perception rest = refined;
  rest.target.yaw = p.target.yaw;
  rest.source = p.source;
  EXPECT_EQ(rest, p) << "nothing else of the perception changes";
  EXPECT_EQ(out.packet<Perception>("perception", 1), lost);
  EXPECT_EQ(out.packet<Perception>("perception", 2), p);
}

TEST(YawNodes, AModelOfAnotherKindIsRefused) {
  if (!have_plugin()) GTEST_SKIP();
  Model ln = trained();
  ln.kind = "ln";
  const std::string refine = NodeRun(session().registry(), "learning.RefineYaw")
                                 .input<Model>("model", ln)
                                 .packets_of<Perception>("perception", {Perception{}})
                                 .packets_of<cmpflow::common::Image>("crop", {{}})
                                 .packets_of<cmpflow::common::Task>("task", {{}})
                                 .error();
  EXPECT_NE(refine.find("is a 'ln' model; this node needs a 'yaw' model"), std::string::npos)
      << refine;
  const std::string evaluate = NodeRun(session().registry(), "learning.EvaluateYaw")
                                   .input<cmpflow::common::Dataset>("dataset", toy().dataset)
                                   .input<CropSet>("crops", toy().crops)
                                   .input<Model>("model", ln)
                                   .error();
  EXPECT_NE(evaluate.find("is a 'ln' model; this node needs a 'yaw' model"), std::string::npos)
      << evaluate;
}

TEST(YawNodes, CropsWithoutTheValidationSplitAreAClearError) {
  if (!have_plugin()) GTEST_SKIP();
  CropSet train_only = toy().crops;
  train_only.splits.pop_back();
  const std::string e = NodeRun(session().registry(), "learning.TrainYaw")
                            .param("view_size", 16)
                            .param("epochs", 1)
                            .input<cmpflow::common::Dataset>("dataset", toy().dataset)
                            .input<CropSet>("crops", train_only)
                            .artifacts_dir(temp_dir("train_only"))
                            .error();
  EXPECT_NE(e.find("the crops hold no split 'val' (they hold: train)"), std::string::npos) << e;
}

}  // namespace
