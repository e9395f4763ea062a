// The scripted grasp's geometry in the horizontal plane: which gripper yaws close the fingers
// across a target, the open fingers' footprints read from the robot model, and their clearance
// from the neighbouring objects (convex footprints, separating-axis test). Everything here reads
// a Perception (what the robot perceived), never the world's EpisodeScene: these are the
// controller's decisions.
#pragma once

#include <Eigen/Core>
#include <cmpflow/types/perception.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/episode_scene.hpp"
#include "cmpflow/baxter/model.hpp"
#include "cmpflow/baxter/world.hpp"

namespace cmpflow::baxter {

// The gripper yaw (top_down_rotation's angle) for grasping `object`: its fingers (the tool's y
// axis) close across the object's narrower horizontal side; of the equivalent yaws (every 180
// degrees, or every 90 for equal sides; any for round solids: `current` itself) the one nearest
// `current`.
double grasp_yaw(const common::PerceivedObject& object, double current);

// An object of the world as a flawless perception reports it (tests, probes).
common::PerceivedObject perceived_object(const ObjectSpec& object);
// The episode scene as a flawless perception reports it: its target, grasp point and the other
// objects as neighbours (tests, probes; a deployed robot's perception comes from its camera).
common::Perception perceive_ground_truth(const EpisodeScene& scene);

// One open finger's footprint: the bounding box of its collision shapes in the tool frame, with the
// gripper fully open (the finger joints at their limits away from closed).
struct FingerFootprint {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // in the tool frame's xy
  Eigen::Vector2d half = Eigen::Vector2d::Zero();    // half extents along the tool's x and y
  double z_low = 0.0, z_high = 0.0;                  // the finger's extent along the tool's z
};

// The open fingers' footprints, read from the robot model: the links moved by the world's two
// finger joints, relative to `tool_link`. Throws cmpflow::Error when a joint or link is missing.
std::vector<FingerFootprint> open_finger_footprints(const RobotModel& model,
                                                    const WorldOptions& world,
                                                    const std::string& tool_link);

// The smallest signed distance (m) in the horizontal plane from an open finger, the tool at `tool`
// turned to `yaw`, to a perceived neighbour that reaches into that finger's height band (< 0: they
// overlap); +infinity when none does.
double finger_clearance(const common::Perception& perceived, const Eigen::Vector3d& tool,
                        double yaw, const std::vector<FingerFootprint>& fingers);

struct GraspYaw {
  double yaw = 0.0;
  // The smallest signed distance (m) in the horizontal plane from an open finger to another
  // object that reaches into the fingers' height band (< 0: they overlap); +infinity when no
  // object does.
  double clearance = 0.0;
};

// The grasp yaw with the neighbours in view, for the tool closing at `tool` (base frame): of the
// yaws that close the fingers across the target (grasp_yaw's: every 180 degrees for a box, 90 for
// equal sides, and for a round solid any, tried every 7.5 degrees), those within 90 degrees of
// `current`, the one whose fingers keep the most clearance from every other object, counted up to
// `enough` (m); among equals, the smallest turn. enough <= 0 gives grasp_yaw(target, current).
// The objects are the perceived target and neighbours.
GraspYaw clear_grasp_yaw(const common::Perception& perceived, const Eigen::Vector3d& tool,
                         double current, const std::vector<FingerFootprint>& fingers,
                         double enough);

}  // namespace cmpflow::baxter
