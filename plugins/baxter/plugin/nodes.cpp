// The baxter plugin's nodes. baxter.ExecuteEpisode runs a planned or generated approach on the
// simulated Baxter and judges it (docs/baxter.md); the work is cmpflow_baxter_lib's execute_path,
// this file only converts the common types and declares the contract.
#include <array>
#include <atomic>
#include <cmath>
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/hash.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/policy/policy.hpp>
#include <cmpflow/policy/policy_set.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/outcome.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/reach_map.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <thread>
#include <vector>

#include "cmpflow/baxter/reach.hpp"
#include "cmpflow/baxter/render.hpp"

namespace cmpflow::baxter {
namespace {

ObjectSpec to_spec(const common::SceneObject& o) {
  ObjectSpec s;
  switch (o.shape) {
    case common::Shape::kBox:
      s.kind = ObjectSpec::Kind::kBox;
      break;
    case common::Shape::kCylinder:
      s.kind = ObjectSpec::Kind::kCylinder;
      break;
    case common::Shape::kSphere:
      s.kind = ObjectSpec::Kind::kSphere;
      break;
  }
  s.size = o.size;
  s.pose = Eigen::Isometry3d::Identity();
  s.pose.translation() = o.position;
  s.pose.linear() = Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.mass = o.mass;
  return s;
}

std::array<double, 3> to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d to_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

template <class Rows>
Eigen::MatrixXd stack(const std::vector<Rows>& rows, int cols) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), cols);
  for (std::size_t i = 0; i < rows.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = rows[i];
  return m;
}

// The episode scene of a common::Scene and the task's target; throws when the class is absent.
EpisodeScene episode_scene(const common::Scene& scene, const common::Task& task) {
  const common::SceneObject* target = scene.find_class(task.target_class);
  if (!target) {
    throw Error("the scene has no object of the task's class " + std::to_string(task.target_class) +
                " ('" + task.target_name + "')");
  }
  EpisodeScene es;
  es.table = scene.table;
  for (const common::SceneObject& o : scene.objects) {
    es.objects.push_back(to_spec(o));
    es.names.push_back(o.class_name);
  }
  es.target = static_cast<int>(target - scene.objects.data());
  es.grasp_point = common::grasp_point(*target);
  return es;
}

common::Outcome to_outcome(const EpisodeResult& r, std::int64_t tick, const std::string& label,
                           int target_class, Eigen::MatrixXd planned) {
  common::Outcome o;
  o.episode = tick;
  o.label = label;
  o.target_class = target_class;
  o.verdict = r.verdict;
  o.reason = r.reason;
  o.failed_waypoint = r.failed_waypoint;
  o.touched = r.touched;
  o.approach_error_m = r.final_distance;
  o.lifted = r.verdict == Verdict::kSuccess;
  o.planned = std::move(planned);
  o.executed = stack(r.executed_tool, 3);
  o.joints = stack(r.executed_joints, kArmDof);
  o.sim_seconds = r.simulated_seconds;
  return o;
}

// The settings both execute nodes have: the robot, the label, the rendering and the execution.
struct RobotRun {
  std::string urdf;  // empty: the plugin's own baxter.urdf
  std::string label;
  bool render = false;
  ExecutionOptions execution;
};

// baxter.ExecuteEpisode's settings.
struct EpisodeNodeOptions {
  RobotRun run;
};

// How baxter.ExecutePolicy picks among a policy and its alternatives (choose_policy).
enum class Choose { kFirst, kClearance };

// baxter.ExecutePolicy's settings. A phase of -1 is "none": no push, no moved target.
struct PolicyNodeOptions {
  RobotRun run;
  double duration = 4.0;  // s, the primitive's
  Push push = [] {
    Push p;
    p.phase = -1.0;
    return p;
  }();
  std::array<double, 3> push_force = to_array(Push{}.force);
  TargetMove move = [] {
    TargetMove m;
    m.phase = -1.0;
    return m;
  }();
  std::array<double, 3> move_offset = to_array(TargetMove{}.offset);
  Choose choose = Choose::kFirst;  // among the policy's alternatives
  ChoiceOptions choice;
};

