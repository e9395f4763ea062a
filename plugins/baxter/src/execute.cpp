#include "cmpflow/baxter/execute.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>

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

// Steps 4b-6, shared by both executions: judge the approach's end, grasp, lift, return to `home`.
// `result` is the one the tracker records into; the verdict is written there and a copy returned.
EpisodeResult grasp_lift_return(World& world, Tracker& tracker, const IkSolver& ik,
                                const EpisodeScene& scene, const ExecutionOptions& options,
                                const JointVector home, EpisodeResult& result) {
  const ArmChain& arm = world.arm();
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d end = world.link_pose(arm.tip_link()).translation();
  result.final_distance = (end - scene.grasp_point).norm();
  auto finish = [&](Verdict v, std::string reason) {
    result.verdict = v;
    result.reason = std::move(reason);
    result.simulated_seconds = world.time();
    return result;
  };
  if (!result.touched.empty()) {
    return finish(Verdict::kWrong, "touched " + result.touched.front());
  }
  if (result.final_distance > options.goal_tolerance) {
    return finish(Verdict::kWrong,
                  fmt("approach ended %.1f cm from the target's grasp point (tolerance %.1f cm)",
                      100.0 * result.final_distance, 100.0 * options.goal_tolerance));
  }

  // 5. Grasp: close; attach once both fingers touch the target.
  world.set_gripper_target(0.0);
  tracker.hold(options.close_time);
  const int on = fingers_on(tracker.contacts(), scene.target);
  if (on != 2) {
    // Say where the target is against where it was put and against the tool: a target pushed
    // away during the approach and a tool beside or above it are different faults.
    const Eigen::Vector3d now = world.object_pose(scene.target).translation();
    const Eigen::Vector3d placed = scene.objects[scene.target].pose.translation();
    const Eigen::Vector3d off = end - (now + (scene.grasp_point - placed));
    return finish(
        Verdict::kWrong,
        std::string("grasp failed: ") + (on != 0 ? "only one finger" : "no finger") +
            " touches the target after closing" +
            fmt(" (the target moved %.1f cm from where it was placed; the tool is "
                "%.1f cm beside and %.1f cm above its grasp point)",
                100.0 * (now - placed).norm(), 100.0 * off.head<2>().norm(), 100.0 * off.z()));
  }
  world.attach(scene.target);
  const double z0 = world.object_pose(scene.target).translation().z();

  // 6. Lift, then return to the start, holding the target.
  const IkResult up =
      ik.solve_axis(end + options.lift * Eigen::Vector3d::UnitZ(), down, world.arm_positions());
  if (!up.ok) return finish(Verdict::kWrong, "grasp failed: no IK solution to lift the target");
  tracker.follow({world.arm_positions(), up.q}, options.lift_duration);
  tracker.hold(options.settle);
  result.lifted_by = world.object_pose(scene.target).translation().z() - z0;
  if (result.lifted_by < 0.8 * options.lift) {
    return finish(Verdict::kWrong, fmt("grasp failed: the target rose %.1f cm of %.1f cm",
                                       100.0 * result.lifted_by, 100.0 * options.lift));
  }
  tracker.follow({world.arm_positions(), home}, options.return_duration);
  tracker.hold(options.settle);
  if (!result.touched.empty()) {
    return finish(Verdict::kWrong, "touched " + result.touched.front());
  }
  const int retries = result.descent_retries;
  return finish(
      Verdict::kSuccess,
      fmt("target lifted %.1f cm and brought back; approach ended %.1f mm from the "
          "grasp point",
          100.0 * result.lifted_by, 1e3 * result.final_distance) +
          (retries == 0   ? std::string()
           : retries == 1 ? std::string(" (the descent retried once)")
                          : " (the descent retried " + std::to_string(retries) + " times)"));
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

// How often a grasp yaw closing across `object` repeats: every 180 degrees for a box (its narrow
// side), every 90 for equal sides, and 0 for a round solid (any yaw closes across it).
double grasp_period(const ObjectSpec& object) {
  if (object.kind != ObjectSpec::Kind::kBox) return 0.0;
  return std::abs(object.size.x() - object.size.y()) < 1e-6 ? 0.5 * M_PI : M_PI;
}

}  // namespace

