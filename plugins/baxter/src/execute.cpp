#include "cmpflow/baxter/execute.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include "cmpflow/error.hpp"

namespace cmpflow::baxter {
namespace {

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

std::string object_name(const EpisodeScene& scene, int id) {
  if (id == Contact::kTable) return "the table";
  if (id >= 0 && id < static_cast<int>(scene.names.size()) && !scene.names[id].empty()) {
    return "object " + std::to_string(id) + " (" + scene.names[id] + ")";
  }
  return "object " + std::to_string(id);
}

// Follows a joint-space path of `samples` evenly spaced over `duration`, with piecewise linear
// position targets and their slopes as velocity targets, recording the executed path and the first
// touch of every non-target object. Returns the contacts' descriptions in `touched`.
class Tracker {
 public:
  Tracker(World& world, const EpisodeScene& scene, const ExecutionOptions& options,
          EpisodeResult& result)
      : world_(world), scene_(scene), options_(options), result_(result) {}

  // A push applied while following, from fraction push->phase of the duration on; a target
  // moved at fraction move->phase. `stop`, when given, is asked after every step; true ends the
  // motion there and follow returns false.
  bool follow(const std::vector<JointVector>& samples, double duration, const Push* push = nullptr,
              const TargetMove* move = nullptr, EpisodeScene* moved = nullptr,
              const std::function<bool()>& stop = {}) {
    bool done_move = false;
    const int steps = std::max(1, static_cast<int>(std::ceil(duration / world_.options().dt)));
    const double segments = static_cast<double>(samples.size() - 1);
    for (int s = 1; s <= steps; ++s) {
      const double u = segments > 0 ? segments * s / steps : 0.0;
      const int k = std::min(static_cast<int>(u), static_cast<int>(samples.size()) - 2);
      if (samples.size() == 1) {
        world_.set_arm_targets(samples[0]);
      } else {
        const double f = u - k;
        const JointVector q = (1.0 - f) * samples[k] + f * samples[k + 1];
        const JointVector qd = (samples[k + 1] - samples[k]) * (segments / duration);
        world_.set_arm_targets(q, s == steps ? JointVector::Zero() : qd);
      }
      const double t = duration * s / steps;
      if (push && t >= push->phase * duration && t < push->phase * duration + push->duration) {
        world_.push(push->link, push->force);
      }
      if (move && moved && !done_move && t >= move->phase * duration) {
        done_move = true;
        move_target(*move, *moved);
      }
      tick();
      if (stop && stop()) return false;
    }
    return true;
  }

  void move_target(const TargetMove& move, EpisodeScene& moved) {
    Eigen::Isometry3d pose = world_.object_pose(moved.target);
    pose.translation() += move.offset;
    world_.set_object_pose(moved.target, pose);
    moved.grasp_point += move.offset;
  }

  void hold(double duration) {
    const int steps = static_cast<int>(std::ceil(duration / world_.options().dt));
    for (int s = 0; s < steps; ++s) tick();
  }

  void tick() {
    world_.step();
    if (++count_ % options_.record_every == 0) {
      result_.times.push_back(world_.time());
      result_.executed_joints.push_back(world_.arm_positions());
      result_.executed_tool.push_back(world_.link_pose(world_.arm().tip_link()).translation());
    }
    contacts_ = world_.contacts();
    for (const Contact& c : contacts_) {
      if (c.robot_link.empty() || c.object < 0 || c.object == scene_.target) continue;
      if (!seen_.insert({c.object, c.robot_link}).second) continue;
      result_.touched.push_back(object_name(scene_, c.object) + " by " + c.robot_link +
                                fmt(" at t = %.2f s", world_.time()));
    }
  }

  // The contacts of the last step.
  const std::vector<Contact>& contacts() const { return contacts_; }

