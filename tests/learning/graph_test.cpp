// The learning nodes in a graph, in-process: train CMP, NN and LN briefly on a small synthetic
// dataset, score them (Tables with the right columns), sample weights and localize goals on a
// stream of images; a model of the wrong kind is a clear error naming the node.
#include <gtest/gtest.h>

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/policy/policy_set.hpp>
#include <cmpflow/report/table.hpp>
#include <cmpflow/session.hpp>
#include <cmpflow/testing.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/model.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/weight_set.hpp>
#include <cmpflow/types/weights.hpp>
#include <filesystem>
#include <fstream>

#include "synthetic.hpp"

// Reading report Tables out of Values.
namespace learning_test {
const cmpflow::common::Table& table(const cmpflow::Value& v) {
  return v.get<cmpflow::common::Table>();
}
std::vector<std::string> table_columns(const cmpflow::Value& v) { return table(v).columns(); }
std::size_t table_rows(const cmpflow::Value& v) { return table(v).rows().size(); }
std::string table_text(const cmpflow::Value& v, std::size_t row, std::size_t col) {
  return table(v).rows().at(row).at(col).str();
}
double table_number(const cmpflow::Value& v, std::size_t row, std::size_t col) {
  return table(v).rows().at(row).at(col).number();
}
}  // namespace learning_test

namespace {

namespace fs = std::filesystem;
using cmpflow::Context;
using cmpflow::Contract;
using cmpflow::Port;

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("cmpflow_learning_graph_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

// A dataset value from a file (the scene plugin's LoadDataset, without needing that plugin).
class TestData : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("learningtest.Data", "dataset from a file")
        .output("dataset", "Dataset", Port::kValue, "")
        .param_required("path", cmpflow::Param::kString, "")
        .uncacheable();
  }
  void process(Context& ctx) override {
    ctx.out<cmpflow::common::Dataset>(
        "dataset", cmpflow::common::open_dataset(ctx.params().get_string("path")));
  }
};

// A stream of the test split's images and tasks.
class TestImages : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("learningtest.Images", "images and tasks of a split")
        .output("image", "Image", Port::kStream, "")
        .output("task", "Task", Port::kStream, "")
        .param_required("path", cmpflow::Param::kString, "");
  }
  void open(Context& ctx) override {
    split_ = cmpflow::common::read_split(ctx.params().get_string("path"), "test");
    ctx.set_ticks(split_.size());
  }
  void process(Context& ctx) override {
    cmpflow::common::Image im;
    im.rgb = split_.image(ctx.tick());
    im.camera = learning_test::test_camera(split_.width);
    ctx.out<cmpflow::common::Image>("image", im);
    cmpflow::common::Task t;
    t.target_class = split_.tasks[ctx.tick()];
    t.num_classes = 3;
    ctx.out<cmpflow::common::Task>("task", t);
  }

 private:
  cmpflow::common::DatasetSplit split_;
};

cmpflow::Session& session() {
  static cmpflow::Session* s = [] {
    auto* s = new cmpflow::Session;
    s->registry().register_in_process("learning-test", [](cmpflow::Registrar& r) {
      r.add_node<TestData>();
      r.add_node<TestImages>();
    });
    return s;
  }();
  return *s;
}

std::string graph(const fs::path& data) {
  return R"(cmpflow: 1
name: learning-graph-test
doc: tiny training, scoring, sampling and localization
seed: 3
nodes:
  data:
    type: learningtest.Data
    params: {path: ")" +
         data.string() + R"("}
  images:
    type: learningtest.Images
    params: {path: ")" +
         data.string() + R"("}
  cmp:
    type: learning.TrainCMP
    inputs: {dataset: data.dataset}
    params: {image_size: 32, channels: 8, hidden: 32, latent: 4, epochs: 2, batch: 32}
  nn:
    type: learning.TrainNN
    inputs: {dataset: data.dataset}
    params: {image_size: 32, channels: 8, hidden: 32, epochs: 2, batch: 32, space: force}
  ln:
    type: learning.TrainLN
    inputs: {dataset: data.dataset}
    params: {image_size: 32, channels: 8, epochs: 2, batch: 32}
  cll_cmp:
    type: learning.EvaluateCLL
    inputs: {model: cmp.model, dataset: data.dataset}
    params: {samples: 10}
  cll_nn:
    type: learning.EvaluateCLL
    inputs: {model: nn.model, dataset: data.dataset}
  loc:
    type: learning.EvaluateLocalization
    inputs: {model: ln.model, dataset: data.dataset}
    params: {by_class: true}
  sample:
    type: learning.SampleWeights
    inputs: {image: images.image, task: images.task, model: cmp.model}
  goal:
    type: learning.Localize
    inputs: {image: images.image, task: images.task, model: ln.model}
outputs:
  cll_cmp: cll_cmp.table
  cll_nn: cll_nn.table
  loc: loc.table
  weights: sample.weights
  goals: goal.goal
  model: cmp.model
)";
}

