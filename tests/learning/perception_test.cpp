// The grasp perception (kind "perception"): its labels from the scenes (the yaw modulo the shape's
// symmetry, the neighbours' silhouettes without the target), and a tiny training on boxes drawn
// at random yaws under a top-down camera: the loss falls, the yaw is read back within tolerance,
// the neighbours are found, and a task class the image does not show is "not found".
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/error.hpp>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cmpflow/learning/learning.hpp"
#include "synthetic.hpp"

namespace {

namespace fs = std::filesystem;
using cmpflow::common::Scene;
using cmpflow::common::SceneObject;
using cmpflow::common::Shape;
using namespace cmpflow::learning;

constexpr int kSize = 48;

// A box of class k standing on the table (z = 0) at pixel (u, v) of the test camera, turned by yaw.
SceneObject box_at(int k, double u, double v, double yaw, const Eigen::Vector3d& size) {
  SceneObject o;
  o.id = k;
  o.class_index = k;
  o.shape = Shape::kBox;
  o.size = size;
  o.position = learning_test::test_camera(kSize).unproject({u, v}, 0.5 * size.z());
  o.yaw = yaw;
  return o;
}

// The image of a scene: each object's top face, filled in its class colour, on the blue table.
cv::Mat draw(const Scene& s) {
  cv::Mat rgb(kSize, kSize, CV_8UC3, cv::Scalar(30, 60, 170));
  for (const SceneObject& o : s.objects) {
    std::vector<cv::Point> face;
    const double c = std::cos(o.yaw), si = std::sin(o.yaw);
    for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      const double x = 0.5 * sx * o.size.x(), y = 0.5 * sy * o.size.y();
      const Eigen::Vector3d p =
          o.position + Eigen::Vector3d(c * x - si * y, si * x + c * y, 0.5 * o.size.z());
      const Eigen::Vector2d px = s.camera.project(p);
      face.emplace_back(static_cast<int>(std::lround(px.x() * 16)),
                        static_cast<int>(std::lround(px.y() * 16)));
    }
    cv::fillConvexPoly(rgb, face, learning_test::kColours[o.class_index], cv::LINE_AA, 4);
  }
  return rgb;
}

// n scenes: a long box of class 0 (the target, at a random yaw) and a cube of class 1 apart.
cmpflow::common::DatasetSplit boxes_split(const std::string& name, int n, std::uint64_t seed) {
  cmpflow::common::DatasetSplit split;
  split.name = name;
  split.phase = Eigen::VectorXd::LinSpaced(10, 0, 1);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> place(12, kSize - 12), turn(-M_PI, M_PI);
  for (int i = 0; i < n; ++i) {
    Scene s;
    s.camera = learning_test::test_camera(kSize);
    s.num_classes = 2;
    s.table.z = 0.0;
    const double u = place(rng), v = place(rng);
    s.objects.push_back(box_at(0, u, v, turn(rng), {0.09, 0.27, 0.04}));
    // The cube in the opposite quadrant, so the two never overlap.
    s.objects.push_back(box_at(1, kSize - u, kSize - v, turn(rng), {0.14, 0.14, 0.04}));
    const cv::Mat rgb = draw(s);
    const Eigen::Vector2d px = s.camera.project(s.objects[0].position);
    const Eigen::Vector4d box(px.x() - 6, px.y() - 6, px.x() + 6, px.y() + 6);
    cv::Mat mask = cv::Mat::zeros(kSize, kSize, CV_8UC1);
    Eigen::MatrixXd traj = Eigen::MatrixXd::Zero(10, 3);
    const Eigen::Vector3d goal = cmpflow::common::grasp_point(s.objects[0]);
    traj.row(9) = goal.transpose();
    split.append(rgb, mask, 0, traj, Eigen::VectorXd(), Eigen::VectorXd(), goal, box, s);
  }
  return split;
}

// The difference of two yaws modulo `period`, in degrees (0 .. period / 2).
double yaw_error_deg(double a, double b, double period) {
  const double d = std::remainder(a - b, period);
  return std::abs(d) * 180.0 / M_PI;
}