 private:
  World& world_;
  const EpisodeScene& scene_;
  const ExecutionOptions& options_;
  EpisodeResult& result_;
  std::set<std::pair<int, std::string>> seen_;
  std::vector<Contact> contacts_;
  long count_ = 0;
};

// Which of the fingers touch the target among `contacts`: +1 the left, -1 the right, 2 both, 0
// neither.
int fingers_on(const std::vector<Contact>& contacts, int target) {
  bool left = false, right = false;
  for (const Contact& c : contacts) {
    if (c.object != target) continue;
    left |= c.robot_link.find("l_finger") != std::string::npos;
    right |= c.robot_link.find("r_finger") != std::string::npos;
  }
  return left && right ? 2 : left ? 1 : right ? -1 : 0;
}

// The world of one episode, the IK on its arm, and the result its tracker records into.
struct Episode {
  Episode(const RobotModel& model, const EpisodeScene& scene, const ExecutionOptions& o)
      : options(o),
        world(model, o.world),
        arm(world.arm()),
        ik(arm, o.ik),
        current(scene),
        tracker(world, current, o, result) {}

  // The table and the objects; the arm at q with the gripper open, held still for a moment.
  void build(const JointVector& q) {
    world.add_table(table_top_centre(current), current.table.size);
    for (const ObjectSpec& o : current.objects) world.add_object(o);
    world.reset_arm(q);
    world.set_gripper_target(world.max_opening());
    tracker.hold(options.settle);
  }

  // The verdict, written into the result, and a copy of it.
  EpisodeResult finish(Verdict v, std::string reason) {
    result.verdict = v;
    result.reason = std::move(reason);
    result.simulated_seconds = world.time();
    return result;
  }

  const ExecutionOptions& options;
  World world;
  const ArmChain& arm;
  const IkSolver ik;
  EpisodeResult result;
  EpisodeScene current;  // the grasp point follows a moved target
  Tracker tracker;
};

void check_target(const EpisodeScene& scene) {
  if (scene.target < 0 || scene.target >= static_cast<int>(scene.objects.size())) {
    throw Error("execute: target index " + std::to_string(scene.target) + " is not among the " +
                std::to_string(scene.objects.size()) + " objects");
  }
}

// The controller's side of an episode: the perception and the robot's own model (its IK, its open
// fingers). It holds nothing of the world (no EpisodeScene, no World): the grasp's yaw is decided
// here, from what was perceived.
struct Actor {
  Actor(const RobotModel& model, const common::Perception& p, const ExecutionOptions& o,
        const IkSolver& solver)
      : perceived(p),
        options(o),
        ik(solver),
        fingers(o.grasp.align_yaw
                    ? open_finger_footprints(model, o.world, solver.chain().tip_link())
                    : std::vector<FingerFootprint>{}) {}

  // The wrist's yaw at the grasp, the tool closing at `tool`, turning from `from` (with align_yaw:
  // the open fingers are known only then).
  double grasp_yaw(const Eigen::Vector3d& tool, double from) const {
    return clear_grasp_yaw(perceived, tool, from, fingers, options.grasp.yaw_clearance).yaw;
  }

  // Why the controller will not act on this perception; empty when it will.
  std::string refusal() const {
    if (!perceived.found) {
      return "perception found no target" +
             (perceived.reason.empty() ? std::string() : ": " + perceived.reason);
    }
    if (!(perceived.confidence >= options.grasp.min_confidence)) {
      return fmt("perception is not confident enough: %.2f < %.2f", perceived.confidence,
                 options.grasp.min_confidence) +
             (perceived.reason.empty() ? std::string() : " (" + perceived.reason + ")");
    }
    return {};
  }