double grasp_yaw(const ObjectSpec& object, double current) {
  const double period = grasp_period(object);
  if (period == 0.0) return current;
  const Eigen::Matrix3d r = object.pose.rotation();
  const double theta = std::atan2(r(1, 0), r(0, 0));  // the object's x axis in the base's xy
  // The tool's y axis is (sin yaw, -cos yaw): along the object's x axis at yaw = theta + 90 deg,
  // along its y axis at yaw = theta.
  const double base =
      period == M_PI && object.size.x() < object.size.y() ? theta + 0.5 * M_PI : theta;
  const double k = std::round((current - base) / period);
  return base + k * period;
}

namespace {

// A link's pose in the model's root frame with the movable joints at `q` (by joint name; absent
// ones at zero).
Eigen::Isometry3d link_in_root(const RobotModel& model, const std::string& link,
                               const std::vector<std::pair<std::string, double>>& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int l = model.find_link(link); l >= 0 && model.links()[l].parent_joint >= 0;) {
    const Joint& j = model.joints()[model.links()[l].parent_joint];
    double v = 0.0;
    for (const auto& [name, value] : q) {
      if (name == j.name) v = value;
    }
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    if (j.type == Joint::Type::kPrismatic) motion.translate(v * j.axis);
    if (j.type == Joint::Type::kRevolute) motion.rotate(Eigen::AngleAxisd(v, j.axis));
    pose = j.origin * motion * pose;
    l = model.find_link(j.parent);
  }
  return pose;
}

// A convex polygon in the base's xy, counter-clockwise.
using Polygon = std::vector<Eigen::Vector2d>;

// The rectangle of half extents `half` about `centre` in a frame turned by `r` (its xy block).
Polygon rectangle(const Eigen::Vector2d& centre, const Eigen::Vector2d& half,
                  const Eigen::Matrix2d& r) {
  Polygon p;
  for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
    p.push_back(centre + r * Eigen::Vector2d(sx * half.x(), sy * half.y()));
  }
  // A mirroring r (a top-down tool frame's xy block is one) turns the order clockwise.
  if (r.determinant() < 0) std::reverse(p.begin(), p.end());
  return p;
}

// An object's footprint: a box's rectangle; a round solid's circle as the regular 24-gon around it.
Polygon footprint(const ObjectSpec& o) {
  const Eigen::Vector2d c = o.pose.translation().head<2>();
  if (o.kind == ObjectSpec::Kind::kBox) {
    return rectangle(c, 0.5 * o.size.head<2>(), o.pose.linear().topLeftCorner<2, 2>());
  }
  constexpr int kSides = 24;
  const double r = 0.5 * o.size.x() / std::cos(M_PI / kSides);
  Polygon p;
  for (int k = 0; k < kSides; ++k) {
    const double a = 2.0 * M_PI * k / kSides;
    p.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return p;
}

// Signed separation of two convex polygons by the separating-axis test: > 0, a lower bound of
// their distance (exact when a vertex faces an edge); < 0, minus their penetration depth.
double separation(const Polygon& a, const Polygon& b) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& [p, q] : {std::pair{&a, &b}, {&b, &a}}) {
    for (std::size_t i = 0; i < p->size(); ++i) {
      const Eigen::Vector2d e = (*p)[(i + 1) % p->size()] - (*p)[i];
      const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();  // outward (CCW)
      double gap = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& v : *q) gap = std::min(gap, n.dot(v - (*p)[i]));
      best = std::max(best, gap);
    }
  }
  return best;
}

