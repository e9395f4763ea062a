// Synthetic data for the learning tests, made here so the tests need no other plugin: scenes of
// coloured squares on a blue table seen by a top-down camera. Class k has colour kColours[k]; the
// task names one square, whose box is the LN's target and whose centre, lifted to the plane
// z = kGraspHeight, is the goal. Weights (W = 6): the target's pixel position (2), a bimodal
// ±1 "left or right of the obstacle" mode (1) and small noise (3).
#pragma once

#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/types/camera.hpp>
#include <cmpflow/types/scene.hpp>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

namespace learning_test {

inline constexpr double kGraspHeight = 0.02;
inline const cv::Scalar kColours[] = {
    {230, 40, 40}, {40, 220, 40}, {240, 230, 40}, {240, 240, 240}};

inline cmpflow::common::Camera test_camera(int size) {
  return cmpflow::common::Camera::look_at({0.65, 0.3, 1.2}, {0.65, 0.3, 0.0}, {1.0, 0.0, 0.0}, 40.0,
                                          size, size);
}

// n demonstrations; `classes` squares of side `square` px per image at random disjoint places.
inline cmpflow::common::DatasetSplit synthetic_split(const std::string& name, int n, int size,
                                                     int classes, std::uint64_t seed,
                                                     int square = 6) {
  cmpflow::common::DatasetSplit s;
  s.name = name;
  s.phase = Eigen::VectorXd::LinSpaced(10, 0, 1);
  s.weights_position.space = "position";
  s.weights_position.attributes = {{"kernels", 2}, {"width", 1.5}, {"dims", 3}};
  s.weights_force.space = "force";
  s.weights_force.attributes = {
      {"kernels", 2}, {"width", 1.5}, {"dims", 3}, {"stiffness", 64}, {"damping", 24}};
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pos(1, size - square - 1);
  std::normal_distribution<double> noise(0.0, 0.05);
  const auto camera = test_camera(size);
  cmpflow::common::Scene scene;
  scene.camera = camera;
  scene.num_classes = classes;
  for (int i = 0; i < n; ++i) {
    cv::Mat rgb(size, size, CV_8UC3, cv::Scalar(30, 60, 170));
    std::vector<cv::Rect> placed;
    for (int k = 0; k < classes; ++k) {
      cv::Rect r;
      for (int attempt = 0; attempt < 200; ++attempt) {
        r = cv::Rect(pos(rng), pos(rng), square, square);
        bool free = true;
        for (const auto& p : placed)
          free = free && (r & (p + cv::Size(2, 2) - cv::Point(1, 1))).area() == 0;
        if (free) break;
      }
      placed.push_back(r);
      cv::rectangle(rgb, r, kColours[k], cv::FILLED);
    }
    const int target = static_cast<int>(rng() % classes);
    const cv::Rect& r = placed[target];
    cv::Mat mask = cv::Mat::zeros(size, size, CV_8UC1);
    mask(r).setTo(1);
    const Eigen::Vector4d box(r.x, r.y, r.x + r.width - 1, r.y + r.height - 1);
    const Eigen::Vector2d centre(0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3]));
    const Eigen::Vector3d goal = camera.unproject(centre, kGraspHeight);
    const double mode = (rng() % 2) ? 1.0 : -1.0;
    Eigen::VectorXd w(6);
    w << centre.x() / size, centre.y() / size, mode, noise(rng), noise(rng), noise(rng);
    Eigen::MatrixXd traj = Eigen::MatrixXd::Zero(10, 3);
    traj.row(9) = goal.transpose();
    s.append(rgb, mask, target, traj, w, 2.0 * w, goal, box, scene);
  }
  return s;
}

inline cmpflow::common::Dataset write_synthetic_dataset(const std::filesystem::path& path,
                                                        int train, int val, int test, int size,
                                                        int classes, std::uint64_t seed) {
  cmpflow::common::DatasetContents c;
  c.object_set = "squares";
  for (int k = 0; k < classes; ++k) {
    c.class_names.push_back("square_" + std::to_string(k));
    c.class_labels.push_back(std::to_string(k));
  }
  c.camera = test_camera(size);
  c.splits.push_back(synthetic_split("train", train, size, classes, seed));
  c.splits.push_back(synthetic_split("val", val, size, classes, seed + 1));
  c.splits.push_back(synthetic_split("test", test, size, classes, seed + 2));
  return cmpflow::common::write_dataset(path, c);
}

}  // namespace learning_test