// A field of O's RobotRun, or of a part of its ExecutionOptions.
template <class O, class F>
FieldRef<O, F> run_field(F RobotRun::*f) {
  return cmpflow::field(&O::run, f);
}
template <class O, class Part, class F>
FieldRef<O, F> exec_field(Part ExecutionOptions::*part, F Part::*f) {
  return {[part, f](O& o) -> F& { return (o.run.execution.*part).*f; }};
}

// The file of the `urdf` param (empty: the plugin's own).
std::string urdf_path(const RobotRun& run) {
  return run.urdf.empty() ? default_urdf_path() : run.urdf;
}

// That robot, checked to have the executing arm, so that a model without it fails in open(), not
// on tick 0.
std::unique_ptr<RobotModel> load_model(const RobotRun& run) {
  auto model = std::make_unique<RobotModel>(RobotModel::from_file(urdf_path(run)));
  ArmChain::from_model(*model);
  return model;
}

// Draws the episode as <artifacts>/episode_<tick>.png and returns its path.
std::string write_picture(Context& ctx, const RobotModel& model, const EpisodeScene& es,
                          const std::vector<Eigen::Vector3d>& planned, const EpisodeResult& r) {
  const auto file = ctx.artifacts_dir() / ("episode_" + std::to_string(ctx.tick()) + ".png");
  const cv::Mat picture = render_episode(ArmChain::from_model(model), es, planned, r);
  write_atomic(file, [&](const std::filesystem::path& tmp) { cv::imwrite(tmp.string(), picture); });
  return file.string();
}

// What both execute nodes have (O: their options struct): the picture port, and the params of the
// robot, the label, the grasp and its judgement, the simulation and the rendering.
template <class O>
Contract& execution_contract(Contract& c) {
  return c
      .output("picture", "String", Port::kStream,
              "path of the episode's picture (with render: true; else empty)")
      .param("urdf", run_field<O>(&RobotRun::urdf),
             "robot description (empty: the plugin's own baxter.urdf)")
      .param("label", run_field<O>(&RobotRun::label),
             "the model or variant being evaluated (for tables)")
      .param("goal_tolerance",
             exec_field<O>(&ExecutionOptions::approach, &ApproachOptions::goal_tolerance), 0.0, 1.0,
             "largest distance from the approach's end to the grasp point (m)")
      .param("lift", exec_field<O>(&ExecutionOptions::grasp, &GraspOptions::lift), 0.0, 0.5,
             "how high the target is lifted (m)")
      .input("perception", "Perception", Port::kStream,
             "what the robot perceived: the target's yaw and the neighbours the grasp "
             "decides from (the controller reads this, never the scene)")
      .param("align_yaw", exec_field<O>(&ExecutionOptions::grasp, &GraspOptions::align_yaw),
             "turn the wrist during the approach so that the fingers close across the "
             "target's narrower side (its perceived yaw); false: the IK's free yaw")
      .param("yaw_clearance", exec_field<O>(&ExecutionOptions::grasp, &GraspOptions::yaw_clearance),
             0.0, 0.2,
             "with align_yaw: the fingers' clearance from the perceived neighbours (m) that "
             "counts as enough when choosing among the yaws that close across the target (a "
             "round or square one has several); 0: the smallest turn")
      .param("min_confidence",
             exec_field<O>(&ExecutionOptions::grasp, &GraspOptions::min_confidence), 0.0, 1.0,
             "a perception less confident than this, or one without a target, is not acted "
             "on: the episode is wrong with the perception's reason")
      .param("solver_iterations",
             exec_field<O>(&ExecutionOptions::world, &WorldOptions::solver_iterations), 1, 1000,
             "Bullet solver iterations per step")
      .param("render", run_field<O>(&RobotRun::render),
             "also draw each episode as <artifacts>/episode_<tick>.png (top and side view)")
      .fingerprint([](const Params& p) {  // the robot description is data: its edits re-run
        return sha256_file(urdf_path(p.options<O>().run));
      })
      .reentrant()
      .version(3);  // 3: the perception input; 2: the pictures' text drawn by cmpflow_draw
}

