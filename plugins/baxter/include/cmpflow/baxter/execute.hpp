// Executing an approach on the simulated Baxter and judging it, as in the paper's Table 2
// (cmp-method.md, "Execution and its verdicts"):
//   path of the tool frame -> IK per waypoint (each seeded by the previous) -> joint targets
//   tracked by the joint motors at the world's fixed step -> scripted grasp (close the fingers;
//   attach once both touch the target) -> lift -> return to the start.
// Verdicts: unfeasible (a waypoint without IK solution, or a joint path breaking a joint or
// velocity limit), wrong (the approach ends farther than the tolerance from the target, the robot
// touches a non-target object, or the grasp fails), success (the target lifted and brought back).
// Each verdict carries the reason a person needs: which waypoint, which object and link, how far.
#pragma once

#include <Eigen/Core>
#include <cmpflow/policy/policy.hpp>
#include <cmpflow/types/outcome.hpp>
#include <cmpflow/types/perception.hpp>
#include <string>
#include <vector>

#include "cmpflow/baxter/episode_scene.hpp"
#include "cmpflow/baxter/grasp_geometry.hpp"
#include "cmpflow/baxter/ik.hpp"
#include "cmpflow/baxter/world.hpp"

namespace cmpflow::baxter {

// The approach and its judgement.
struct ApproachOptions {
  double duration = 4.0;             // s for the whole path (waypoints evenly spaced in time)
  double goal_tolerance = 0.02;      // m between the approach's end and the grasp point
  double velocity_margin = 1.0;      // the joint path may use this fraction of the URDF velocities
  double feedback_threshold = 0.01;  // m: execute_policy feeds the measured state back beyond it
};

// The scripted grasp: the wrist's yaw, closing the fingers, the lift and the return.
struct GraspOptions {
  // true turns the gripper about its (vertical) axis during the approach, linearly in phase, so
  // that the fingers close across the target's narrower side (for equal sides, the turn closest to
  // the start's); false leaves that rotation to the IK. The yaw is the perceived target's (the
  // approach being judged gives position only).
  bool align_yaw = false;
  // With align_yaw, the finger clearance from the perceived neighbours (m) that counts as enough:
  // of the yaws that close across the target, the one whose open fingers keep the most clearance,
  // counted up to this, then the smallest turn (clear_grasp_yaw). 0: the smallest turn alone
  // (grasp_yaw).
  double yaw_clearance = 0.0;
  // A perception less confident than this (or one that found no target) is not acted on: the
  // episode is "wrong" with the perception's reason, before the arm moves.
  double min_confidence = 0.5;
  double close_time = 0.6;       // s for the fingers to close
  double lift = 0.10;            // m
  double lift_duration = 1.0;    // s
  double return_duration = 2.0;  // s
};

// execute_policy's pre-grasp and descent: pregrasp_height > 0 runs the policy to the goal raised
// by this much, then descends straight down onto the goal at `speed`; 0 runs the policy to the
// goal itself. The descent is guarded: when one finger meets the target while the tool is still
// more than 1 cm above the goal (it has landed on the target's rim or edge: the goal is off along
// the closing axis), the arm stops, rises by `retreat`, moves `shift` towards that finger's side
// and descends again, up to `retries` times. The fingers' contact with the target is what a real
// gripper senses as force on a finger. 0 retries: the descent runs through.
struct DescentOptions {
  double pregrasp_height = 0.0;  // m
  double speed = 0.1;            // m/s
  int retries = 0;
  double shift = 0.005;   // m
  double retreat = 0.02;  // m
};

struct ExecutionOptions {
  ApproachOptions approach;
  GraspOptions grasp;
  DescentOptions descent;
  double settle = 0.3;   // s held still after the approach, after closing, after lifting
  int record_every = 4;  // steps between recorded samples of the executed path
  IkOptions ik;
  WorldOptions world;
};

// The verdict is the common one (cmpflow/types/outcome.hpp), as the Outcome value carries it.
using common::Verdict;

struct EpisodeResult {
  Verdict verdict = Verdict::kUnfeasible;
  std::string reason;
  int failed_waypoint = -1;                    // unfeasible by IK: the first such waypoint
  std::vector<JointVector> planned_joints;     // IK per waypoint (up to the failing one)
  std::vector<double> times;                   // s, of the recorded samples
  std::vector<JointVector> executed_joints;    // recorded
  std::vector<Eigen::Vector3d> executed_tool;  // tool frame positions, recorded
  std::vector<std::string> touched;            // "<object> by <link> at t = ..", first each
  double final_distance = -1.0;  // m, approach end to grasp point (-1 if not executed)
  double lifted_by = 0.0;        // m the target rose
  int descent_retries = 0;       // times the guarded descent stopped on the target and retried
  double simulated_seconds = 0.0;
};

// A push on the arm during a policy's run: `force` (N, base frame) on `link`'s centre of mass from
// the moment the run's phase reaches `phase`, for `duration` seconds.
struct Push {
  double phase = 0.5;
  double duration = 0.3;
  Eigen::Vector3d force = Eigen::Vector3d(0, -100, 0);
  std::string link = "left_lower_forearm";
};

// The target moved by `offset` (base frame) once the approach reaches `phase`: the scene changed
// under a plan. A closed-loop policy is handed the new grasp point as its goal; a planned path is
// not.
struct TargetMove {
  double phase = 0.5;
  Eigen::Vector3d offset = Eigen::Vector3d(0, 0.06, 0);
};

// World and actor: `scene` is the world — what Bullet is built from and what the verdict judges
// (the target, the touched objects, the grasp point the approach must reach). `perceived` is all
// the controller knows of the objects: the grasp's yaw and the neighbours' clearance are decided
// from it alone (the code that decides them takes a Perception, never an EpisodeScene). Its own
// sensing — joint positions and velocities, the fingers' contacts in the guarded descent — comes
// from the simulated robot.
//
// Runs one episode in a fresh world. Throws cmpflow::Error only for bad input (empty path, target
// index out of range); everything the robot can get wrong is a verdict, a perception that found
// no target included ("wrong", with its reason, before the arm moves).
// `push`, when given, perturbs the arm at that fraction of the approach.
EpisodeResult execute_path(const RobotModel& model, const EpisodeScene& scene,
                           const common::Perception& perceived,
                           const std::vector<Eigen::Vector3d>& path,
                           const ExecutionOptions& options = {}, const Push* push = nullptr,
                           const TargetMove* move = nullptr);

// Closed-loop execution of a movement primitive (the force-space MCS): the arm starts at IK(start);
// every step, the policy gets the measured tool position and velocity (when it is closed-loop) and
// returns the next target, which IK (seeded by the previous target's solution) turns into joint
// targets with velocities J+ v. The run ends when the policy says so, or after `duration` + 3 s.
// Then the same grasp, lift and return as execute_path, and the same verdicts (IK failure at
// control step k is "unfeasible at waypoint k"; the joint velocities are capped by the motors, not
// judged, because a fed-back perturbation legitimately jumps the target). `push`, when given,
// perturbs the arm mid-run. With options.descent.pregrasp_height > 0 the policy's goal (and a moved
// target's new goal) is raised by that height and a straight vertical descent onto the goal
// follows.
EpisodeResult execute_policy(const RobotModel& model, const EpisodeScene& scene,
                             const common::Perception& perceived, const common::Policy& policy,
                             const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                             double duration, const ExecutionOptions& options = {},
                             const Push* push = nullptr, const TargetMove* move = nullptr);

// Choosing among samples ("CMP, best of S"; docs/baxter.md, "Choosing among samples"): a
// stochastic model can be drawn several times, and the actor can predict each draw's approach on
// its own model before moving — with the same perception, the same start and goal, nothing of the
// world. Each candidate policy is run open loop (no measurement fed back) to the pre-grasp point at
// the world's control step, the wrist turning as execute_policy turns it, IK per step (seeded by
// the previous step) on the actor's arm; its score is the open fingers' least clearance from the
// perceived neighbours along that approach (finger_clearance), counted up to `enough`; a candidate
// with a step out of reach scores below every reachable one. The chosen one is the first of the
// best score: candidate 0 — the model's first draw, the one the plain row executes — unless
// another is better by more than `resolution` (scores closer than that are equal: every draw ends
// at the same goal, and their clearances there differ only by the rollouts' tolerance).
struct ChoiceOptions {
  double enough = 0.02;       // m
  double resolution = 0.002;  // m
};

struct CandidateScore {
  bool reachable = true;
  double clearance = 0.0;  // m, the least along the approach (+infinity: no neighbour in reach)
};

struct PolicyChoice {
  int index = 0;
  std::vector<CandidateScore> scores;  // one per candidate, in order
};

// Scores `candidates` (at least one, none null) and picks one, as above. Nothing to choose — the
// perception found no target, or the start is out of reach — picks candidate 0 (execute_policy
// then reports why).
PolicyChoice choose_policy(const RobotModel& model, const common::Perception& perceived,
                           const std::vector<const common::Policy*>& candidates,
                           const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                           double duration, const ExecutionOptions& options,
                           const ChoiceOptions& choice);

}  // namespace cmpflow::baxter
