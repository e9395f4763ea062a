// Demonstrations: the gripper's 3-D path from the fixed start to the target's grasp point,
// planned with OMPL (RRT-Connect, or PRM) in the box over the table where every other object's
// footprint, inflated by a margin, is a vertical prism the path may not enter (the gripper never
// passes over another object). The planner reaches a pre-grasp point `approach_height` above the
// grasp point and the path then descends straight down. The path is shortcut-smoothed (OMPL's
// PathSimplifier) and B-spline rounded, resampled to T phase samples by arc length, and perturbed
// by zero-mean Gaussian noise shaped by a raised cosine over the phase, (1 - cos 2πs) / 2, which is
// zero at both ends. Different seeds take different homotopy classes (left or right around an
// obstacle): the demonstrations are multimodal.
//
// Determinism: OMPL's RNG seeding is global and one-shot, so nothing here uses it. The planners,
// the simplifier and the state samplers get local seeds derived from `seed`, nearest neighbours are
// exact (linear) and termination is by iteration count, never by time: the same seed gives the
// same path, bit for bit, on any thread.
#pragma once

#include <Eigen/Core>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "cmpflow/scene/reachability.hpp"
#include "cmpflow/types/reach_map.hpp"
#include "cmpflow/types/scene.hpp"

namespace cmpflow::scene {

struct PlannerConfig {
  std::string planner = "rrtconnect";  // "rrtconnect" or "prm"
  double margin = 0.03;           // obstacle inflation (m): the gripper's half width + clearance
  double approach_height = 0.05;  // final vertical descent (m); 0: plan to the grasp point
  int samples = 100;              // T
  double noise = 0.01;            // sd of the noise's peak (m), at s = 0.5
  int max_iterations = 20000;     // planner iterations (RRT-Connect) or milestones (PRM)
  double range = 0.0;             // RRT-Connect step (m); 0: OMPL's default
  int simplify_rounds = 3;        // shortcut + reduce-vertices rounds
  bool bspline = true;            // round the corners after shortcutting
  // The executing arm's top-down reach bounds the whole path, not only its target: every state
  // and motion (checked every centimetre) must be a point the arm can hold with the gripper
  // pointing down, so that a detour around a tall object cannot swing out of reach. false: the
  // box over the table only.
  bool reach = true;
  ReachModel reach_model;                       // the kinematic check (reachability.hpp)
  const common::ReachMap* reach_map = nullptr;  // when set, used instead (baxter.ReachMap)
};

struct Demonstration {
  Eigen::VectorXd phase;                           // T samples, linspace(0, 1)
  Eigen::MatrixXd positions;                       // T x 3, with noise
  Eigen::MatrixXd clean;                           // T x 3, before the noise
  std::vector<Eigen::Vector3d> raw_path;           // the planner's path
  std::vector<Eigen::Vector3d> smoothed_path;      // after smoothing, before the descent is added
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // the grasp point
  double length = 0.0;                             // of the clean path (m)
};

// The planner found no path within max_iterations (another seed may find one).
class NoPathFound : public Error {
 public:
  using Error::Error;
};

// Throws cmpflow::Error when the target class is not in the scene or the start or goal lies inside
// an obstacle or out of reach, NoPathFound when no path is found within max_iterations.
Demonstration plan_demonstration(const common::Scene& scene, int target_class,
                                 const PlannerConfig& config, std::uint64_t seed);

// Smallest clearance of the polyline `points` (N x 3 rows) to the obstacles of the demonstration
// (other objects' footprints inflated by `margin`); negative means a collision. For tests.
double path_clearance(const common::Scene& scene, int target_class, const Eigen::MatrixXd& points,
                      double margin);

}  // namespace cmpflow::scene
