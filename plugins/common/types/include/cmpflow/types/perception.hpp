// Perception: what the robot estimated of one scene for one task — the target's place, shape and
// yaw (modulo its shape's symmetry) and the neighbours' footprints — and where the estimate came
// from. It is the actor's whole view of the objects: an execution node's controller reads a
// Perception, never the Scene (the world, which only the simulator and the judge read;
// ARCHITECTURE.md, "World and actor").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cmpflow/types/scene.hpp"

namespace cmpflow::common {

// One object as perceived: a solid standing on the table. A box's yaw is known modulo its
// symmetry (90 degrees for equal sides, 180 otherwise); a round solid's yaw means nothing.
struct PerceivedObject {
  Shape shape = Shape::kBox;
  // As SceneObject::size: box extents along its x, y, z; (diameter, diameter, height) otherwise.
  Eigen::Vector3d size = Eigen::Vector3d::Constant(0.05);
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre of the solid, base frame
  double yaw = 0.0;                                    // about base z, radians
  bool operator==(const PerceivedObject& o) const;
};

struct Perception {
  // false: no target was found (or not confidently enough); `reason` says why, and an actor does
  // not guess: the episode is "wrong" with that reason.
  bool found = false;
  double confidence = 0.0;  // in [0, 1]
  std::string source;       // e.g. "ground truth (scene)", "learned (model ...)"
  std::string reason;       // with found == false
  PerceivedObject target;
  Eigen::Vector3d grasp_point = Eigen::Vector3d::Zero();  // where the tool closes on the target
  std::vector<PerceivedObject> neighbours;                // the other objects on the table
  bool operator==(const Perception& o) const;
};

// The yaw symmetry order k of a solid standing upright: its yaw θ and θ + 360°/k are the same pose
// — 4 for a box of equal sides, 2 for another box, 0 for a round solid (any yaw is the same). The
// perception labels a yaw modulo it; the grasp's yaws repeat with it.
int yaw_symmetry(Shape shape, const Eigen::Vector3d& size);

// A perfect perception: the scene's true poses, as a flawless estimator would report them (for
// probes and as the upper bound a learned perception is measured against). Throws cmpflow::Error
// when the scene has no object of `target_class`.
Perception perceive_ground_truth(const Scene& scene, int target_class);

}  // namespace cmpflow::common