class ExecuteEpisode : public Node {
 public:
  using O = EpisodeNodeOptions;
  static Contract contract() {
    Contract c("baxter.ExecuteEpisode",
               "Execute an approach trajectory on the simulated Baxter (IK per waypoint, joint "
               "motors, grasp, lift, return) and judge it: success, unfeasible, wrong");
    c.input("scene", "Scene", Port::kStream,
            "the world: the table and objects Bullet is built from and the verdict judges")
        .input("task", "Task", Port::kStream, "which object is the target")
        .input("trajectory", "Trajectory", Port::kStream,
               "the gripper's approach path, xyz of the tool frame in the base frame")
        .output("outcome", "Outcome", Port::kStream, "verdict, reason, planned and executed paths")
        .param("approach_duration",
               exec_field<O>(&ExecutionOptions::approach, &ApproachOptions::duration), 0.1, 120.0,
               "seconds for the whole approach")
        .param("velocity_margin",
               exec_field<O>(&ExecutionOptions::approach, &ApproachOptions::velocity_margin), 0.01,
               10.0, "fraction of the URDF joint velocities the joint path may use")
        .param("dt", exec_field<O>(&ExecutionOptions::world, &WorldOptions::dt), 1e-4, 0.1,
               "simulation step (s)");
    return execution_contract<O>(c);
  }

  void open(Context& ctx) override {
    opt_ = ctx.options<O>();
    model_ = load_model(opt_.run);
  }

  void process(Context& ctx) override {
    const auto& scene = ctx.in<common::Scene>("scene");
    const auto& task = ctx.in<common::Task>("task");
    const auto& trajectory = ctx.in<common::Trajectory>("trajectory");
    if (trajectory.dims() != 3 || trajectory.samples() < 1) {
      throw Error("the trajectory must be T x 3 (xyz), found " +
                  std::to_string(trajectory.samples()) + " x " + std::to_string(trajectory.dims()));
    }
    const EpisodeScene es = episode_scene(scene, task);
    std::vector<Eigen::Vector3d> path;
    for (Eigen::Index t = 0; t < trajectory.samples(); ++t) {
      path.emplace_back(trajectory.positions.row(t).transpose());
    }
    const auto& perceived = ctx.in<common::Perception>("perception");
    const EpisodeResult r = execute_path(*model_, es, perceived, path, opt_.run.execution);
    ctx.out<std::string>("picture",
                         opt_.run.render ? write_picture(ctx, *model_, es, path, r) : "");
    ctx.out<common::Outcome>("outcome", to_outcome(r, ctx.tick(), opt_.run.label, task.target_class,
                                                   trajectory.positions));
  }

 private:
  std::unique_ptr<RobotModel> model_;
  O opt_;
};