cmpflow::RunResult run(const std::string& yaml, const fs::path& dir) {
  const auto g = session().check_text(yaml);
  cmpflow::RunOptions o;
  o.threads = 2;
  o.run_dir = dir;
  o.use_cache = false;
  return session().run(g, o);
}

TEST(LearningGraph, TrainsScoresSamplesAndLocalizes) {
  if (session().registry().find_node("learning.TrainCMP") == nullptr) {
    GTEST_SKIP() << "learning plugin not found next to the build";
  }
  const fs::path data = temp_dir("data") / "squares.h5";
  learning_test::write_synthetic_dataset(data, 96, 32, 12, 32, 3, 5);
  const auto r = run(graph(data), temp_dir("run"));
  ASSERT_TRUE(r.ok) << r.error;
  using namespace learning_test;
  const auto& cmp = r.outputs.at("cll_cmp").value;
  EXPECT_EQ(table_columns(cmp),
            (std::vector<std::string>{"model", "dataset", "split", "n", "W", "samples",
                                      "CLL per dim", "CLL per demonstration"}));
  ASSERT_EQ(table_rows(cmp), 1u);
  EXPECT_EQ(table_text(cmp, 0, 0), "CMP (learned prior)");
  EXPECT_EQ(table_number(cmp, 0, 3), 12);
  EXPECT_EQ(table_number(cmp, 0, 4), 6);
  EXPECT_TRUE(std::isfinite(table_number(cmp, 0, 6)));
  EXPECT_EQ(table_text(r.outputs.at("cll_nn").value, 0, 0), "NN");
  const auto& loc = r.outputs.at("loc").value;
  EXPECT_EQ(table_columns(loc),
            (std::vector<std::string>{"model", "dataset", "split", "n", "error cm", "median cm",
                                      "p90 cm", "over 2 cm %", "error px"}));
  EXPECT_LT(table_number(loc, 0, 4), 50.0);
  // by_class: a row per class after the whole split's, their counts adding up to it.
  ASSERT_EQ(table_rows(loc), 1u + 3u);
  double n = 0;
  for (std::size_t row = 1; row < table_rows(loc); ++row) {
    EXPECT_EQ(table_text(loc, row, 0).rfind("LN: ", 0), 0u) << table_text(loc, row, 0);
    EXPECT_GE(table_number(loc, row, 6), table_number(loc, row, 5));  // p90 >= median
    n += table_number(loc, row, 3);
  }
  EXPECT_EQ(n, table_number(loc, 0, 3));
  const auto& weights = r.outputs.at("weights").packets;
  ASSERT_EQ(weights.size(), 12u);
  const auto& w0 = weights[0].get<cmpflow::common::Weights>();
  EXPECT_EQ(w0.w.size(), 6);
  EXPECT_EQ(w0.basis.kernels, 2);
  EXPECT_EQ(w0.basis.dims, 3);
  EXPECT_NE(w0.w, weights[1].get<cmpflow::common::Weights>().w);
  const auto& goals = r.outputs.at("goals").packets;
  ASSERT_EQ(goals.size(), 12u);
  const auto& g = goals[0].get<cmpflow::common::Goal>();
  EXPECT_EQ(g.source, cmpflow::common::GoalSource::kLocalization);
  EXPECT_NEAR(g.position.z(), learning_test::kGraspHeight, 1e-9);
  const auto& model = r.outputs.at("model").value.get<cmpflow::common::Model>();
  EXPECT_EQ(model.kind, "cmp");
  EXPECT_TRUE(fs::exists(model.path));
  EXPECT_TRUE(fs::exists(r.run_dir / "cmp" / "curves.png"));
  EXPECT_TRUE(fs::exists(r.run_dir / "cll_cmp" / "cll.csv"));
}

