// cmpflow_types: the value types' serializers (what the cache stores) and the one Eigen / cv::Mat
// layout they share (archive_eigen.hpp): round trips, and clear errors for another layout
// version, a truncated entry and corrupt sizes. Registered in-process: this links cmpflow_types
// and the framework only.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmpflow/archive.hpp>
#include <cmpflow/registry.hpp>
#include <cmpflow/types/archive_eigen.hpp>
#include <cmpflow/types/camera.hpp>
#include <cmpflow/types/crop.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/outcome.hpp>
#include <cmpflow/types/reach_map.hpp>
#include <cmpflow/types/register.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cmpflow/types/weights.hpp>
#include <cstring>
#include <sstream>

namespace cmpflow::common {
namespace {

using ::testing::HasSubstr;

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();  // lives as long as the values made through it
    reg->register_in_process("types", [](Registrar& registrar) { register_types(registrar); });
    return reg;
  }();
  return *r;
}

template <class T>
std::string save(const std::string& type, const T& object) {
  std::ostringstream out;
  OutArchive a(out, std::filesystem::temp_directory_path());
  registry().type(type).save(&object, a);
  return out.str();
}

template <class T>
T load(const std::string& type, const std::string& bytes) {
  std::istringstream in(bytes);
  InArchive a(in, std::filesystem::temp_directory_path(), type);
  const auto p = registry().type(type).load(a);
  return *static_cast<const T*>(p.get());
}