  const common::Perception& perceived;
  const ExecutionOptions& options;
  const IkSolver& ik;
  std::vector<FingerFootprint> fingers;
};

// Why a grasp failed with `on` fingers on the target: where the target is against where it was
// put and against the tool `end` (a target pushed away during the approach and a tool beside or
// above it are different faults).
std::string grasp_failure(World& world, const EpisodeScene& scene, const Eigen::Vector3d& end,
                          int on) {
  const Eigen::Vector3d now = world.object_pose(scene.target).translation();
  const Eigen::Vector3d placed = scene.objects[scene.target].pose.translation();
  const Eigen::Vector3d off = end - (now + (scene.grasp_point - placed));
  return std::string("grasp failed: ") + (on != 0 ? "only one finger" : "no finger") +
         " touches the target after closing" +
         fmt(" (the target moved %.1f cm from where it was placed; the tool is "
             "%.1f cm beside and %.1f cm above its grasp point)",
             100.0 * (now - placed).norm(), 100.0 * off.head<2>().norm(), 100.0 * off.z());
}

std::string success_reason(const EpisodeResult& result) {
  const int retries = result.descent_retries;
  return fmt("target lifted %.1f cm and brought back; approach ended %.1f mm from the "
             "grasp point",
             100.0 * result.lifted_by, 1e3 * result.final_distance) +
         (retries == 0   ? std::string()
          : retries == 1 ? std::string(" (the descent retried once)")
                         : " (the descent retried " + std::to_string(retries) + " times)");
}

// Steps 4b-6, shared by both executions: judge the approach's end, grasp, lift, return to `home`.
EpisodeResult grasp_lift_return(Episode& e, const JointVector home) {
  World& world = e.world;
  const ExecutionOptions& options = e.options;
  const EpisodeScene& scene = e.current;
  EpisodeResult& result = e.result;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d end = world.link_pose(e.arm.tip_link()).translation();
  result.final_distance = (end - scene.grasp_point).norm();
  if (!result.touched.empty())
    return e.finish(Verdict::kWrong, "touched " + result.touched.front());
  if (result.final_distance > options.approach.goal_tolerance) {
    return e.finish(Verdict::kWrong,
                    fmt("approach ended %.1f cm from the target's grasp point (tolerance %.1f cm)",
                        100.0 * result.final_distance, 100.0 * options.approach.goal_tolerance));
  }

  // 5. Grasp: close; attach once both fingers touch the target.
  world.set_gripper_target(0.0);
  e.tracker.hold(options.grasp.close_time);
  const int on = fingers_on(e.tracker.contacts(), scene.target);
  if (on != 2) return e.finish(Verdict::kWrong, grasp_failure(world, scene, end, on));
  world.attach(scene.target);
  const double z0 = world.object_pose(scene.target).translation().z();

  // 6. Lift, then return to the start, holding the target.
  const double lift = options.grasp.lift;
  const IkResult up =
      e.ik.solve_axis(end + lift * Eigen::Vector3d::UnitZ(), down, world.arm_positions());
  if (!up.ok) return e.finish(Verdict::kWrong, "grasp failed: no IK solution to lift the target");
  e.tracker.follow({world.arm_positions(), up.q}, options.grasp.lift_duration);
  e.tracker.hold(options.settle);
  result.lifted_by = world.object_pose(scene.target).translation().z() - z0;
  if (result.lifted_by < 0.8 * lift) {
    return e.finish(Verdict::kWrong, fmt("grasp failed: the target rose %.1f cm of %.1f cm",
                                         100.0 * result.lifted_by, 100.0 * lift));
  }
  e.tracker.follow({world.arm_positions(), home}, options.grasp.return_duration);
  e.tracker.hold(options.settle);
  if (!result.touched.empty())
    return e.finish(Verdict::kWrong, "touched " + result.touched.front());
  return e.finish(Verdict::kSuccess, success_reason(result));
}

// The yaw of a tool rotation whose z axis points down (the angle of its x axis in the base's xy).
double tool_yaw(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

// The yaw at phase u in [0, 1] of a turn from `from` to `to`.
double yaw_at(double from, double to, double u) {
  return from + std::clamp(u, 0.0, 1.0) * (to - from);
}

// IK for the tool at p pointing down: at the given yaw when `yaw` is set (align_yaw), else with the
// rotation about the tool axis left free.
IkResult solve_down(const IkSolver& ik, const Eigen::Vector3d& p, const double* yaw,
                    const JointVector& seed) {
  if (yaw == nullptr) return ik.solve_axis(p, -Eigen::Vector3d::UnitZ(), seed);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = top_down_rotation(*yaw);
  pose.translation() = p;
  return ik.solve(pose, seed);
}

// Step 1 of execute_path: IK per waypoint, seeded by the previous solution; with align_yaw the
// wrist turns from the first waypoint's free yaw to the grasp's, evenly over the waypoints.
std::vector<IkResult> solve_approach(const Actor& actor, const std::vector<Eigen::Vector3d>& path) {
  const IkSolver& ik = actor.ik;
  std::vector<IkResult> solutions = ik.solve_path(path, -Eigen::Vector3d::UnitZ(), neutral_pose());
  if (!actor.options.grasp.align_yaw || !solutions.back().ok || path.size() <= 1) return solutions;
  const double from = tool_yaw(ik.chain().fk(solutions.front().q).rotation());
  const double to = actor.grasp_yaw(path.back(), from);
  std::vector<IkResult> turned{solutions.front()};
  for (std::size_t k = 1; k < path.size(); ++k) {
    const double u = static_cast<double>(k) / static_cast<double>(path.size() - 1);
    const double yaw = yaw_at(from, to, u);
    turned.push_back(solve_down(ik, path[k], &yaw, turned.back().q));
    if (!turned.back().ok) break;
  }
  return turned;
}

// Step 2 of execute_path: the joint path's speed, with the waypoints evenly spaced over the
// approach duration. False (and the verdict set) when it breaks a joint's velocity limit.
bool within_velocity_limits(Episode& e, std::size_t waypoints) {
  EpisodeResult& result = e.result;
  const double dt = e.options.approach.duration / std::max<double>(1.0, waypoints - 1.0);
  for (std::size_t k = 1; k < waypoints; ++k) {
    const JointVector v = (result.planned_joints[k] - result.planned_joints[k - 1]) / dt;
    for (int i = 0; i < kArmDof; ++i) {
      const double limit = e.options.approach.velocity_margin * e.arm.velocity_limit()(i);
      if (std::abs(v(i)) > limit) {
        result.verdict = Verdict::kUnfeasible;
        result.reason = "joint path breaks the velocity limit of " + e.arm.joint_names()[i] +
                        " between waypoints " + std::to_string(k - 1) + " and " +
                        std::to_string(k) + fmt(": %.2f rad/s > %.2f rad/s", std::abs(v(i)), limit);
        return false;
      }
    }
  }
  return true;
}

// Where execute_policy's closed-loop run ended: the last commanded point and joints, and the goal
// (moved with a moved target). ok is false when a control step had no IK solution.
struct LoopEnd {
  bool ok = true;
  Eigen::Vector3d last_target;
  JointVector q_target;
  Eigen::Vector3d final_goal;
};

// The policy in closed loop from `home`, with the wrist turning from yaw_from to yaw_to in phase
// (align_yaw), a push and a moved target when given.
LoopEnd run_closed_loop(Episode& e, const common::Policy& policy, const Eigen::Vector3d& start,
                        const Eigen::Vector3d& goal, double duration, const JointVector& home,
                        double yaw_from, double yaw_to, const Push* push, const TargetMove* move) {
  const ExecutionOptions& options = e.options;
  World& world = e.world;
  const double dt = world.options().dt;
  bool moved = false;
  // With a pre-grasp, the policy runs to the goal raised by pregrasp_height (see the descent).
  const Eigen::Vector3d raise =
      std::max(0.0, options.descent.pregrasp_height) * Eigen::Vector3d::UnitZ();
  LoopEnd end{true, start, home, goal};
  Eigen::VectorXd new_goal;
  std::unique_ptr<common::PolicyRun> run = policy.start(start, goal + raise, duration);
  Eigen::VectorXd target(3), target_vel(3), measured(3), measured_vel(3);
  const long max_steps = static_cast<long>(std::ceil((duration + 3.0) / dt));
  double push_until = -1.0;
  bool pushed = false;
  for (long k = 0; k < max_steps; ++k) {
    // The measured tool state goes back to a closed-loop policy only when it has left the
    // commanded one by more than the feedback threshold (a perturbation): otherwise the motors'
    // tracking lag would be fed back every step and slow the primitive down.
    Eigen::Isometry3d tip;
    Jacobian j;
    e.arm.fk_jacobian(world.arm_positions(), tip, j);
    measured = tip.translation();
    measured_vel = j.topRows<3>() * world.arm_velocities();
    const bool feedback = policy.closed_loop() && (tip.translation() - end.last_target).norm() >
                                                      options.approach.feedback_threshold;
    const Eigen::VectorXd* goal_now = nullptr;
    if (move && !moved && run->phase() >= move->phase) {
      moved = true;
      e.tracker.move_target(*move, e.current);
      end.final_goal = goal + move->offset;
      new_goal = end.final_goal + raise;
      goal_now = &new_goal;
    }
    const bool more = run->step(dt, feedback ? &measured : nullptr,
                                feedback ? &measured_vel : nullptr, goal_now, target, target_vel);
    const double yaw = yaw_at(yaw_from, yaw_to, run->phase());
    const IkResult r =
        solve_down(e.ik, target.head<3>(), options.grasp.align_yaw ? &yaw : nullptr, end.q_target);
    if (!r.ok) {
      e.result.verdict = Verdict::kUnfeasible;
      e.result.failed_waypoint = static_cast<int>(k);
      e.result.reason = "no IK solution for control step " + std::to_string(k) +
                        fmt(" at (%.3f, %.3f, %.3f) m", target(0), target(1), target(2));
      e.result.simulated_seconds = world.time();
      end.ok = false;
      return end;
    }
    const JointVector qd = (r.q - end.q_target) / dt;
    end.q_target = r.q;
    end.last_target = target.head<3>();
    e.result.planned_joints.push_back(end.q_target);
    world.set_arm_targets(end.q_target, more ? qd : JointVector::Zero());
    if (push && !pushed && run->phase() >= push->phase) {
      pushed = true;
      push_until = world.time() + push->duration;
    }
    if (world.time() < push_until) world.push(push->link, push->force);
    e.tracker.tick();
    if (!more) break;
  }
  return end;
}

// A straight descent along the polyline `corners` (the first is where the arm is commanded now):
// IK per centimetre, at the wrist's `yaw` when given, followed at the descent speed; `stop` may end
// it early (false). nullopt, with the verdict set, when a point has no IK solution.
std::optional<bool> descend(Episode& e, const std::vector<Eigen::Vector3d>& corners,
                            JointVector seed, const double* yaw,
                            const std::function<bool()>& stop) {
  std::vector<JointVector> samples{seed};
  double length = 0.0;
  for (std::size_t c = 1; c < corners.size(); ++c) {
    const Eigen::Vector3d a = corners[c - 1], b = corners[c];
    length += (b - a).norm();
    const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.01)) + 1);
    for (int i = 1; i < n; ++i) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / (n - 1));
      const IkResult r = solve_down(e.ik, p, yaw, samples.back());
      if (!r.ok) {
        e.result.verdict = Verdict::kUnfeasible;
        e.result.failed_waypoint = static_cast<int>(e.result.planned_joints.size());
        e.result.reason =
            "no IK solution for the descent" + fmt(" at (%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
        e.result.simulated_seconds = e.world.time();
        return std::nullopt;
      }
      samples.push_back(r.q);
      e.result.planned_joints.push_back(r.q);
    }
  }
  return e.tracker.follow(samples, length / std::max(1e-3, e.options.descent.speed), nullptr,
                          nullptr, nullptr, stop);
}

