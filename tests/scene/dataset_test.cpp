#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/scene/planner.hpp>
#include <cmpflow/scene/renderer.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "scene_fixtures.hpp"

#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace cmpflow::common;
using namespace cmpflow::scene;

fs::path temp_dir() {
  const fs::path d =
      cmpflow::test_support::scratch_dir("dataset_test");
  fs::create_directories(d);
  return d;
}

// A tiny dataset made the way the nodes make it: sample, render, plan (weights are stand-ins).
DatasetContents make_contents(std::uint64_t seed) {
  const auto& set = scene_test::cubes();
  DatasetContents c;
  c.object_set = set.name;
  for (const auto& k : set.classes) {
    c.class_names.push_back(k.name);
    c.class_labels.push_back(k.label);
  }
  SamplerConfig scfg;
  scfg.workspace.image_size = 32;
  PlannerConfig pcfg;
  pcfg.samples = 20;
  c.camera = scfg.workspace.camera();
  c.table = scfg.workspace.table;
  c.start = scfg.workspace.start;
  c.attributes["seed"] = std::to_string(seed);
  int tick = 0;
  for (const auto& [name, n] :
       std::vector<std::pair<std::string, int>>{{"train", 4}, {"val", 2}, {"test", 3}}) {
    DatasetSplit s;
    s.name = name;
    s.phase = Eigen::VectorXd::LinSpaced(pcfg.samples, 0, 1);
    s.weights_position.space = "position";
    s.weights_position.attributes = {{"kernels", 3}, {"dims", 3}};
    s.weights_force.space = "force";
    for (int i = 0; i < n; ++i, ++tick) {
      const auto sc = sample_scene(set, scfg, seed * 1000 + tick);
      const auto r = render_scene(sc.scene, sc.task.target_class, RenderConfig(), tick);
      const auto d = plan_demonstration(sc.scene, sc.task.target_class, pcfg, tick);
      const Eigen::VectorXd wp = Eigen::VectorXd::LinSpaced(9, tick, tick + 1);
      const Eigen::VectorXd wf = -wp;
      s.append(r.image.rgb, r.mask, sc.task.target_class, d.positions, wp, wf, d.goal, r.bbox,
               sc.scene);
    }
    c.splits.push_back(std::move(s));
  }
  return c;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const cmpflow::Error& e) {
    return e.what();
  }
  return "";
}

TEST(Dataset, WrittenAndReadBackIdentical) {
  const fs::path file = temp_dir() / "roundtrip.h5";
  const DatasetContents c = make_contents(1);
  const Dataset d = write_dataset(file, c);
  EXPECT_EQ(d.splits, (std::vector<std::string>{"train", "val", "test"}));
  EXPECT_EQ(d.counts, (std::vector<std::int64_t>{4, 2, 3}));
  EXPECT_EQ(d.count("val"), 2);
  EXPECT_EQ(d.samples, 20);
  EXPECT_EQ(d.image_width, 32);
  EXPECT_NE(d.summary().find("train 4"), std::string::npos);
  const DatasetContents back = read_dataset(file);
  EXPECT_EQ(back.object_set, c.object_set);
  EXPECT_EQ(back.class_names, c.class_names);
  EXPECT_EQ(back.class_labels, c.class_labels);
  EXPECT_TRUE(back.camera == c.camera);
  EXPECT_TRUE(back.table == c.table);
  EXPECT_EQ(back.start, c.start);
  EXPECT_EQ(back.attributes.at("seed"), "1");
  ASSERT_EQ(back.splits.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& a = c.splits[k];
    const auto& b = back.splits[k];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.images, b.images);
    EXPECT_EQ(a.masks, b.masks);
    EXPECT_EQ(a.tasks, b.tasks);
    EXPECT_EQ(a.phase, b.phase);
    ASSERT_EQ(a.trajectories.size(), b.trajectories.size());
    for (std::size_t i = 0; i < a.trajectories.size(); ++i)
      EXPECT_EQ(a.trajectories[i], b.trajectories[i]);
    EXPECT_EQ(a.weights_position.values, b.weights_position.values);
    EXPECT_EQ(b.weights_position.space, "position");
    EXPECT_EQ(b.weights_position.attributes.at("kernels"), 3.0);
    EXPECT_EQ(a.weights_force.values, b.weights_force.values);
    EXPECT_EQ(a.goals, b.goals);
    EXPECT_EQ(a.bboxes, b.bboxes);
    ASSERT_EQ(a.scenes.size(), b.scenes.size());
    for (std::size_t i = 0; i < a.scenes.size(); ++i) EXPECT_TRUE(a.scenes[i] == b.scenes[i]) << i;
  }
  const DatasetSplit val = read_split(file, "val");
  EXPECT_EQ(val.size(), 2);
  EXPECT_EQ(cv::norm(val.image(1), c.splits[1].image(1), cv::NORM_INF), 0.0);
}