// The fingers' clearance from the other objects with the tool at `tool` and turned to `yaw`.
double finger_clearance(const EpisodeScene& scene, const Eigen::Vector3d& tool, double yaw,
                        const std::vector<FingerFootprint>& fingers) {
  const Eigen::Matrix2d r = top_down_rotation(yaw).topLeftCorner<2, 2>();
  const Eigen::Matrix3d r3 = top_down_rotation(yaw);
  double clearance = std::numeric_limits<double>::infinity();
  for (const FingerFootprint& f : fingers) {
    // The tool's z points down: the finger spans tool.z - z_high .. tool.z - z_low in the base.
    const double low = tool.z() + r3(2, 2) * (r3(2, 2) < 0 ? f.z_high : f.z_low);
    const double high = tool.z() + r3(2, 2) * (r3(2, 2) < 0 ? f.z_low : f.z_high);
    const Polygon finger = rectangle(tool.head<2>() + r * f.centre, f.half, r);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      if (static_cast<int>(i) == scene.target) continue;
      const ObjectSpec& o = scene.objects[i];
      const double half_height = 0.5 * o.size.z();
      const double z = o.pose.translation().z();
      if (z + half_height < low || z - half_height > high) continue;
      clearance = std::min(clearance, separation(finger, footprint(o)));
    }
  }
  return clearance;
}

}  // namespace

std::vector<FingerFootprint> open_finger_footprints(const RobotModel& model,
                                                    const WorldOptions& world,
                                                    const std::string& tool_link) {
  model.link(tool_link);  // throws, naming the known links, when absent
  std::vector<std::pair<std::string, double>> open;
  for (const std::string& name : {world.left_finger, world.right_finger}) {
    const Joint& j = model.joint(name);
    open.emplace_back(name, std::abs(j.upper) >= std::abs(j.lower) ? j.upper : j.lower);
  }
  const Eigen::Isometry3d tool_inv = link_in_root(model, tool_link, open).inverse();
  std::vector<FingerFootprint> fingers;
  for (const std::string& name : {world.left_finger, world.right_finger}) {
    const std::string& link = model.joint(name).child;
    const Eigen::Isometry3d in_tool = tool_inv * link_in_root(model, link, open);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const Shape& s : model.link(link).collisions) {
      const Eigen::Vector3d half = s.kind == Shape::Kind::kBox ? Eigen::Vector3d(0.5 * s.box_size)
                                   : s.kind == Shape::Kind::kCylinder
                                       ? Eigen::Vector3d(s.radius, s.radius, 0.5 * s.length)
                                       : Eigen::Vector3d::Constant(s.radius);
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d local((corner & 1 ? 1 : -1) * half.x(),
                                    (corner & 2 ? 1 : -1) * half.y(),
                                    (corner & 4 ? 1 : -1) * half.z());
        const Eigen::Vector3d p = in_tool * (s.origin * local);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    if (!(lo.array() <= hi.array()).all()) {
      throw Error("finger footprints: link '" + link + "' (moved by " + name +
                  ") has no collision shape; the fingers' clearance needs one");
    }
    FingerFootprint f;
    f.centre = 0.5 * (lo + hi).head<2>();
    f.half = 0.5 * (hi - lo).head<2>();
    f.z_low = lo.z();
    f.z_high = hi.z();
    fingers.push_back(f);
  }
  return fingers;
}

GraspYaw clear_grasp_yaw(const EpisodeScene& scene, const Eigen::Vector3d& tool, double current,
                         const std::vector<FingerFootprint>& fingers, double enough) {
  if (scene.target < 0 || scene.target >= static_cast<int>(scene.objects.size())) {
    throw Error("grasp yaw: target index " + std::to_string(scene.target) + " is not among the " +
                std::to_string(scene.objects.size()) + " objects");
  }
  const ObjectSpec& target = scene.objects[scene.target];
  const double nearest = grasp_yaw(target, current);
  if (enough <= 0.0) return {nearest, finger_clearance(scene, tool, nearest, fingers)};
  // The candidates: the grasp yaws within 90 degrees of the current one.
  const double period = grasp_period(target);
  const double step = period > 0.0 ? period : M_PI / 24.0;  // round: tried every 7.5 degrees
  std::vector<double> candidates;
  for (int k = -static_cast<int>(std::ceil(M_PI / step)); k * step <= M_PI; ++k) {
    const double yaw = nearest + k * step;
    if (std::abs(yaw - current) <= 0.5 * M_PI + 1e-9) candidates.push_back(yaw);
  }
  GraspYaw best{nearest, -std::numeric_limits<double>::infinity()};
  double best_score = -std::numeric_limits<double>::infinity();
  for (double yaw : candidates) {
    const double c = finger_clearance(scene, tool, yaw, fingers);
    const double score = std::min(c, enough);
    const bool better = score > best_score + 1e-9 ||
                        (score > best_score - 1e-9 &&
                         std::abs(yaw - current) < std::abs(best.yaw - current) - 1e-9);
    if (better) {
      best = {yaw, c};
      best_score = score;
    }
  }
  return best;
}