class ExecutePolicy : public Node {
 public:
  using O = PolicyNodeOptions;
  static Contract contract() {
    Contract c("baxter.ExecutePolicy",
               "Run a movement primitive in closed loop on the simulated Baxter (the force-space "
               "MCS: measured state fed back after a perturbation), then grasp, lift, return, and "
               "judge it");
    c.input("scene", "Scene", Port::kStream,
            "the world: the table and objects Bullet is built from and the verdict judges; its "
            "start is x0")
        .input("task", "Task", Port::kStream, "which object is the target")
        .input("policy", "Policy", Port::kStream, "the primitive (primitives.MakePolicy)")
        .optional_input("goal", "Goal", Port::kStream,
                        "the goal (default: the perceived target's grasp point)")
        .optional_input("alternatives", "PolicySet", Port::kStream,
                        "further draws of the same model as policies (sampling.MakePolicies), "
                        "which `choose` may run instead of `policy`")
        .output("outcome", "Outcome", Port::kStream, "verdict, reason, executed paths")
        .param("duration", &O::duration, 0.1, 120.0, "the primitive's duration (s)")
        .param("feedback_threshold",
               exec_field<O>(&ExecutionOptions::approach, &ApproachOptions::feedback_threshold),
               0.0, 1.0, "the measured state is fed back beyond this distance from the command (m)")
        .param("pregrasp_height",
               exec_field<O>(&ExecutionOptions::descent, &DescentOptions::pregrasp_height), 0.0,
               0.5,
               "run the primitive to the goal raised by this much, then descend straight "
               "onto it (m; 0: the primitive goes to the goal itself)")
        .param("descent_speed", exec_field<O>(&ExecutionOptions::descent, &DescentOptions::speed),
               0.005, 1.0, "speed of that descent (m/s)")
        .param("descent_retries",
               exec_field<O>(&ExecutionOptions::descent, &DescentOptions::retries), 0, 10,
               "guarded descent: times a finger landing on the target above the goal stops "
               "the descent, which rises, shifts towards that finger and comes down again "
               "(0: it runs through)")
        .param("descent_shift", exec_field<O>(&ExecutionOptions::descent, &DescentOptions::shift),
               0.0, 0.05, "each retry's shift (m)")
        .param("descent_retreat",
               exec_field<O>(&ExecutionOptions::descent, &DescentOptions::retreat), 0.0, 0.2,
               "how far each retry rises first (m)")
        .param("push_phase", field(&O::push, &Push::phase), -1.0, 1.0,
               "phase of a push on the arm (-1: none)")
        .param("push_duration", field(&O::push, &Push::duration), 0.0, 10.0,
               "how long the push lasts (s)")
        .param("push_force", &O::push_force, "push force, base frame (N)")
        .param("push_link", field(&O::push, &Push::link), "the pushed link")
        .param("move_phase", field(&O::move, &TargetMove::phase), -1.0, 1.0,
               "phase at which the target moves (-1: never); the policy gets the new goal")
        .param("move_offset", &O::move_offset, "how far the target moves (m)")
        .param("choose", &O::choose, {{"first", Choose::kFirst}, {"clearance", Choose::kClearance}},
               "with alternatives wired: run `policy` itself, or of it and the alternatives the "
               "one whose predicted approach keeps the open fingers "
               "clearest of the perceived neighbours, within reach (docs/baxter.md, \"Choosing "
               "among samples\")")
        .param("choose_enough", field(&O::choice, &ChoiceOptions::enough), 0.0, 0.5,
               "choose: clearance counted up to this (m): of the draws that keep it, the first")
        .param("choose_resolution", field(&O::choice, &ChoiceOptions::resolution), 0.0, 0.1,
               "choose: a draw replaces an earlier one only if it clears by more than this (m)")
        .uncacheable();
    return execution_contract<O>(c);
  }

  void open(Context& ctx) override {
    opt_ = ctx.options<O>();
    model_ = load_model(opt_.run);
    opt_.push.force = to_vector(opt_.push_force);
    opt_.move.offset = to_vector(opt_.move_offset);
    if (opt_.push.phase >= 0.0) {
      World probe(*model_);
      probe.link_pose(opt_.push.link);  // an unknown link is an error now, not on tick 0
    }
  }

  void process(Context& ctx) override {
    const auto& scene = ctx.in<common::Scene>("scene");
    const auto& task = ctx.in<common::Task>("task");
    const auto& handle = ctx.in<common::PolicyHandle>("policy");
    if (!handle.policy) throw Error("the policy input is empty");
    const EpisodeScene es = episode_scene(scene, task);
    const auto& perceived = ctx.in<common::Perception>("perception");
    Eigen::Vector3d goal = perceived.grasp_point;
    if (ctx.has_input("goal")) {
      const auto& g = ctx.in<common::Goal>("goal");
      if (g.position.size() != 3) {
        throw Error("the goal must have 3 entries (xyz), found " +
                    std::to_string(g.position.size()));
      }
      goal = g.position;
    }
    const Push* push = opt_.push.phase >= 0.0 ? &opt_.push : nullptr;
    const TargetMove* move = opt_.move.phase >= 0.0 ? &opt_.move : nullptr;
    const common::Policy* policy = handle.policy.get();
    if (opt_.choose == Choose::kClearance && ctx.has_input("alternatives")) {
      std::vector<const common::Policy*> candidates{policy};
      for (const auto& a : ctx.in<common::PolicySet>("alternatives").policies) {
        if (!a) throw Error("the alternatives hold an empty policy");
        candidates.push_back(a.get());
      }
      const PolicyChoice c = choose_policy(*model_, perceived, candidates, scene.start, goal,
                                           opt_.duration, opt_.run.execution, opt_.choice);
      policy = candidates[static_cast<std::size_t>(c.index)];
      ++episodes_;
      if (c.index != 0) ++others_;
    }
    const EpisodeResult r = execute_policy(*model_, es, perceived, *policy, scene.start, goal,
                                           opt_.duration, opt_.run.execution, push, move);
    ctx.out<std::string>(
        "picture", opt_.run.render ? write_picture(ctx, *model_, es, {scene.start, goal}, r) : "");
    Eigen::MatrixXd planned(2, 3);
    planned.row(0) = scene.start.transpose();
    planned.row(1) = goal.transpose();
    ctx.out<common::Outcome>("outcome",
                             to_outcome(r, ctx.tick(), opt_.run.label, task.target_class, planned));
  }

