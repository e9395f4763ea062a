// The scene of one episode: the table and the objects the world is built from, one of them the
// target, and where the tool frame closes on it.
#pragma once

#include <Eigen/Core>
#include <cmpflow/types/scene.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/world.hpp"

namespace cmpflow::baxter {

// What the world is built from: the table and the objects, one of them the target.
struct EpisodeScene {
  common::TableTop table;  // the common Scene's table (centre, size, top height)
  std::vector<ObjectSpec> objects;
  std::vector<std::string> names;  // per object, for reasons ("cube 7"); may be empty
  int target = 0;                  // index into objects
  Eigen::Vector3d grasp_point = Eigen::Vector3d::Zero();  // where the tool frame closes on it
};

// The centre of the table's top face, base frame.
inline Eigen::Vector3d table_top_centre(const EpisodeScene& scene) {
  return {scene.table.centre.x(), scene.table.centre.y(), scene.table.z};
}

}  // namespace cmpflow::baxter