// The guarded descent from where the closed loop ended onto its goal (see DescentOptions). A touch
// counts once the fingers have been free of the target since the (re)start: a retry begins with a
// finger still on the rim. False when a point of it has no IK solution (the verdict is set).
bool guarded_descent(Episode& e, const LoopEnd& from, const double* yaw) {
  const DescentOptions& options = e.options.descent;
  World& world = e.world;
  Eigen::Vector3d aim = from.final_goal;
  int landed = 0;
  bool armed = false;
  auto on_target = [&] {
    const double height = world.link_pose(e.arm.tip_link()).translation().z() - aim.z();
    landed = fingers_on(e.tracker.contacts(), e.current.target);
    if (landed == 0) armed = true;
    return armed && height >= 0.01 && (landed == 1 || landed == -1);
  };
  std::vector<Eigen::Vector3d> corners{from.last_target, from.final_goal};
  JointVector seed = from.q_target;
  for (int attempt = 0;; ++attempt) {
    const bool guarded = attempt < options.retries;
    const std::optional<bool> done =
        descend(e, corners, seed, yaw, guarded ? std::function<bool()>(on_target) : nullptr);
    if (!done) return false;
    if (*done) return true;
    armed = false;
    // Stopped on the target: hold where the arm is, then rise, shift towards the finger that met
    // it (along the tool's y axis, the fingers' closing axis) and come down again.
    ++e.result.descent_retries;
    seed = world.arm_positions();
    world.set_arm_targets(seed, JointVector::Zero());
    e.tracker.hold(0.1);
    const Eigen::Isometry3d tool = world.link_pose(e.arm.tip_link());
    const Eigen::Vector3d closing = tool.linear().col(1);
    const Eigen::Vector3d shift =
        landed * options.shift * Eigen::Vector3d(closing.x(), closing.y(), 0.0);
    const Eigen::Vector3d up = tool.translation() + options.retreat * Eigen::Vector3d::UnitZ();
    aim += shift;
    corners = {tool.translation(), up, Eigen::Vector3d(aim.x(), aim.y(), up.z()), aim};
  }
}

}  // namespace

