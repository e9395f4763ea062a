// Inside cmpflow_types: each source file's registration function (register.cpp calls them all)
// and the layout-version check every serializer starts with.
#pragma once

#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/plugin.hpp>
#include <cstdint>
#include <string>

namespace cmpflow::common {

void register_scene_types(Registrar& r);     // Camera, Image, CropSet, Scene, Task (scene_types.cpp)
void register_motion_types(Registrar& r);    // Trajectory, Weights, WeightSet, WeightDistribution, Goal
void register_model_type(Registrar& r);      // Model (model_types.cpp)
void register_outcome_type(Registrar& r);    // Outcome (outcome_types.cpp)
void register_reach_map_type(Registrar& r);  // ReachMap (reach_map.cpp)
void register_perception_type(Registrar& r);  // Perception (perception_types.cpp)

// Reads the layout version a serializer wrote first; another one is an Error saying what to do.
inline void check_version(InArchive& a, std::int32_t expected, const char* type) {
  const auto v = a.read<std::int32_t>();
  if (v != expected) {
    throw Error(std::string("cached ") + type + " has layout version " + std::to_string(v) +
                ", this build reads version " + std::to_string(expected) +
                "; rerun the node (--rerun) or clear the cache");
  }
}

}  // namespace cmpflow::common
