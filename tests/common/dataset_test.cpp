// cmpflow_dataset on contents made here by hand (no scene library): a written file reads back
// identical, the same contents give the same bytes, a missing file and a missing split are clear
// errors, the Dataset handle survives the cache (the file attached to the entry), and box_mask
// fills the box. Links cmpflow_dataset alone (HDF5 is its private dependency).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <cmpflow/archive.hpp>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/dataset/register.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/registry.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <sstream>

#include "support/sample_dataset.hpp"
#include "support/scratch.hpp"

namespace cmpflow::common {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path temp_dir() {
  const fs::path d =
      cmpflow::test_support::scratch_dir("common_dataset_test");
  fs::create_directories(d);
  return d;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

DatasetContents contents(int seed) { return cmpflow::test_support::sample_dataset(seed); }

TEST(Dataset, WrittenAndReadBackIdentical) {
  const fs::path file = temp_dir() / "roundtrip.h5";
  const DatasetContents c = contents(1);
  const Dataset d = write_dataset(file, c);
  EXPECT_EQ(d.splits, (std::vector<std::string>{"train", "test"}));
  EXPECT_EQ(d.counts, (std::vector<std::int64_t>{3, 2}));
  EXPECT_EQ(d.samples, 5);
  EXPECT_EQ(d.summary(), "blocks: train 3, test 2; 12x8 px; T=5; 2 classes");
  const DatasetContents back = read_dataset(file);
  EXPECT_EQ(back.class_names, c.class_names);
  EXPECT_TRUE(back.camera == c.camera);
  EXPECT_TRUE(back.table == c.table);
  ASSERT_EQ(back.splits.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& a = c.splits[k];
    const auto& b = back.splits[k];
    EXPECT_EQ(a.images, b.images);
    EXPECT_EQ(a.masks, b.masks);
    EXPECT_EQ(a.tasks, b.tasks);
    EXPECT_EQ(a.trajectories, b.trajectories);
    EXPECT_EQ(a.weights_position.values, b.weights_position.values);
    EXPECT_EQ(a.weights_force.values, b.weights_force.values);
    EXPECT_EQ(a.goals, b.goals);
    EXPECT_EQ(a.bboxes, b.bboxes);
    ASSERT_EQ(a.scenes.size(), b.scenes.size());
    for (std::size_t i = 0; i < a.scenes.size(); ++i) EXPECT_TRUE(a.scenes[i] == b.scenes[i]) << i;
  }
  EXPECT_EQ(read_split(file, "test").image(1).at<cv::Vec3b>(0, 0), cv::Vec3b(1, 10, 7));
}

TEST(Dataset, SameContentsSameBytesAndClearErrors) {
  const fs::path a = temp_dir() / "a.h5", b = temp_dir() / "b.h5";
  write_dataset(a, contents(2));
  write_dataset(b, contents(2));
  EXPECT_EQ(bytes(a), bytes(b));
  EXPECT_THAT(error_of([&] { read_split(a, "val"); }),
              HasSubstr("has no split 'val'; it has: train, test"));
  EXPECT_THAT(error_of([&] { open_dataset(temp_dir() / "nope.h5"); }), HasSubstr("does not exist"));
}

// A file whose object offsets are negative (or run backwards) is refused with the dataset's name,
// not read out of bounds (it was a heap-buffer-overflow).
TEST(Dataset, BadObjectOffsetsAreRefused) {
  const fs::path file = temp_dir() / "offsets.h5";
  write_dataset(file, contents(2));
  auto set_offsets = [&](std::vector<std::int64_t> start) {
    H5::H5File f(file.string(), H5F_ACC_RDWR);
    H5::DataSet ds = f.openDataSet("/train/scenes/object_start");
    ds.write(start.data(), H5::PredType::NATIVE_INT64);
  };
  H5::H5File probe(file.string(), H5F_ACC_RDONLY);
  const auto n = probe.openDataSet("/train/scenes/object_start").getSpace().getSimpleExtentNpoints();
  probe.close();
  std::vector<std::int64_t> negative(static_cast<std::size_t>(n), -4);
  set_offsets(negative);
  EXPECT_THAT(error_of([&] { read_split(file, "train"); }),
              HasSubstr("object_start' runs from -4"));
  std::vector<std::int64_t> backwards(static_cast<std::size_t>(n), 0);
  backwards[1] = 3;  // 0, 3, 0, ...: falls
  set_offsets(backwards);
  EXPECT_THAT(error_of([&] { read_split(file, "train"); }), HasSubstr("not monotone"));
}

// Found by tests/fuzz/dataset_fuzz: numbers of the file that become ints (the camera's size, the
// class count, an object's class) were cast unchecked, undefined behaviour for NaN or 1e300.
TEST(Dataset, NumbersThatAreNotIntsAreRefused) {
  const fs::path file = temp_dir() / "numbers.h5";
  const auto with = [&](const std::function<void(H5::H5File&)>& edit) {
    write_dataset(file, contents(2));
    H5::H5File f(file.string(), H5F_ACC_RDWR);
    edit(f);
  };
  const auto set_intrinsic = [&](double width) {
    with([&](H5::H5File& f) {
      H5::Attribute a = f.openGroup("/").openAttribute("camera_intrinsics");
      std::vector<double> v(6);
      a.read(H5::PredType::NATIVE_DOUBLE, v.data());
      v[0] = width;
      a.write(H5::PredType::NATIVE_DOUBLE, v.data());
    });
  };
  set_intrinsic(1e300);
  EXPECT_THAT(error_of([&] { open_dataset(file); }),
              HasSubstr("the camera's width (camera_intrinsics[0]) is 1e+300, not a whole number"));
  set_intrinsic(std::nan(""));
  EXPECT_THAT(error_of([&] { read_dataset(file); }), HasSubstr("not a whole number"));
  // Found by the long dataset_fuzz run: a 0-pixel camera and empty images made DatasetSplit::image
  // copy from a null pointer.
  set_intrinsic(0);
  EXPECT_THAT(error_of([&] { read_dataset(file); }),
              HasSubstr("the camera is 0x8 px (camera_intrinsics); images need a pixel at least"));
  with([](H5::H5File& f) {
    const std::int64_t classes = (std::int64_t{1} << 32) + 2;  // 2 once cut to an int
    f.openGroup("/").openAttribute("num_classes").write(H5::PredType::NATIVE_INT64, &classes);
  });
  EXPECT_THAT(error_of([&] { open_dataset(file); }),
              HasSubstr("attribute 'num_classes' is 4294967298, not a whole number"));
  with([](H5::H5File& f) {
    H5::DataSet ds = f.openDataSet("/train/scenes/objects");
    std::vector<hsize_t> dims(2);
    ds.getSpace().getSimpleExtentDims(dims.data());
    std::vector<double> rows(dims[0] * dims[1]);
    ds.read(rows.data(), H5::PredType::NATIVE_DOUBLE);
    rows[2] = -1e20;  // the first object's class
    ds.write(rows.data(), H5::PredType::NATIVE_DOUBLE);
  });
  EXPECT_THAT(error_of([&] { read_split(file, "train"); }),
              HasSubstr("scene 0's object class is -1e+20, not a whole number"));
}

TEST(Dataset, TheHandleSurvivesTheCache) {
  Registry registry;
  registry.register_in_process("dataset", [](Registrar& r) { register_dataset_type(r); });
  const fs::path entry = temp_dir() / "entry";
  fs::create_directories(entry);
  const Dataset d = write_dataset(temp_dir() / "cached.h5", contents(3));
  std::ostringstream out;
  OutArchive oa(out, entry);
  registry.type("Dataset").save(&d, oa);
  std::istringstream in(out.str());
  InArchive ia(in, entry, "Dataset");
  const auto p = registry.type("Dataset").load(ia);
  const Dataset& back = *static_cast<const Dataset*>(p.get());
  EXPECT_EQ(back.summary(), d.summary());
  EXPECT_EQ(bytes(back.path), bytes(d.path));
}

TEST(Dataset, BoxMaskFillsTheInclusiveBox) {
  const cv::Mat m = box_mask(Eigen::Vector4d(1, 0, 2, 1), 3, 4);
  EXPECT_EQ(cv::countNonZero(m), 4);
  EXPECT_EQ(m.at<std::uint8_t>(1, 2), 1);
  EXPECT_EQ(m.at<std::uint8_t>(2, 2), 0);
}

}  // namespace
}  // namespace cmpflow::common