std::string load_error(const std::string& type, const std::string& bytes) {
  try {
    std::istringstream in(bytes);
    InArchive a(in, std::filesystem::temp_directory_path(), type);
    registry().type(type).load(a);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MotionTypes, RoundTrip) {
  common::Trajectory t;
  t.phase = Eigen::VectorXd::LinSpaced(7, 0.0, 1.0);
  t.positions = Eigen::MatrixXd::Random(7, 3);
  t.times = 2.0 * t.phase;
  const auto t2 = load<common::Trajectory>("Trajectory", save("Trajectory", t));
  EXPECT_EQ(t2.phase, t.phase);
  EXPECT_EQ(t2.positions, t.positions);
  EXPECT_EQ(t2.times, t.times);

  common::Weights w;
  w.w = Eigen::VectorXd::Random(20);
  w.basis = {10, 0.8, 2};
  w.space = common::Space::kForce;
  w.stiffness = 100;
  w.damping = 20;
  w.min_jerk_reference = true;
  const auto w2 = load<common::Weights>("Weights", save("Weights", w));
  EXPECT_EQ(w2.w, w.w);
  EXPECT_EQ(w2.basis, w.basis);
  EXPECT_EQ(w2.space, w.space);
  EXPECT_EQ(w2.stiffness, 100);
  EXPECT_EQ(w2.damping, 20);
  EXPECT_TRUE(w2.min_jerk_reference);

  common::WeightDistribution d;
  d.mean = Eigen::VectorXd::Random(4);
  d.cov = Eigen::MatrixXd::Identity(4, 4) * 0.3;
  d.basis = {2, 1.0, 2};
  d.observation_variance = 2e-6;
  d.min_jerk_reference = true;
  const auto d2 =
      load<common::WeightDistribution>("WeightDistribution", save("WeightDistribution", d));
  EXPECT_EQ(d2.mean, d.mean);
  EXPECT_EQ(d2.cov, d.cov);
  EXPECT_EQ(d2.observation_variance, 2e-6);
  EXPECT_TRUE(d2.min_jerk_reference);

  common::Goal g;
  g.position = Eigen::Vector3d(0.7, 0.1, -0.1);
  g.source = common::GoalSource::kLocalization;
  const auto g2 = load<common::Goal>("Goal", save("Goal", g));
  EXPECT_EQ(g2.position, g.position);
  EXPECT_EQ(g2.source, common::GoalSource::kLocalization);
}

TEST(MotionTypes, OtherVersionTruncatedOrCorruptEntriesAreErrors) {
  common::Weights w;
  w.w = Eigen::VectorXd::Random(30);
  w.basis = {15, 1.5, 2};
  std::string bytes = save("Weights", w);
  std::string v9 = bytes;
  v9[0] = 9;
  EXPECT_EQ(load_error("Weights", v9),
            "cached Weights has layout version 9, this build reads version 3; rerun the node "
            "(--rerun) or clear the cache");
  EXPECT_THAT(load_error("Weights", bytes.substr(0, bytes.size() - 5)),
              ::testing::Not(HasSubstr("no error")));
  // Weights whose count does not match the basis.
  w.basis = {15, 1.5, 3};
  EXPECT_EQ(load_error("Weights", save("Weights", w)),
            "cached Weights is corrupt: 30 weights for 15 kernels x 3 dims; clear the cache");
  common::Goal g;
  g.position = Eigen::Vector3d::Zero();
  std::string gb = save("Goal", g);
  gb[gb.size() - 4] = 7;  // the source enum
  EXPECT_EQ(load_error("Goal", gb), "cached Goal has an unknown source (7); clear the cache");
}

TEST(SceneTypes, RoundTrip) {
  Scene s;
  s.table.centre = Eigen::Vector2d(0.6, 0.2);
  s.table.z = -0.1;
  s.object_set = "cubes";
  s.num_classes = 9;
  SceneObject o;
  o.id = 0;
  o.class_index = 4;
  o.class_name = "5";
  o.shape = Shape::kCylinder;
  o.size = Eigen::Vector3d(0.05, 0.05, 0.12);
  o.position = Eigen::Vector3d(0.7, 0.3, -0.09);
  o.yaw = 0.4;
  o.label = "5";
  s.objects = {o};
  s.camera = Camera::look_at({0.3, 0.3, 0.6}, {0.65, 0.3, -0.155}, {1, 0, 0}, 60, 32, 24);
  s.start = Eigen::Vector3d(0.5, 0.4, 0.1);
  s.seed = 77;
  s.rejected = 3;
  EXPECT_EQ(load<Scene>("Scene", save("Scene", s)), s);
  EXPECT_EQ(load<Camera>("Camera", save("Camera", s.camera)), s.camera);

  Image im;
  im.camera = s.camera;
  im.rgb = cv::Mat(24, 32, CV_8UC3, cv::Scalar(10, 20, 30));
  im.rgb.at<cv::Vec3b>(5, 7) = cv::Vec3b(1, 2, 3);
  im.target_mask = cv::Mat::zeros(24, 32, CV_8UC1);
  im.target_mask.at<std::uint8_t>(5, 7) = 1;
  im.target_box = Eigen::Vector4d(7, 5, 7, 5);
  const auto im2 = load<Image>("Image", save("Image", im));
  EXPECT_EQ(im2.camera, im.camera);
  EXPECT_EQ(cv::norm(im2.rgb, im.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(im2.rgb.type(), CV_8UC3);
  ASSERT_TRUE(im2.has_target());
  EXPECT_EQ(cv::norm(im2.target_mask, im.target_mask, cv::NORM_INF), 0.0);
  EXPECT_EQ(im2.target_box, im.target_box);
  Image plain;
  plain.rgb = cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 1, 1));
  EXPECT_FALSE(load<Image>("Image", save("Image", plain)).has_target());

  Task t{3, 9, "4"};
  EXPECT_EQ(load<Task>("Task", save("Task", t)), t);
}

TEST(CropSet, RoundTripAndCorruptCounts) {
  CropSet c;
  c.spec = {6.0, 0.1};
  Image crop;
  crop.camera = Camera::look_at({0.3, 0.3, 0.6}, {0.65, 0.3, -0.155}, {1, 0, 0}, 60, 32, 24);
  crop.rgb = cv::Mat(24, 32, CV_8UC3, cv::Scalar(10, 20, 30));
  crop.rgb.at<cv::Vec3b>(3, 4) = cv::Vec3b(9, 8, 7);
  Image empty;  // a crop of nothing perceived
  c.splits = {{"train", {crop, empty}, {Eigen::Vector3d(0.7, 0.2, -0.1), Eigen::Vector3d(0.6, 0.3, -0.1)}},
              {"val", {}, {}}};
  const auto back = load<CropSet>("CropSet", save("CropSet", c));
  EXPECT_EQ(back.spec.factor, 6.0);
  EXPECT_EQ(back.spec.window, 0.1);
  ASSERT_EQ(back.splits.size(), 2u);
  const auto& train = back.split("train");
  ASSERT_EQ(train.crops.size(), 2u);
  EXPECT_EQ(cv::norm(train.crops[0].rgb, crop.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(train.crops[0].camera, crop.camera);
  EXPECT_TRUE(train.crops[1].rgb.empty());
  EXPECT_EQ(train.centres[1], Eigen::Vector3d(0.6, 0.3, -0.1));
  EXPECT_TRUE(back.split("val").crops.empty());
  EXPECT_THAT([&] {
    try {
      back.split("test");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }(), HasSubstr("no split 'test' (they hold: train, val)"));
  // A count larger than the entry is refused before anything is allocated.
  std::string bytes = save("CropSet", c);
  const std::uint64_t huge = std::uint64_t{1} << 40;
  std::memcpy(bytes.data() + 4 + 16, &huge, sizeof huge);  // the number of splits
  EXPECT_THAT(load_error("CropSet", bytes), HasSubstr("CropSet"));
  // Crops and centres that disagree are not saved.
  c.splits[0].centres.pop_back();
  EXPECT_THROW(save("CropSet", c), Error);
}

TEST(OutcomeAndReachMap, RoundTrip) {
  Outcome o;
  o.episode = 12;
  o.label = "cmp";
  o.target_class = 2;
  o.verdict = Verdict::kUnfeasible;
  o.reason = "waypoint 3 has no IK solution";
  o.failed_waypoint = 3;
  o.touched = {"cube 4"};
  o.approach_error_m = 0.01;
  o.planned = Eigen::MatrixXd::Random(5, 3);
  o.executed = Eigen::MatrixXd::Random(0, 3);
  o.joints = Eigen::MatrixXd::Random(4, 7);
  o.sim_seconds = 2.5;
  const auto o2 = load<Outcome>("Outcome", save("Outcome", o));
  EXPECT_EQ(o2.verdict, Verdict::kUnfeasible);
  EXPECT_EQ(o2.reason, o.reason);
  EXPECT_EQ(o2.touched, o.touched);
  EXPECT_EQ(o2.planned, o.planned);
  EXPECT_EQ(o2.executed.rows(), 0);
  EXPECT_EQ(o2.executed.cols(), 3);
  EXPECT_EQ(o2.joints, o.joints);
  EXPECT_EQ(std::string(to_string(o2.verdict)), "unfeasible");

  ReachMap m;
  m.origin = Eigen::Vector3d(0.3, -0.2, -0.1);
  m.nx = 2, m.ny = 1, m.nz = 2;
  m.reachable = {1, 0, 1, 1};
  m.lift = 0.1;
  m.robot = "test arm";
  const auto m2 = load<ReachMap>("ReachMap", save("ReachMap", m));
  EXPECT_EQ(m2.origin, m.origin);
  EXPECT_EQ(m2.step, m.step);
  EXPECT_EQ(m2.reachable, m.reachable);
  EXPECT_EQ(m2.robot, "test arm");
}

// The shared layout itself: rows and cols (uint64), column-major coefficients; a fixed-size
// matrix must come back at its size; a cv::Mat must have the expected type.
TEST(ArchiveEigen, OneLayoutForEveryShape) {
  std::ostringstream out;
  OutArchive a(out, std::filesystem::temp_directory_path());
  Eigen::Matrix<double, 2, 3> m;
  m << 1, 2, 3, 4, 5, 6;
  save_matrix(a, m);
  const std::string bytes = out.str();
  ASSERT_EQ(bytes.size(), 2 * sizeof(std::uint64_t) + 6 * sizeof(double));
  std::uint64_t dims[2];
  double coeffs[6];
  std::memcpy(dims, bytes.data(), sizeof dims);
  std::memcpy(coeffs, bytes.data() + sizeof dims, sizeof coeffs);
  EXPECT_EQ(dims[0], 2u);
  EXPECT_EQ(dims[1], 3u);
  EXPECT_EQ(coeffs[1], 4.0);  // column-major: (1, 0) follows (0, 0)

  auto read = [&](auto tag, const std::string& b) {
    std::istringstream in(b);
    InArchive ia(in, std::filesystem::temp_directory_path(), "test");
    return load_matrix<decltype(tag)>(ia, "Thing", "m");
  };
  EXPECT_EQ(read(Eigen::MatrixXd(), bytes), m);
  EXPECT_EQ((read(Eigen::Matrix<double, 2, 3>(), bytes)), m);
  try {
    read(Eigen::Vector3d(), bytes);
    ADD_FAILURE() << "a 2 x 3 matrix was read as a 3-vector";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "cached Thing is corrupt: m is 2 x 3, expected 3 x 1; clear the cache");
  }

  std::ostringstream mat_out;
  OutArchive ma(mat_out, std::filesystem::temp_directory_path());
  save_mat(ma, cv::Mat(2, 3, CV_8UC1, cv::Scalar(9)));
  std::istringstream mat_in(mat_out.str());
  InArchive mi(mat_in, std::filesystem::temp_directory_path(), "test");
  try {
    load_mat(mi, CV_8UC3, "Image", "rgb");
    ADD_FAILURE() << "a CV_8UC1 matrix was read as CV_8UC3";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cached Image is corrupt: rgb is 2x3 of OpenCV type 0"));
  }
}

// Found by tests/fuzz/archive_fuzz: a 2^32 x 2^32 matrix passed the size check (the product wrapped
// to 0) and Eigen threw a bare std::bad_alloc.
TEST(ArchiveEigen, ASizeWhoseProductWrapsIsAnError) {
  const std::uint64_t dims[2] = {std::uint64_t{1} << 32, std::uint64_t{1} << 32};
  std::istringstream in(std::string(reinterpret_cast<const char*>(dims), sizeof dims));
  InArchive ia(in, std::filesystem::temp_directory_path(), "test");
  try {
    load_matrix<Eigen::MatrixXd>(ia, "Thing", "m");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "cached Thing is corrupt: m is 4294967296 x 4294967296; clear the cache");
  }
}

}  // namespace
}  // namespace cmpflow::common
