// Synthetic demonstrations for the learning benchmarks: random images, tasks and weights, and a
// camera that sees every goal inside the image (so the LN's targets are finite), with a box mask
// around each goal's pixel. Speed does not depend on the content.
#pragma once

#include <cmpflow/learning/learning.hpp>
#include <random>

namespace cmpflow::learning::bench {

constexpr int kWeights = 45, kClasses = 9;

inline Examples synthetic(int n, std::uint64_t seed, int size) {
  Examples e;
  e.width = e.height = e.source_width = e.source_height = size;
  e.num_classes = kClasses;
  e.camera.width = e.camera.height = size;
  e.camera.fx = e.camera.fy = size;
  e.camera.cx = e.camera.cy = 0.5 * (size - 1);
  std::mt19937_64 rng(seed);
  const std::size_t px = static_cast<std::size_t>(size) * size;
  e.images.resize(n * px * 3);
  for (auto& b : e.images) b = static_cast<std::uint8_t>(rng());
  e.masks.assign(n * px, 0);
  e.weights = Eigen::MatrixXf::Random(n, kWeights);
  e.goals = Eigen::MatrixXd::Zero(n, 3);
  e.boxes = Eigen::MatrixXd::Zero(n, 4);
  std::uniform_real_distribution<double> xy(-0.35, 0.35);
  for (int i = 0; i < n; ++i) {
    e.tasks.push_back(static_cast<int>(rng() % kClasses));
    e.goals.row(i) << xy(rng), xy(rng), 1.0;  // one unit in front of the camera
    const Eigen::Vector2d p = e.camera.project(e.goals.row(i).transpose());
    const int u = static_cast<int>(p.x()), v = static_cast<int>(p.y()), r = size / 12;
    for (int y = std::max(0, v - r); y < std::min(size, v + r + 1); ++y) {
      for (int x = std::max(0, u - r); x < std::min(size, u + r + 1); ++x) {
        e.masks[i * px + static_cast<std::size_t>(y) * size + x] = 255;
      }
    }
  }
  e.basis = {{"space", "position"}};
  return e;
}

}  // namespace cmpflow::learning::bench