const char* to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kSuccess:
      return "success";
    case Verdict::kUnfeasible:
      return "unfeasible";
    case Verdict::kWrong:
      return "wrong";
  }
  return "?";
}

EpisodeResult execute_path(const RobotModel& model, const EpisodeScene& scene,
                           const std::vector<Eigen::Vector3d>& path,
                           const ExecutionOptions& options, const Push* push,
                           const TargetMove* move) {
  if (path.empty()) throw Error("execute: the approach path has no waypoints");
  if (scene.target < 0 || scene.target >= static_cast<int>(scene.objects.size())) {
    throw Error("execute: target index " + std::to_string(scene.target) + " is not among the " +
                std::to_string(scene.objects.size()) + " objects");
  }
  EpisodeResult result;
  World world(model, options.world);
  const ArmChain& arm = world.arm();
  const IkSolver ik(arm, options.ik);
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();

  // 1. IK per waypoint, seeded by the previous solution; with align_yaw the wrist turns from the
  //    first waypoint's free yaw to the grasp's, evenly over the waypoints.
  std::vector<IkResult> solutions = ik.solve_path(path, down, neutral_pose());
  if (options.align_yaw && solutions.back().ok && path.size() > 1) {
    const double from = tool_yaw(arm.fk(solutions.front().q).rotation());
    const double to = clear_grasp_yaw(scene, path.back(), from,
                                      open_finger_footprints(model, options.world, arm.tip_link()),
                                      options.yaw_clearance)
                          .yaw;
    std::vector<IkResult> turned{solutions.front()};
    for (std::size_t k = 1; k < path.size(); ++k) {
      const double u = static_cast<double>(k) / static_cast<double>(path.size() - 1);
      const double yaw = yaw_at(from, to, u);
      turned.push_back(solve_down(ik, path[k], &yaw, turned.back().q));
      if (!turned.back().ok) break;
    }
    solutions = std::move(turned);
  }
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
  // 2. The joint path's speed, with the waypoints evenly spaced over the approach duration.
  const double dt = options.approach_duration / std::max<double>(1.0, path.size() - 1.0);
  for (std::size_t k = 1; k < path.size(); ++k) {
    const JointVector v = (result.planned_joints[k] - result.planned_joints[k - 1]) / dt;
    for (int i = 0; i < kArmDof; ++i) {
      const double limit = options.velocity_margin * arm.velocity_limit()(i);
      if (std::abs(v(i)) > limit) {
        result.verdict = Verdict::kUnfeasible;
        result.reason = "joint path breaks the velocity limit of " + arm.joint_names()[i] +
                        " between waypoints " + std::to_string(k - 1) + " and " +
                        std::to_string(k) + fmt(": %.2f rad/s > %.2f rad/s", std::abs(v(i)), limit);
        return result;
      }
    }
  }

  // 3. The world; the arm starts at the first waypoint with the gripper open.
  world.add_table(scene.table_centre, scene.table_size);
  for (const ObjectSpec& o : scene.objects) world.add_object(o);
  world.reset_arm(result.planned_joints.front());
  world.set_gripper_target(world.max_opening());
  EpisodeScene current = scene;  // the grasp point follows a moved target
  Tracker tracker(world, current, options, result);
  tracker.hold(options.settle);

  // 4. Approach.
  tracker.follow(result.planned_joints, options.approach_duration, push, move, &current);
  tracker.hold(options.settle);
  return grasp_lift_return(world, tracker, ik, current, options, result.planned_joints.front(),
                           result);
}