EpisodeResult execute_path(const RobotModel& model, const EpisodeScene& scene,
                           const common::Perception& perceived,
                           const std::vector<Eigen::Vector3d>& path,
                           const ExecutionOptions& options, const Push* push,
                           const TargetMove* move) {
  if (path.empty()) throw Error("execute: the approach path has no waypoints");
  check_target(scene);
  Episode e(model, scene, options);
  const Actor actor(model, perceived, options, e.ik);
  EpisodeResult& result = e.result;
  if (const std::string no = actor.refusal(); !no.empty()) return e.finish(Verdict::kWrong, no);
  // 1. IK per waypoint.
  const std::vector<IkResult> solutions = solve_approach(actor, path);
  for (const IkResult& r : solutions) result.planned_joints.push_back(r.q);
  if (!solutions.back().ok) {
    const std::size_t k = solutions.size() - 1;
    result.verdict = Verdict::kUnfeasible;
    result.failed_waypoint = static_cast<int>(k);
    result.reason =
        "no IK solution for waypoint " + std::to_string(k) + " of " + std::to_string(path.size()) +
        fmt(" at (%.3f, %.3f, %.3f) m", path[k].x(), path[k].y(), path[k].z()) +
        fmt(": best attempt %.1f mm and %.2f deg away", 1e3 * solutions.back().position_error,
            solutions.back().orientation_error * 180.0 / M_PI);
    return result;
  }
  // 2. The joint path's speed.
  if (!within_velocity_limits(e, path.size())) return result;
  // 3. The world; the arm starts at the first waypoint with the gripper open.
  e.build(result.planned_joints.front());
  // 4. Approach.
  e.tracker.follow(result.planned_joints, options.approach.duration, push, move, &e.current);
  e.tracker.hold(options.settle);
  return grasp_lift_return(e, result.planned_joints.front());
}

