// The baxter plugin's nodes. baxter.ExecuteEpisode runs a planned or generated approach on the
// simulated Baxter and judges it (docs/baxter.md); the work is cmpflow_baxter_lib's execute_path,
// this file only converts the common types and declares the contract.
#include <atomic>
#include <cmath>
#include <cmpflow/common/goal.hpp>
#include <cmpflow/common/outcome.hpp>
#include <cmpflow/common/policy.hpp>
#include <cmpflow/common/reach_map.hpp>
#include <cmpflow/common/scene.hpp>
#include <cmpflow/common/task.hpp>
#include <cmpflow/common/trajectory.hpp>
#include <cmpflow/hash.hpp>
#include <cmpflow/plugin.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <optional>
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

common::Verdict to_common(Verdict v) {
  switch (v) {
    case Verdict::kSuccess:
      return common::Verdict::kSuccess;
    case Verdict::kUnfeasible:
      return common::Verdict::kUnfeasible;
    case Verdict::kWrong:
      return common::Verdict::kWrong;
  }
  return common::Verdict::kWrong;
}

template <class Rows>
Eigen::MatrixXd stack(const std::vector<Rows>& rows, int cols) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), cols);
  for (std::size_t i = 0; i < rows.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = rows[i];
  return m;
}

// The episode scene of a common::Scene and the task's target; throws when the class is absent.
EpisodeScene episode_scene(const common::Scene& scene, const common::Task& task,
                           const std::string& node) {
  const common::SceneObject* target = scene.find_class(task.target_class);
  if (!target) {
    throw Error(node + ": the scene has no object of the task's class " +
                std::to_string(task.target_class) + " ('" + task.target_name + "')");
  }
  EpisodeScene es;
  es.table_centre = Eigen::Vector3d(scene.table.centre.x(), scene.table.centre.y(), scene.table.z);
  es.table_size = scene.table.size;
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
  o.verdict = to_common(r.verdict);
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

// The file of the `urdf` param (empty: the plugin's own).
std::string urdf_path(const Params& p) {
  return p.get_string("urdf").empty() ? default_urdf_path() : p.get_string("urdf");
}

// That robot, checked to have the executing arm, so that a model without it fails in open(), not
// on tick 0.
std::unique_ptr<RobotModel> load_model(const Params& p) {
  auto model = std::make_unique<RobotModel>(RobotModel::from_file(urdf_path(p)));
  ArmChain::from_model(*model);
  return model;
}

// The robot description is data: its edits must re-run what was simulated with it.
std::string urdf_fingerprint(const Params& p) { return sha256_file(urdf_path(p)); }

// Draws the episode as <artifacts>/episode_<tick>.png and returns its path.
std::string write_picture(Context& ctx, const RobotModel& model, const EpisodeScene& es,
                          const std::vector<Eigen::Vector3d>& planned, const EpisodeResult& r) {
  const auto file = ctx.artifacts_dir() / ("episode_" + std::to_string(ctx.tick()) + ".png");
  const auto tmp = file.string() + ".tmp.png";
  cv::imwrite(tmp, render_episode(ArmChain::from_model(model), es, planned, r));
  std::filesystem::rename(tmp, file);  // atomic: no half-written picture
  return file.string();
}

// What both execute nodes have: the picture port, and the params of the robot, the label, the
// grasp and its judgement, the simulation and the rendering.
Contract& execution_contract(Contract& c) {
  return c
      .output("picture", "String", Port::kStream,
              "path of the episode's picture (with render: true; else empty)")
      .param_string("urdf", "", "robot description (empty: the plugin's own baxter.urdf)")
      .param_string("label", "", "the model or variant being evaluated (for tables)")
      .param_float("goal_tolerance", 0.02, 0.0, 1.0,
                   "largest distance from the approach's end to the grasp point (m)")
      .param_float("lift", 0.10, 0.0, 0.5, "how high the target is lifted (m)")
      .param_bool("align_yaw", false,
                  "turn the wrist during the approach so that the fingers close across the "
                  "target's narrower side (its yaw from the scene); false: the IK's free yaw")
      .param_float("yaw_clearance", 0.0, 0.0, 0.2,
                   "with align_yaw: the fingers' clearance from the other objects (m, from the "
                   "scene) that counts as enough when choosing among the yaws that close across "
                   "the target (a round or square one has several); 0: the smallest turn")
      .param_int("solver_iterations", 25, 1, 1000, "Bullet solver iterations per step")
      .param_bool("render", false,
                  "also draw each episode as <artifacts>/episode_<tick>.png (top and side view)")
      .fingerprint(urdf_fingerprint)
      .reentrant()
      .version(1);
}

// Reads execution_contract's params.
void read_execution_params(const Params& p, ExecutionOptions& options, std::string& label,
                           bool& render) {
  label = p.get_string("label");
  options.goal_tolerance = p.get_float("goal_tolerance");
  options.lift = p.get_float("lift");
  options.align_yaw = p.get_bool("align_yaw");
  options.yaw_clearance = p.get_float("yaw_clearance");
  options.world.solver_iterations = static_cast<int>(p.get_int("solver_iterations"));
  render = p.get_bool("render");
}

class ExecuteEpisode : public Node {
 public:
  static Contract contract() {
    Contract c("baxter.ExecuteEpisode",
               "Execute an approach trajectory on the simulated Baxter (IK per waypoint, joint "
               "motors, grasp, lift, return) and judge it: success, unfeasible, wrong");
    c.input("scene", "Scene", Port::kStream, "the table and objects (base frame)")
        .input("task", "Task", Port::kStream, "which object is the target")
        .input("trajectory", "Trajectory", Port::kStream,
               "the gripper's approach path, xyz of the tool frame in the base frame")
        .output("outcome", "Outcome", Port::kStream, "verdict, reason, planned and executed paths")
        .param_float("approach_duration", 4.0, 0.1, 120.0, "seconds for the whole approach")
        .param_float("velocity_margin", 1.0, 0.01, 10.0,
                     "fraction of the URDF joint velocities the joint path may use")
        .param_float("dt", 1.0 / 240.0, 1e-4, 0.1, "simulation step (s)");
    return execution_contract(c);
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    model_ = load_model(p);
    read_execution_params(p, options_, label_, render_);
    options_.approach_duration = p.get_float("approach_duration");
    options_.velocity_margin = p.get_float("velocity_margin");
    options_.world.dt = p.get_float("dt");
  }

  void process(Context& ctx) override {
    const auto& scene = ctx.in<common::Scene>("scene");
    const auto& task = ctx.in<common::Task>("task");
    const auto& trajectory = ctx.in<common::Trajectory>("trajectory");
    if (trajectory.dims() != 3 || trajectory.samples() < 1) {
      throw Error("baxter.ExecuteEpisode: the trajectory must be T x 3 (xyz), found " +
                  std::to_string(trajectory.samples()) + " x " + std::to_string(trajectory.dims()));
    }
    const EpisodeScene es = episode_scene(scene, task, "baxter.ExecuteEpisode");
    std::vector<Eigen::Vector3d> path;
    for (Eigen::Index t = 0; t < trajectory.samples(); ++t) {
      path.emplace_back(trajectory.positions.row(t).transpose());
    }
    const EpisodeResult r = execute_path(*model_, es, path, options_);
    ctx.out<std::string>("picture", render_ ? write_picture(ctx, *model_, es, path, r) : "");
    ctx.out<common::Outcome>(
        "outcome", to_outcome(r, ctx.tick(), label_, task.target_class, trajectory.positions));
  }

 private:
  std::unique_ptr<RobotModel> model_;
  std::string label_;
  ExecutionOptions options_;
  bool render_ = false;
};

class ExecutePolicy : public Node {
 public:
  static Contract contract() {
    Contract c("baxter.ExecutePolicy",
               "Run a movement primitive in closed loop on the simulated Baxter (the force-space "
               "MCS: measured state fed back after a perturbation), then grasp, lift, return, and "
               "judge it");
    c.input("scene", "Scene", Port::kStream, "the table and objects; its start is x0")
        .input("task", "Task", Port::kStream, "which object is the target")
        .input("policy", "Policy", Port::kStream, "the primitive (primitives.MakePolicy)")
        .optional_input("goal", "Goal", Port::kStream,
                        "the goal (default: the target's ground-truth grasp point)")
        .output("outcome", "Outcome", Port::kStream, "verdict, reason, executed paths")
        .param_float("duration", 4.0, 0.1, 120.0, "the primitive's duration (s)")
        .param_float("feedback_threshold", 0.01, 0.0, 1.0,
                     "the measured state is fed back beyond this distance from the command (m)")
        .param_float("pregrasp_height", 0.0, 0.0, 0.5,
                     "run the primitive to the goal raised by this much, then descend straight "
                     "onto it (m; 0: the primitive goes to the goal itself)")
        .param_float("descent_speed", 0.1, 0.005, 1.0, "speed of that descent (m/s)")
        .param_int("descent_retries", 0, 0, 10,
                   "guarded descent: times a finger landing on the target above the goal stops "
                   "the descent, which rises, shifts towards that finger and comes down again "
                   "(0: it runs through)")
        .param_float("descent_shift", 0.005, 0.0, 0.05, "each retry's shift (m)")
        .param_float("descent_retreat", 0.02, 0.0, 0.2, "how far each retry rises first (m)")
        .param_float("push_phase", -1.0, -1.0, 1.0, "phase of a push on the arm (-1: none)")
        .param_float("push_duration", 0.3, 0.0, 10.0, "how long the push lasts (s)")
        .param_floats("push_force", {0.0, -100.0, 0.0}, "push force, base frame (N)")
        .param_string("push_link", "left_lower_forearm", "the pushed link")
        .param_float("move_phase", -1.0, -1.0, 1.0,
                     "phase at which the target moves (-1: never); the policy gets the new goal")
        .param_floats("move_offset", {0.0, 0.06, 0.0}, "how far the target moves (m)")
        .uncacheable();
    return execution_contract(c);
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    model_ = load_model(p);
    read_execution_params(p, options_, label_, render_);
    duration_ = p.get_float("duration");
    options_.feedback_threshold = p.get_float("feedback_threshold");
    options_.pregrasp_height = p.get_float("pregrasp_height");
    options_.descent_speed = p.get_float("descent_speed");
    options_.descent_retries = static_cast<int>(p.get_int("descent_retries"));
    options_.descent_shift = p.get_float("descent_shift");
    options_.descent_retreat = p.get_float("descent_retreat");
    auto vec3 = [&](const std::string& name) {
      const auto& v = p.get_floats(name);
      if (v.size() != 3) {
        throw Error("param '" + name + "' needs 3 numbers (x, y, z), found " +
                    std::to_string(v.size()));
      }
      return Eigen::Vector3d(v[0], v[1], v[2]);
    };
    if (p.get_float("push_phase") >= 0.0) {
      push_ = Push{p.get_float("push_phase"), p.get_float("push_duration"), vec3("push_force"),
                   p.get_string("push_link")};
      World probe(*model_);
      probe.link_pose(push_->link);  // an unknown link is an error now, not on tick 0
    }
    if (p.get_float("move_phase") >= 0.0) {
      move_ = TargetMove{p.get_float("move_phase"), vec3("move_offset")};
    }
  }

  void process(Context& ctx) override {
    const auto& scene = ctx.in<common::Scene>("scene");
    const auto& task = ctx.in<common::Task>("task");
    const auto& handle = ctx.in<common::PolicyHandle>("policy");
    if (!handle.policy) throw Error("baxter.ExecutePolicy: the policy input is empty");
    const EpisodeScene es = episode_scene(scene, task, "baxter.ExecutePolicy");
    Eigen::Vector3d goal = es.grasp_point;
    if (ctx.has_input("goal")) {
      const auto& g = ctx.in<common::Goal>("goal");
      if (g.position.size() != 3) {
        throw Error("baxter.ExecutePolicy: the goal must have 3 entries (xyz), found " +
                    std::to_string(g.position.size()));
      }
      goal = g.position;
    }
    const EpisodeResult r =
        execute_policy(*model_, es, *handle.policy, scene.start, goal, duration_, options_,
                       push_ ? &*push_ : nullptr, move_ ? &*move_ : nullptr);
    ctx.out<std::string>("picture",
                         render_ ? write_picture(ctx, *model_, es, {scene.start, goal}, r) : "");
    Eigen::MatrixXd planned(2, 3);
    planned.row(0) = scene.start.transpose();
    planned.row(1) = goal.transpose();
    ctx.out<common::Outcome>("outcome",
                             to_outcome(r, ctx.tick(), label_, task.target_class, planned));
  }

 private:
  std::unique_ptr<RobotModel> model_;
  std::string label_;
  double duration_ = 4.0;
  ExecutionOptions options_;
  std::optional<Push> push_;
  std::optional<TargetMove> move_;
  bool render_ = false;
};

}  // namespace

