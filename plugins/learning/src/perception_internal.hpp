// Inside the learning library: the grasp perception's labels and its catalogue of class shapes
// (perception_data.cpp), shared by make_examples, the training's checkpoint metadata and the
// Predictor.
#pragma once

#include <Eigen/Core>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/types/perception.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "cmpflow/learning/learning.hpp"

namespace cmpflow::learning {

// A class's shape as the checkpoint keeps it ("box 0.05 0.05 0.05"), and back (throws
// cmpflow::Error naming `where` when malformed).
std::string shape_entry(common::Shape shape, const Eigen::Vector3d& size);
common::PerceivedObject parse_shape_entry(const std::string& entry, const std::string& where);
// The silhouettes of the scene's objects other than the target's class, projected through
// `camera` into `mask` (CV_8UC1, any size: scaled from the camera's), 255 inside.
void rasterise_neighbours(const common::Scene& scene, int target_class,
                          const common::Camera& camera, cv::Mat& mask);
// Fills e's perception labels (yaw_order, yaw_labels, neighbour_masks, table_z, class_shapes)
// from the split's scenes; throws when a scene is missing or lacks its target.
void add_perception_labels(const common::DatasetSplit& split, Examples& e);

}  // namespace cmpflow::learning
