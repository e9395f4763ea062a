// Scene sampling: a random number of objects of distinct classes at random non-overlapping poses
// in the part of the table the left arm reaches top-down, plus the target of the demonstration.
// A placement that overlaps another object or is out of reach is redrawn; a scene whose target
// cannot be approached without passing over another (inflated) object is redrawn whole. Both are
// counted, so that a dataset reports how much was rejected.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>

#include "cmpflow/scene/object_set.hpp"
#include "cmpflow/scene/reachability.hpp"
#include "cmpflow/types/reach_map.hpp"
#include "cmpflow/types/scene.hpp"
#include "cmpflow/types/task.hpp"

namespace cmpflow::scene {

// Where things are: the table, the camera over it, the region objects go in, the start.
struct Workspace {
  common::TableTop table;  // 90 x 90 cm, centre (0.65, 0.30), top at z = -0.155 (baxter-arm.md)
  Eigen::Vector2d region_min{0.45, -0.15};  // object centres (x, y) are drawn in this box
  Eigen::Vector2d region_max{0.85, 0.75};
  Eigen::Vector3d start{0.40, 0.30, 0.145};  // gripper start: 30 cm over the table, near side
  // Camera: 1.15 m over the table, 20 cm behind its centre, tilted to look at the centre, so
  // objects show their tops and the sides facing the robot.
  Eigen::Vector3d camera_eye{0.45, 0.30, 0.995};
  Eigen::Vector3d camera_target{0.65, 0.30, -0.155};
  double camera_fov_deg = 47.0;
  int image_size = 128;

  common::Camera camera() const;  // throws Error on a degenerate pose
};

struct SamplerConfig {
  Workspace workspace;
  int min_objects = 3;
  int max_objects = 7;
  double gap = 0.02;     // minimum free distance between two objects' footprints (m)
  double margin = 0.03;  // obstacle inflation used by the planner: the target must be free of it
  int placement_tries = 200;  // per object, before the scene is redrawn
  int max_scenes = 1000;      // redraws before giving up with an error
  ReachModel reach;
  // When set, the executing robot's own reach (e.g. baxter.ReachMap, by IK) replaces `reach`.
  const common::ReachMap* reach_map = nullptr;
  // The planner keeps whole paths within the reach (PlannerConfig::reach): then the target must
  // be approachable through reachable space too, not only around the obstacles.
  bool reach_paths = true;
};

struct SamplerStats {
  int scenes_rejected_crowded = 0;  // an object found no free reachable place
  int scenes_rejected_blocked = 0;  // the target could not be approached
  int placements_rejected_overlap = 0;
  int placements_rejected_reach = 0;
  int scenes_rejected() const { return scenes_rejected_crowded + scenes_rejected_blocked; }
};

struct SampledScene {
  common::Scene scene;
  common::Task task;
  SamplerStats stats;
};

// Throws cmpflow::Error on an impossible configuration (more objects than classes, an empty
// region, no feasible scene in max_scenes draws).
SampledScene sample_scene(const ObjectSet& set, const SamplerConfig& config, std::uint64_t seed);

// True when a top-down path from the start to `target`'s grasp point exists that stays out of the
// other objects' footprints inflated by `margin` (a 1 cm grid flood fill over the table). With
// `reachable` (a point test: can the arm hold the gripper there pointing down), a cell also has
// to be reachable at some height between the grasp point and 5 cm over the start -- the box the
// planner searches.
bool target_approachable(const common::Scene& scene, const common::SceneObject& target,
                         double margin,
                         const std::function<bool(const Eigen::Vector3d&)>& reachable = {});

}  // namespace cmpflow::scene