TEST(Dataset, SameContentsSameBytes) {
  const fs::path a = temp_dir() / "a.h5", b = temp_dir() / "b.h5";
  write_dataset(a, make_contents(2));
  write_dataset(b, make_contents(2));
  EXPECT_EQ(bytes(a), bytes(b));
  write_dataset(b, make_contents(3));
  EXPECT_NE(bytes(a), bytes(b));
}

TEST(Dataset, BadFilesAreClearErrors) {
  const fs::path dir = temp_dir();
  const fs::path file = dir / "good.h5";
  write_dataset(file, make_contents(4));
  EXPECT_NE(error_of([&] {
              read_split(file, "validation");
            }).find("has no split 'validation'; it has: train, val, test"),
            std::string::npos);
  EXPECT_NE(error_of([&] { open_dataset(dir / "nope.h5"); }).find("does not exist"),
            std::string::npos);
  // Truncated: the first half of a good file.
  const std::string all = bytes(file);
  {
    std::ofstream out(dir / "truncated.h5", std::ios::binary);
    out.write(all.data(), static_cast<std::streamsize>(all.size() / 2));
  }
  const std::string trunc = error_of([&] { read_split(dir / "truncated.h5", "train"); });
  EXPECT_NE(trunc.find("truncated"), std::string::npos) << trunc;
  {
    std::ofstream out(dir / "text.h5");
    out << "not a dataset\n";
  }
  EXPECT_NE(error_of([&] { open_dataset(dir / "text.h5"); }).find("not an HDF5 file"),
            std::string::npos);
  // Another format version.
  fs::copy_file(file, dir / "v2.h5", fs::copy_options::overwrite_existing);
  {
    H5::H5File f((dir / "v2.h5").string(), H5F_ACC_RDWR);
    H5::Group root = f.openGroup("/");
    std::int64_t v = 2;
    root.openAttribute("format_version").write(H5::PredType::NATIVE_INT64, &v);
  }
  const std::string v2 = error_of([&] { open_dataset(dir / "v2.h5"); });
  EXPECT_NE(v2.find("format version 2, this build reads version 1"), std::string::npos) << v2;
  // A foreign HDF5 file.
  { H5::H5File f((dir / "foreign.h5").string(), H5F_ACC_TRUNC); }
  EXPECT_NE(error_of([&] { open_dataset(dir / "foreign.h5"); }).find("not a cmpflow dataset"),
            std::string::npos);
  // A split whose array went missing.
  fs::copy_file(file, dir / "hole.h5", fs::copy_options::overwrite_existing);
  {
    H5::H5File f((dir / "hole.h5").string(), H5F_ACC_RDWR);
    f.unlink("/test/goals");
  }
  EXPECT_NE(
      error_of([&] { read_split(dir / "hole.h5", "test"); }).find("missing array 'test/goals'"),
      std::string::npos);
}

TEST(Dataset, InconsistentContentsAreRefusedAndNothingIsLeft) {
  const fs::path dir = temp_dir() / "refused";
  fs::create_directories(dir);
  DatasetContents c = make_contents(5);
  c.splits[1].name = "train";
  EXPECT_NE(error_of([&] { write_dataset(dir / "x.h5", c); }).find("given twice"),
            std::string::npos);
  c = make_contents(5);
  c.splits[0].goals.conservativeResize(2, 3);
  EXPECT_NE(error_of([&] { write_dataset(dir / "x.h5", c); }).find("goals must be N x 3"),
            std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir));
  DatasetSplit s;
  EXPECT_NE(error_of([&] {
              s.append(cv::Mat(8, 8, CV_8UC1), cv::Mat(8, 8, CV_8UC1), 0, Eigen::MatrixXd(3, 3), {},
                       {}, {}, {}, Scene());
            }).find("8-bit RGB"),
            std::string::npos);
}

}  // namespace