// A model restored from the cache keeps its training curves (the Model value attaches curves.csv
// and curves.png beside model.pt): learning.TrainingCurves re-run on the restored LN finds them.
TEST(LearningGraph, RestoredModelKeepsItsCurves) {
  const fs::path data = temp_dir("curves") / "data.h5";
  learning_test::write_synthetic_dataset(data, 48, 16, 8, 32, 3, 9);
  const std::string yaml = R"(cmpflow: 1
name: learning-curves-test
doc: a model restored from the cache, then its curves
seed: 4
nodes:
  data:
    type: learningtest.Data
    params: {path: ")" + data.string() +
                           R"("}
  ln:
    type: learning.TrainLN
    inputs: {dataset: data.dataset}
    params: {image_size: 32, channels: 8, epochs: 1, batch: 32}
  curves:
    type: learning.TrainingCurves
    inputs: {model: ln.model}
outputs:
  png: curves.png
)";
  cmpflow::RunOptions o;
  o.threads = 1;
  o.cache_dir = temp_dir("curves") / "cache";
  o.run_dir = temp_dir("curves") / "first";
  const auto g = session().check_text(yaml);
  const auto first = session().run(g, o);
  ASSERT_TRUE(first.ok) << first.error;
  o.run_dir = temp_dir("curves") / "second";
  o.rerun = {"curves"};  // the LN comes from the cache, its curves node runs again
  const auto second = session().run(g, o);
  ASSERT_TRUE(second.ok) << second.error;
  const auto& png = second.outputs.at("png").value.get<std::string>();
  // The restored LN's files are laid out in the second run's directory, its curves among them.
  EXPECT_EQ(fs::path(png).parent_path().parent_path(), o.run_dir) << png;
  EXPECT_TRUE(fs::exists(png)) << png;
}

// learning.ExportModel with its model input (in a graph; the CLI gives the source param instead):
// model.pt and model.json in its artifacts; without either, a clear error.
TEST(LearningGraph, ExportModelWritesTensorsAndConfig) {
  if (session().registry().find_node("learning.ExportModel") == nullptr) GTEST_SKIP();
  const fs::path data = temp_dir("export") / "data.h5";
  learning_test::write_synthetic_dataset(data, 40, 16, 8, 32, 3, 6);
  std::string yaml = R"(cmpflow: 1
name: learning-export-test
doc: a trained NN exported for Python
seed: 5
nodes:
  data:
    type: learningtest.Data
    params: {path: ")" +
                     data.string() +
                     R"("}
  nn:
    type: learning.TrainNN
    inputs: {dataset: data.dataset}
    params: {image_size: 32, channels: 4, hidden: 8, epochs: 1, batch: 32}
  export:
    type: learning.ExportModel
    inputs: {model: nn.model}
outputs:
  dir: export.directory
)";
  const auto r = run(yaml, temp_dir("export") / "run");
  ASSERT_TRUE(r.ok) << r.error;
  const fs::path dir = r.outputs.at("dir").value.get<std::string>();
  ASSERT_TRUE(fs::exists(dir / "model.pt")) << dir;
  std::ifstream in(dir / "model.json");
  const std::string json((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(json.find("\"format\": \"cmpflow-model-export\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"kind\": \"nn\", \"width\": 32"), std::string::npos) << json;
  EXPECT_NE(json.find("\"out.weight\": ["), std::string::npos) << json;
  EXPECT_NE(json.find("\"log_sigma\": ["), std::string::npos) << json;

  yaml.replace(yaml.find("    inputs: {model: nn.model}\n"), 29, "");
  const auto bad = run(yaml, temp_dir("export") / "bad");
  ASSERT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("needs its model input or the source param"), std::string::npos)
      << bad.error;
}

TEST(LearningGraph, WrongModelKindIsAClearError) {
  if (session().registry().find_node("learning.TrainCMP") == nullptr) GTEST_SKIP();
  const fs::path data = temp_dir("data2") / "squares.h5";
  learning_test::write_synthetic_dataset(data, 40, 16, 8, 32, 3, 6);
  std::string yaml = graph(data);
  const std::string from = "model: cmp.model, dataset";
  yaml.replace(yaml.find(from), from.size(), "model: ln.model, dataset");
  const auto r = run(yaml, temp_dir("run2"));
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("cll_cmp"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("scores cmp or nn models; got a 'ln' model"), std::string::npos)
      << r.error;
}