// The left arm's top-down reach on a grid, by the plugin's own IK: what scene.SampleScenes takes on
// its `reach` port so that every sampled target is one this arm can grasp and lift.
class ReachMapNode : public Node {
 public:
  static Contract contract() {
    return Contract("baxter.ReachMap",
                    "Where the left arm reaches with the gripper pointing down, on a grid (IK)")
        .output("reach", "ReachMap", Port::kValue, "the grid of reachable grasp points")
        .param_floats("min", {0.30, -0.30, -0.16}, "grid corner x, y, z (base frame, m)")
        .param_floats("max", {1.00, 0.90, 0.12}, "opposite grid corner (m)")
        .param_float("step", 0.02, 0.005, 0.2, "grid spacing (m)")
        .param_float("lift", 0.10, 0.0, 0.5,
                     "each point must also be reachable this much higher (m)")
        .fingerprint([](const Params&) { return sha256_file(default_urdf_path()); });
  }
  void process(Context& ctx) override {
    const Params& p = ctx.params();
    const auto& lo = p.get_floats("min");
    const auto& hi = p.get_floats("max");
    if (lo.size() != 3 || hi.size() != 3) throw Error("params 'min' and 'max' need 3 numbers each");
    common::ReachMap m;
    m.origin = Eigen::Vector3d(lo[0], lo[1], lo[2]);
    m.step = Eigen::Vector3d::Constant(p.get_float("step"));
    const Eigen::Vector3d extent = Eigen::Vector3d(hi[0], hi[1], hi[2]) - m.origin;
    if ((extent.array() < 0).any()) throw Error("param 'max' must not be below 'min' on any axis");
    m.nx = static_cast<int>(std::floor(extent.x() / m.step.x() + 1e-9)) + 1;
    m.ny = static_cast<int>(std::floor(extent.y() / m.step.y() + 1e-9)) + 1;
    m.nz = static_cast<int>(std::floor(extent.z() / m.step.z() + 1e-9)) + 1;
    m.lift = p.get_float("lift");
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

}  // namespace cmpflow::baxter

CMPFLOW_PLUGIN("baxter", "0.1.0", registrar) {
  registrar.add_node<cmpflow::baxter::ExecuteEpisode>();
  registrar.add_node<cmpflow::baxter::ExecutePolicy>();
  registrar.add_node<cmpflow::baxter::ReachMapNode>();
}