EpisodeResult execute_policy(const RobotModel& model, const EpisodeScene& scene,
                             const common::Perception& perceived, const common::Policy& policy,
                             const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                             double duration, const ExecutionOptions& options, const Push* push,
                             const TargetMove* move) {
  check_target(scene);
  if (policy.dims() != 3) {
    throw Error("execute: the policy moves " + std::to_string(policy.dims()) +
                " dimensions; the gripper needs 3 (xyz)");
  }
  Episode e(model, scene, options);
  const Actor actor(model, perceived, options, e.ik);
  if (const std::string no = actor.refusal(); !no.empty()) return e.finish(Verdict::kWrong, no);
  const IkResult home = e.ik.solve_axis(start, -Eigen::Vector3d::UnitZ(), neutral_pose());
  e.result.planned_joints.push_back(home.q);
  if (!home.ok) {
    e.result.verdict = Verdict::kUnfeasible;
    e.result.failed_waypoint = 0;
    e.result.reason = "no IK solution for the start" +
                      fmt(" (%.3f, %.3f, %.3f) m", start.x(), start.y(), start.z());
    return e.result;
  }
  e.build(home.q);
  const double yaw_from = tool_yaw(e.arm.fk(home.q).rotation());
  const double yaw_to = options.grasp.align_yaw ? actor.grasp_yaw(goal, yaw_from) : yaw_from;
  const LoopEnd end =
      run_closed_loop(e, policy, start, goal, duration, home.q, yaw_from, yaw_to, push, move);
  if (!end.ok) return e.result;
  if (options.descent.pregrasp_height > 0.0 &&
      !guarded_descent(e, end, options.grasp.align_yaw ? &yaw_to : nullptr)) {
    return e.result;
  }
  e.tracker.hold(options.settle);
  return grasp_lift_return(e, home.q);
}