EpisodeResult execute_policy(const RobotModel& model, const EpisodeScene& scene,
                             const common::Policy& policy, const Eigen::Vector3d& start,
                             const Eigen::Vector3d& goal, double duration,
                             const ExecutionOptions& options, const Push* push,
                             const TargetMove* move) {
  if (scene.target < 0 || scene.target >= static_cast<int>(scene.objects.size())) {
    throw Error("execute: target index " + std::to_string(scene.target) + " is not among the " +
                std::to_string(scene.objects.size()) + " objects");
  }
  if (policy.dims() != 3) {
    throw Error("execute: the policy moves " + std::to_string(policy.dims()) +
                " dimensions; the gripper needs 3 (xyz)");
  }
  EpisodeResult result;
  World world(model, options.world);
  const ArmChain& arm = world.arm();
  const IkSolver ik(arm, options.ik);
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const IkResult home = ik.solve_axis(start, down, neutral_pose());
  result.planned_joints.push_back(home.q);
  if (!home.ok) {
    result.verdict = Verdict::kUnfeasible;
    result.failed_waypoint = 0;
    result.reason = "no IK solution for the start" +
                    fmt(" (%.3f, %.3f, %.3f) m", start.x(), start.y(), start.z());
    return result;
  }
  world.add_table(scene.table_centre, scene.table_size);
  for (const ObjectSpec& o : scene.objects) world.add_object(o);
  world.reset_arm(home.q);
  world.set_gripper_target(world.max_opening());
  EpisodeScene current = scene;  // the grasp point follows a moved target
  Tracker tracker(world, current, options, result);
  tracker.hold(options.settle);

  const double dt = world.options().dt;
  const double yaw_from = tool_yaw(arm.fk(home.q).rotation());
  const double yaw_to =
      clear_grasp_yaw(scene, goal, yaw_from,
                      open_finger_footprints(model, options.world, arm.tip_link()),
                      options.yaw_clearance)
          .yaw;
  bool moved = false;
  // With a pre-grasp, the policy runs to the goal raised by pregrasp_height (see the descent
  // below).
  const Eigen::Vector3d raise = std::max(0.0, options.pregrasp_height) * Eigen::Vector3d::UnitZ();
  Eigen::Vector3d final_goal = goal;
  Eigen::VectorXd new_goal;
  std::unique_ptr<common::PolicyRun> run = policy.start(start, goal + raise, duration);
  Eigen::VectorXd target(3), target_vel(3), measured(3), measured_vel(3);
  Eigen::Vector3d last_target = start;
  JointVector q_target = home.q;
  const long max_steps = static_cast<long>(std::ceil((duration + 3.0) / dt));
  double push_until = -1.0;
  bool pushed = false;
  for (long k = 0; k < max_steps; ++k) {
    // The measured tool state goes back to a closed-loop policy only when it has left the
    // commanded one by more than the feedback threshold (a perturbation): otherwise the motors'
    // tracking lag would be fed back every step and slow the primitive down.
    Eigen::Isometry3d tip;
    Jacobian j;
    arm.fk_jacobian(world.arm_positions(), tip, j);
    measured = tip.translation();
    measured_vel = j.topRows<3>() * world.arm_velocities();
    const bool feedback = policy.closed_loop() &&
                          (tip.translation() - last_target).norm() > options.feedback_threshold;
    const Eigen::VectorXd* goal_now = nullptr;
    if (move && !moved && run->phase() >= move->phase) {
      moved = true;
      tracker.move_target(*move, current);
      final_goal = goal + move->offset;
      new_goal = final_goal + raise;
      goal_now = &new_goal;
    }
    const bool more = run->step(dt, feedback ? &measured : nullptr,
                                feedback ? &measured_vel : nullptr, goal_now, target, target_vel);
    const double yaw = yaw_at(yaw_from, yaw_to, run->phase());
    const IkResult r =
        solve_down(ik, target.head<3>(), options.align_yaw ? &yaw : nullptr, q_target);
    if (!r.ok) {
      result.verdict = Verdict::kUnfeasible;
      result.failed_waypoint = static_cast<int>(k);
      result.reason = "no IK solution for control step " + std::to_string(k) +
                      fmt(" at (%.3f, %.3f, %.3f) m", target(0), target(1), target(2));
      result.simulated_seconds = world.time();
      return result;
    }
    const JointVector qd = (r.q - q_target) / dt;
    q_target = r.q;
    last_target = target.head<3>();
    result.planned_joints.push_back(q_target);
    world.set_arm_targets(q_target, more ? qd : JointVector::Zero());
    if (push && !pushed && run->phase() >= push->phase) {
      pushed = true;
      push_until = world.time() + push->duration;
    }
    if (world.time() < push_until) world.push(push->link, push->force);
    tracker.tick();
    if (!more) break;
  }
  if (options.pregrasp_height > 0.0) {
    // The descent: from the last commanded point straight down onto the goal, IK per centimetre
    // along the polyline `corners` (the first is where the arm is commanded now).
    auto descend = [&](const std::vector<Eigen::Vector3d>& corners, JointVector seed,
                       const std::function<bool()>& stop) -> std::optional<bool> {
      std::vector<JointVector> samples{seed};
      double length = 0.0;
      for (std::size_t c = 1; c < corners.size(); ++c) {
        const Eigen::Vector3d a = corners[c - 1], b = corners[c];
        length += (b - a).norm();
        const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.01)) + 1);
        for (int i = 1; i < n; ++i) {
          const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / (n - 1));
          const IkResult r =
              solve_down(ik, p, options.align_yaw ? &yaw_to : nullptr, samples.back());
          if (!r.ok) {
            result.verdict = Verdict::kUnfeasible;
            result.failed_waypoint = static_cast<int>(result.planned_joints.size());
            result.reason = "no IK solution for the descent" +
                            fmt(" at (%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
            result.simulated_seconds = world.time();
            return std::nullopt;
          }
          samples.push_back(r.q);
          result.planned_joints.push_back(r.q);
        }
      }
      return tracker.follow(samples, length / std::max(1e-3, options.descent_speed), nullptr,
                            nullptr, nullptr, stop);
    };
    // Guarded: a finger on the target above the goal stops the descent (see ExecutionOptions).
    // A touch counts once the fingers have been free of the target since the (re)start: a retry
    // begins with a finger still on the rim.
    Eigen::Vector3d aim = final_goal;
    int landed = 0;
    bool armed = false;
    auto on_target = [&] {
      const double height = world.link_pose(arm.tip_link()).translation().z() - aim.z();
      landed = fingers_on(tracker.contacts(), current.target);
      if (landed == 0) armed = true;
      return armed && height >= 0.01 && (landed == 1 || landed == -1);
    };
    std::vector<Eigen::Vector3d> corners{last_target, final_goal};
    JointVector seed = q_target;
    for (int attempt = 0;; ++attempt) {
      const bool guarded = attempt < options.descent_retries;
      const std::optional<bool> done =
          descend(corners, seed, guarded ? std::function<bool()>(on_target) : nullptr);
      if (!done) return result;
      if (*done) break;
      armed = false;
      // Stopped on the target: hold where the arm is, then rise, shift towards the finger that
      // met it (along the tool's y axis, the fingers' closing axis) and come down again.
      ++result.descent_retries;
      seed = world.arm_positions();
      world.set_arm_targets(seed, JointVector::Zero());
      tracker.hold(0.1);
      const Eigen::Isometry3d tool = world.link_pose(arm.tip_link());
      const Eigen::Vector3d closing = tool.linear().col(1);
      const Eigen::Vector3d shift =
          landed * options.descent_shift * Eigen::Vector3d(closing.x(), closing.y(), 0.0);
      const Eigen::Vector3d up =
          tool.translation() + options.descent_retreat * Eigen::Vector3d::UnitZ();
      aim += shift;
      corners = {tool.translation(), up, Eigen::Vector3d(aim.x(), aim.y(), up.z()), aim};
    }
  }
  tracker.hold(options.settle);
  return grasp_lift_return(world, tracker, ik, current, options, home.q, result);
}

}  // namespace cmpflow::baxter
