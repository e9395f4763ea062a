// 2-D footprints of objects on the table (oriented rectangles for boxes, discs for cylinders and
// spheres) and exact distances between them, points and segments. The planner's obstacles are
// these footprints inflated by a margin and extruded vertically (the gripper may not pass over
// another object), so collision checks of states and motions reduce to these 2-D distances.
#pragma once

#include <Eigen/Core>

#include "cmpflow/types/scene.hpp"

namespace cmpflow::scene {

struct Footprint {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  Eigen::Vector2d half = Eigen::Vector2d::Zero();  // rectangle half extents (box)
  double radius = 0.0;                             // disc radius (round shapes)
  bool round = false;

  static Footprint of(const common::SceneObject& object);
};

// Euclidean distances, 0 when touching or overlapping.
double distance(const Footprint& f, const Eigen::Vector2d& p);
double distance(const Footprint& f, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
double distance(const Footprint& f, const Footprint& g);

}  // namespace cmpflow::scene