PolicyChoice choose_policy(const RobotModel& model, const common::Perception& perceived,
                           const std::vector<const common::Policy*>& candidates,
                           const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                           double duration, const ExecutionOptions& options,
                           const ChoiceOptions& choice) {
  if (candidates.empty()) throw Error("choose_policy: no candidates");
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (candidates[i] == nullptr) throw Error("choose_policy: candidate " + std::to_string(i) + " is empty");
  }
  PolicyChoice out;
  const IkSolver ik(ArmChain::from_model(model), options.ik);
  const IkResult home = ik.solve_axis(start, -Eigen::Vector3d::UnitZ(), neutral_pose());
  if (!perceived.found || !home.ok) {
    out.scores.assign(candidates.size(), CandidateScore{});
    return out;
  }
  // As execute_policy: the wrist turns in phase from the start's yaw to the grasp's, and the
  // policy runs to the goal raised by the pre-grasp height.
  const std::vector<FingerFootprint> fingers =
      open_finger_footprints(model, options.world, ik.chain().tip_link());
  const bool align = options.grasp.align_yaw;
  const double yaw_from = tool_yaw(ik.chain().fk(home.q).rotation());
  const double yaw_to =
      align ? clear_grasp_yaw(perceived, goal, yaw_from, fingers, options.grasp.yaw_clearance).yaw
            : yaw_from;
  const Eigen::Vector3d raise =
      std::max(0.0, options.descent.pregrasp_height) * Eigen::Vector3d::UnitZ();
  const double dt = options.world.dt;
  const long max_steps = static_cast<long>(std::ceil((duration + 3.0) / dt));
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    CandidateScore score;
    score.clearance = std::numeric_limits<double>::infinity();
    std::unique_ptr<common::PolicyRun> run = candidates[i]->start(start, goal + raise, duration);
    Eigen::VectorXd target(3), target_vel(3);
    JointVector q = home.q;
    for (long k = 0; k < max_steps; ++k) {
      const bool more = run->step(dt, nullptr, nullptr, nullptr, target, target_vel);
      const double yaw = yaw_at(yaw_from, yaw_to, run->phase());
      const IkResult r = solve_down(ik, target.head<3>(), align ? &yaw : nullptr, q);
      if (!r.ok) {
        score.reachable = false;
        break;
      }
      q = r.q;
      const double turned = align ? yaw : tool_yaw(ik.chain().fk(q).rotation());
      score.clearance =
          std::min(score.clearance, finger_clearance(perceived, target.head<3>(), turned, fingers));
      if (!more) break;
    }
    const double value = score.reachable ? std::min(score.clearance, choice.enough)
                                         : -std::numeric_limits<double>::infinity();
    if (i == 0 || value > best + std::max(choice.resolution, 1e-9)) {
      best = value;
      out.index = static_cast<int>(i);
    }
    out.scores.push_back(score);
  }
  return out;
}

}  // namespace cmpflow::baxter
