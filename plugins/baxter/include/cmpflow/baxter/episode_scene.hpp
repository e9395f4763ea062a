// The scene of one episode: the table and the objects the world is built from, one of them the
// target, and where the tool frame closes on it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmpflow/baxter/world.hpp"

namespace cmpflow::baxter {

// What the world is built from: the table and the objects, one of them the target.
struct EpisodeScene {
  Eigen::Vector3d table_centre = Eigen::Vector3d(0.65, 0.30, -0.155);  // top face centre
  Eigen::Vector2d table_size = Eigen::Vector2d(0.90, 0.90);
  std::vector<ObjectSpec> objects;
  std::vector<std::string> names;  // per object, for reasons ("cube 7"); may be empty
  int target = 0;                  // index into objects
  Eigen::Vector3d grasp_point = Eigen::Vector3d::Zero();  // where the tool frame closes on it
};

}  // namespace cmpflow::baxter
