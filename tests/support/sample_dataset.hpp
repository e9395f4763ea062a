// A small valid dataset for the dataset library's tests and its fuzzer: two splits (train 3,
// test 2) of 12 x 8 images, T = 5, `objects` copies of one box object per scene, values from
// `seed`.
#pragma once

#include <Eigen/Core>
#include <cmpflow/dataset/dataset.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace cmpflow::test_support {

using cmpflow::common::Camera;
using cmpflow::common::DatasetContents;
using cmpflow::common::DatasetSplit;
using cmpflow::common::Scene;
using cmpflow::common::SceneObject;

inline DatasetContents sample_dataset(int seed, int objects = 1) {
  DatasetContents c;
  c.object_set = "blocks";
  c.class_names = {"a", "b"};
  c.class_labels = {"1", "2"};
  c.camera = Camera::look_at({0.3, 0.3, 0.6}, {0.65, 0.3, -0.155}, {1, 0, 0}, 60, 12, 8);
  c.start = Eigen::Vector3d(0.5, 0.4, 0.1);
  c.attributes["seed"] = std::to_string(seed);
  for (const auto& [name, n] :
       std::vector<std::pair<std::string, int>>{{"train", 3}, {"test", 2}}) {
    DatasetSplit s;
    s.name = name;
    s.phase = Eigen::VectorXd::LinSpaced(5, 0, 1);
    s.weights_position.space = "position";
    s.weights_position.attributes = {{"kernels", 2}, {"dims", 3}};
    s.weights_force.space = "force";
    for (int i = 0; i < n; ++i) {
      const double v = seed + 0.1 * i;
      cv::Mat rgb(8, 12, CV_8UC3, cv::Scalar(seed, 10 * i, 7));
      cv::Mat mask = cv::Mat::zeros(8, 12, CV_8UC1);
      mask.at<std::uint8_t>(1, 2) = 1;
      Scene scene;
      scene.table = c.table;
      scene.camera = c.camera;
      scene.start = c.start;
      scene.object_set = c.object_set;
      scene.num_classes = 2;
      SceneObject o;
      o.class_index = i % 2;
      o.class_name = c.class_names[o.class_index];
      o.label = c.class_labels[o.class_index];
      o.position = Eigen::Vector3d(0.6 + 0.01 * i, 0.3, -0.13);
      scene.objects.assign(static_cast<std::size_t>(objects), o);
      scene.seed = static_cast<std::uint64_t>(seed * 100 + i);
      const Eigen::MatrixXd trajectory = Eigen::MatrixXd::Constant(5, 3, v);
      const Eigen::VectorXd wp = Eigen::VectorXd::LinSpaced(6, v, v + 1);
      s.append(rgb, mask, i % 2, trajectory, wp, -wp, o.position, Eigen::Vector4d(2, 1, 2, 1),
               scene);
    }
    c.splits.push_back(std::move(s));
  }
  return c;
}

}  // namespace cmpflow::test_support