// Params bound to the nodes' options structs, one node at a time (testkit::NodeRun): TrainCMP's
// enum choices prior and space reach the checkpoint's config; SampleWeights' mode: mean gives the
// same weights on every tick for the same scene, mode: sample does not.
TEST(LearningNodes, BoundChoicesReachTheModelAndTheSampler) {
  const cmpflow::Registry& registry = session().registry();
  if (registry.find_node("learning.TrainCMP") == nullptr) GTEST_SKIP();
  const fs::path dir = temp_dir("noderun");
  const auto dataset =
      learning_test::write_synthetic_dataset(dir / "squares.h5", 32, 16, 4, 32, 3, 7);
  const auto trained = cmpflow::testkit::NodeRun(registry, "learning.TrainCMP")
                           .param("prior", "standard_normal")
                           .param("space", "force")
                           .param("image_size", 16)
                           .param("channels", 4)
                           .param("hidden", 8)
                           .param("latent", 2)
                           .param("epochs", 1)
                           .param("batch", 32)
                           .input<cmpflow::common::Dataset>("dataset", dataset)
                           .artifacts_dir(dir / "cmp")
                           .run();
  const auto& model = trained.value<cmpflow::common::Model>("model");
  EXPECT_EQ(model.kind, "cmp");
  EXPECT_EQ(model.get("learned_prior"), "false");
  EXPECT_EQ(model.get("space"), "force");
  EXPECT_EQ(model.get("latent"), "2");

  const auto split = cmpflow::common::read_split(dataset.path, "test");
  cmpflow::common::Image image;
  image.rgb = split.image(0);
  image.camera = learning_test::test_camera(split.width);
  cmpflow::common::Task task;
  task.target_class = split.tasks[0];
  task.num_classes = 3;
  auto sample = [&](const char* mode) {
    const auto out = cmpflow::testkit::NodeRun(registry, "learning.SampleWeights")
                         .param("mode", mode)
                         .input<cmpflow::common::Model>("model", model)
                         .packets_of<cmpflow::common::Image>("image", {image, image})
                         .packets_of<cmpflow::common::Task>("task", {task, task})
                         .run();
    return std::make_pair(out.packet<cmpflow::common::Weights>("weights", 0).w,
                          out.packet<cmpflow::common::Weights>("weights", 1).w);
  };
  const auto mean = sample("mean");
  EXPECT_EQ(mean.first, mean.second);
  const auto drawn = sample("sample");
  EXPECT_NE(drawn.first, drawn.second);

  // sampling.DrawWeights (the sampling plugin, on this model): `samples` distinct draws per tick,
  // each with the model's basis and space, the same on a second run (seeded by the tick), others on
  // the next tick; an nn model is refused (it predicts one mean). sampling.MakePolicies makes one
  // policy of each draw and refuses draws of two spaces.
  ASSERT_NE(registry.find_node("sampling.DrawWeights"), nullptr) << "the sampling plugin is built with the learning plugin";
  auto draw = [&](const cmpflow::common::Model& m) {
    return cmpflow::testkit::NodeRun(registry, "sampling.DrawWeights")
        .param("samples", 3)
        .input<cmpflow::common::Model>("model", m)
        .packets_of<cmpflow::common::Image>("image", {image, image})
        .packets_of<cmpflow::common::Task>("task", {task, task})
        .run();
  };
  const auto draws = draw(model);
  const auto& set0 = draws.packet<cmpflow::common::WeightSet>("draws", 0);
  const auto& set1 = draws.packet<cmpflow::common::WeightSet>("draws", 1);
  ASSERT_EQ(set0.draws.size(), 3u);
  ASSERT_EQ(set1.draws.size(), 3u);
  for (const auto& w : set0.draws) {
    EXPECT_EQ(w.space, cmpflow::common::Space::kForce);
    EXPECT_EQ(w.w.size(), w.basis.size());
    EXPECT_NE(w.w, mean.first) << "a draw, not the mean";
  }
  EXPECT_NE(set0.draws[0].w, set0.draws[1].w);
  EXPECT_NE(set0.draws[0].w, set1.draws[0].w);
  const auto again = draw(model);
  EXPECT_EQ(again.packet<cmpflow::common::WeightSet>("draws", 0).draws[2].w, set0.draws[2].w);
  cmpflow::common::Model nn = model;
  nn.kind = "nn";
  try {
    draw(nn);
    ADD_FAILURE() << "an nn model was accepted";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("needs a cmp model"), std::string::npos) << e.what();
  }
  const auto policies = cmpflow::testkit::NodeRun(registry, "sampling.MakePolicies")
                            .packets_of<cmpflow::common::WeightSet>("weights", {set0})
                            .run();
  const auto& made = policies.packet<cmpflow::common::PolicySet>("policies", 0);
  ASSERT_EQ(made.policies.size(), 3u);
  EXPECT_TRUE(made.policies[0]->closed_loop()) << "force-space draws make closed-loop policies";
  cmpflow::common::WeightSet mixed = set0;
  mixed.draws[1].space = cmpflow::common::Space::kPosition;
  try {
    cmpflow::testkit::NodeRun(registry, "sampling.MakePolicies")
        .packets_of<cmpflow::common::WeightSet>("weights", {mixed})
        .run();
    ADD_FAILURE() << "draws of two spaces were accepted";
  } catch (const cmpflow::Error& e) {
    EXPECT_NE(std::string(e.what()).find("draw 1 is in position space"), std::string::npos)
        << e.what();
  }
}

}  // namespace