  void close(Context& ctx) override {
    if (episodes_ > 0) {
      ctx.log("chose another draw than the first in " + std::to_string(others_.load()) + " of " +
              std::to_string(episodes_.load()) + " episodes");
    }
  }

 private:
  std::unique_ptr<RobotModel> model_;
  O opt_;
  std::atomic<long> episodes_{0}, others_{0};
};

}  // namespace

// The left arm's top-down reach on a grid, by the plugin's own IK: what scene.SampleScenes takes on
// its `reach` port so that every sampled target is one this arm can grasp and lift.
struct ReachMapOptions {
  std::array<double, 3> min{0.30, -0.30, -0.16};
  std::array<double, 3> max{1.00, 0.90, 0.12};
  double step = 0.02;
  double lift = 0.10;
};

class ReachMapNode : public Node {
 public:
  using O = ReachMapOptions;
  static Contract contract() {
    return Contract("baxter.ReachMap",
                    "Where the left arm reaches with the gripper pointing down, on a grid (IK)")
        .output("reach", "ReachMap", Port::kValue, "the grid of reachable grasp points")
        .param("min", &O::min, "grid corner x, y, z (base frame, m)")
        .param("max", &O::max, "opposite grid corner (m)")
        .param("step", &O::step, 0.005, 0.2, "grid spacing (m)")
        .param("lift", &O::lift, 0.0, 0.5, "each point must also be reachable this much higher (m)")
        .fingerprint([](const Params&) { return sha256_file(default_urdf_path()); });
  }
  void process(Context& ctx) override {
    const O opt = ctx.options<O>();
    const auto& lo = opt.min;
    const auto& hi = opt.max;
    common::ReachMap m;
    m.origin = Eigen::Vector3d(lo[0], lo[1], lo[2]);
    m.step = Eigen::Vector3d::Constant(opt.step);
    const Eigen::Vector3d extent = Eigen::Vector3d(hi[0], hi[1], hi[2]) - m.origin;
    if ((extent.array() < 0).any()) throw Error("param 'max' must not be below 'min' on any axis");
    m.nx = static_cast<int>(std::floor(extent.x() / m.step.x() + 1e-9)) + 1;
    m.ny = static_cast<int>(std::floor(extent.y() / m.step.y() + 1e-9)) + 1;
    m.nz = static_cast<int>(std::floor(extent.z() / m.step.z() + 1e-9)) + 1;
    m.lift = opt.lift;
    m.robot = "baxter left arm, top-down IK (reachable_top_down)";
    m.reachable.assign(static_cast<std::size_t>(m.nx) * m.ny * m.nz, 0);
    // Planes of constant z in parallel; reachable_top_down is thread-safe.
    std::atomic<int> next{0}, done{0};
    auto work = [&] {
      for (int iz; (iz = next++) < m.nz;) {
        for (int iy = 0; iy < m.ny; ++iy)
          for (int ix = 0; ix < m.nx; ++ix)
            m.reachable[m.index(ix, iy, iz)] =
                reachable_top_down(m.point(ix, iy, iz), m.lift) ? 1 : 0;
        ++done;
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < ctx.threads(); ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    ctx.log(std::to_string(m.reachable.size()) + " grid points, " +
            std::to_string(static_cast<int>(100 * m.reachable_fraction())) + " % reachable");
    ctx.out<common::ReachMap>("reach", std::move(m));
  }
};

void register_video_nodes(Registrar& r);  // video_node.cpp

}  // namespace cmpflow::baxter

CMPFLOW_PLUGIN("baxter", "0.1.0", registrar) {
  registrar.add_node<cmpflow::baxter::ExecuteEpisode>();
  registrar.add_node<cmpflow::baxter::ExecutePolicy>();
  registrar.add_node<cmpflow::baxter::ReachMapNode>();
  cmpflow::baxter::register_video_nodes(registrar);
}