TEST(PerceptionLabels, TheYawIsLabelledModuloTheShapesSymmetry) {
  EXPECT_EQ(cmpflow::common::yaw_symmetry(Shape::kBox, {0.05, 0.05, 0.05}), 4);
  EXPECT_EQ(cmpflow::common::yaw_symmetry(Shape::kBox, {0.05, 0.08, 0.05}), 2);
  EXPECT_EQ(cmpflow::common::yaw_symmetry(Shape::kCylinder, {0.06, 0.06, 0.1}), 0);
  auto label_of = [](double yaw, const Eigen::Vector3d& size) {
    cmpflow::common::DatasetSplit split;
    split.name = "one";
    split.phase = Eigen::VectorXd::LinSpaced(10, 0, 1);
    Scene s;
    s.camera = learning_test::test_camera(kSize);
    s.num_classes = 2;
    s.objects = {box_at(0, 20, 20, yaw, size)};
    cv::Mat mask = cv::Mat::zeros(kSize, kSize, CV_8UC1);
    split.append(draw(s), mask, 0, Eigen::MatrixXd::Zero(10, 3), Eigen::VectorXd(),
                 Eigen::VectorXd(), Eigen::Vector3d::Zero(), Eigen::Vector4d(18, 18, 22, 22), s);
    const Examples e = make_examples(split, s.camera, 2, kSize, "perception");
    return Eigen::Vector2f(e.yaw_labels.row(0).transpose());
  };
  const Eigen::Vector3d cube(0.1, 0.1, 0.1), box(0.1, 0.2, 0.1);
  // A cube's yaw and yaw + 90 degrees are the same answer; a box's only every 180 degrees.
  EXPECT_LT((label_of(0.3, cube) - label_of(0.3 + M_PI / 2, cube)).norm(), 1e-5);
  EXPECT_GT((label_of(0.3, box) - label_of(0.3 + M_PI / 2, box)).norm(), 1.0);
  EXPECT_LT((label_of(0.3, box) - label_of(0.3 + M_PI, box)).norm(), 1e-5);
  EXPECT_NEAR(label_of(0.3, box).norm(), 1.0, 1e-5);
}

TEST(PerceptionLabels, NeighboursSilhouettesLeaveTheTargetOut) {
  const auto split = boxes_split("train", 4, 3);
  const Examples e = make_examples(split, split.scenes[0].camera, 2, kSize, "perception");
  ASSERT_EQ(e.neighbour_masks.size(), 4u * kSize * kSize);
  for (int i = 0; i < 4; ++i) {
    const Scene& s = split.scenes[i];
    const Eigen::Vector2d target = s.camera.project(s.objects[0].position);
    const Eigen::Vector2d other = s.camera.project(s.objects[1].position);
    auto at = [&](const Eigen::Vector2d& p) {
      return e.neighbour_masks[i * kSize * kSize + std::lround(p.y()) * kSize + std::lround(p.x())];
    };
    EXPECT_EQ(at(target), 0) << "scene " << i;
    EXPECT_EQ(at(other), 255) << "scene " << i;
  }
  EXPECT_EQ(e.class_shapes[0].substr(0, 4), "box ");
  EXPECT_EQ(e.table_z, 0.0);
  // Without its scenes a split has no labels: a clear error.
  auto bare = split;
  bare.scenes.clear();
  EXPECT_THROW(make_examples(bare, split.scenes[0].camera, 2, kSize, "perception"), cmpflow::Error);
}

TEST(Training, PerceptionLearnsTheYawAndTheNeighbours) {
  const auto train_split = boxes_split("train", 384, 11);
  const auto val_split = boxes_split("val", 64, 12);
  const auto camera = train_split.scenes[0].camera;
  const Examples train = make_examples(train_split, camera, 2, kSize, "perception");
  const Examples val = make_examples(val_split, camera, 2, kSize, "perception");
  NetConfig c;
  c.kind = "perception";
  c.channels = 16;
  TrainOptions o;
  o.epochs = 30;
  o.patience = 30;
  o.lr = 3e-3;
  o.batch = 32;
  o.seed = 7;
  o.threads = 1;
  const fs::path dir =
      fs::temp_directory_path() / ("cmpflow_perception_" + std::to_string(::getpid()));
  const TrainReport r = cmpflow::learning::train(c, train, val, o, dir);
  ASSERT_GT(r.step_losses.size(), 20u);
  EXPECT_LT(r.step_losses.back(), 0.5 * r.step_losses.front());
  // Read back through the Predictor, on validation images.
  const auto p = Predictor::load(r.model, "perception");
  std::vector<double> errors;
  int with_neighbours = 0;
  for (int i = 0; i < val_split.size(); ++i) {
    const cmpflow::common::Perception seen = p->perceive(val_split.image(i), camera, 0);
    ASSERT_TRUE(seen.found) << seen.reason;
    errors.push_back(yaw_error_deg(seen.target.yaw, val_split.scenes[i].objects[0].yaw, M_PI));
    for (const auto& n : seen.neighbours) {
      const Eigen::Vector3d cube = val_split.scenes[i].objects[1].position;
      with_neighbours += (n.position.head<2>() - cube.head<2>()).norm() < 0.05;
    }
  }
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  std::printf(
      "perception on %zu validation images: yaw error median %.1f deg, p90 %.1f deg; "
      "the neighbour found near the cube in %d\n",
      errors.size(), median, errors[errors.size() * 9 / 10], with_neighbours);
  EXPECT_LT(median, 15.0);
  EXPECT_GE(with_neighbours, static_cast<int>(val_split.size() * 3 / 4));
  EXPECT_EQ(p->perceive(val_split.image(0), camera, 0).source.rfind("learned perception", 0), 0u);
  EXPECT_THROW(p->perceive(val_split.image(0), camera, 5), cmpflow::Error);
  fs::remove_all(dir);
}

}  // namespace
