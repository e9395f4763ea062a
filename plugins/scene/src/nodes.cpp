// The scene plugin's nodes: sample scenes (a stream source), render them, plan demonstrations,
// aggregate the streams into an HDF5 dataset, and load a dataset. Every random draw is seeded by
// the node's or the tick's seed, so a dataset is reproducible bit for bit.
#include <array>
#include <atomic>
#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/hash.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/image.hpp>
#include <cmpflow/types/perception.hpp>
#include <cmpflow/types/scene.hpp>
#include <cmpflow/types/task.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cmpflow/types/weights.hpp>
#include <cstdio>
#include <map>
#include <opencv2/core/utility.hpp>
#include <mutex>
#include <tuple>

#include "cmpflow/scene/object_set.hpp"
#include "cmpflow/scene/planner.hpp"
#include "cmpflow/scene/random.hpp"
#include "cmpflow/scene/renderer.hpp"
#include "cmpflow/scene/sampler.hpp"
#include "crop_nodes.hpp"
#include "render_params.hpp"

namespace cmpflow::scene {
namespace {

using common::Dataset;
using common::Goal;
using common::Image;
using common::Scene;
using common::Task;
using common::Trajectory;
using common::Weights;

Eigen::Vector3d vector_of(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
std::array<double, 3> array_of(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// SampleScenes' settings. The sampler's own are bound in place (their defaults are the
// library's); the workspace's vectors are lists of numbers here, defaulting to the library's too,
// and go into the sampler's workspace in config().
struct SampleOptions {
  std::string objects = "cubes";
  std::string objects_dir;
  std::int64_t count = 100;
  std::int64_t demos_per_scene = 1;
  std::int64_t first = 0;
  SamplerConfig sampler;
  std::array<double, 4> region{sampler.workspace.region_min.x(), sampler.workspace.region_min.y(),
                               sampler.workspace.region_max.x(), sampler.workspace.region_max.y()};
  std::array<double, 3> start = array_of(sampler.workspace.start);
  std::array<double, 3> camera_eye = array_of(sampler.workspace.camera_eye);
  std::array<double, 3> camera_target = array_of(sampler.workspace.camera_target);

  SamplerConfig config() const {
    SamplerConfig c = sampler;
    c.workspace.region_min = Eigen::Vector2d(region[0], region[1]);
    c.workspace.region_max = Eigen::Vector2d(region[2], region[3]);
    c.workspace.start = vector_of(start);
    c.workspace.camera_eye = vector_of(camera_eye);
    c.workspace.camera_target = vector_of(camera_target);
    return c;
  }
};
// A field of SampleOptions::sampler, or of its workspace.
template <class F>
FieldRef<SampleOptions, F> sampler_field(F SamplerConfig::*m) {
  return field(&SampleOptions::sampler, m);
}
template <class F>
FieldRef<SampleOptions, F> workspace_field(F Workspace::*m) {
  return {[m](SampleOptions& o) -> F& { return o.sampler.workspace.*m; }};
}

// PlanDemonstration's settings: the planner's (bound in place) and the node's retries.
struct PlanOptions {
  PlannerConfig planner;
  int retries = 3;
};
template <class F>
FieldRef<PlanOptions, F> planner_field(F PlannerConfig::*m) {
  return field(&PlanOptions::planner, m);
}

struct BuildOptions {
  std::int64_t train = 1000;
  std::int64_t val = 200;
  std::int64_t test = 1000;
  std::string name;
};

struct LoadOptions {
  std::string path;
};

// ---------------------------------------------------------------------------------------------
class SampleScenes : public Node {
 public:
  static Contract contract() {
    return Contract("scene.SampleScenes",
                    "Random table scenes (objects of distinct classes at non-overlapping, "
                    "reachable poses) and the target of each demonstration")
        .optional_input("reach", "ReachMap", Port::kValue,
                        "the executing arm's reach (baxter.ReachMap); default: a kinematic check")
        .output("scene", "Scene", Port::kStream, "the scene: table, objects, camera, start")
        .output("task", "Task", Port::kStream, "the target's class (approach object k)")
        .param("objects", &SampleOptions::objects,
               "object set: a name in the objects directory or a .yaml path")
        .param("objects_dir", &SampleOptions::objects_dir,
               "where object sets are looked up (empty: the plugin's own)")
        .param("count", &SampleOptions::count, 1, 10000000, "ticks: demonstrations to emit")
        .param("demos_per_scene", &SampleOptions::demos_per_scene, 1, 1000,
               "consecutive ticks that share a scene and target (demos then differ by the "
               "planner's seed)")
        .param("first", &SampleOptions::first, 0, 1000000000000,
               "index of the first scene drawn: scene k is drawn from (node seed, first + k), "
               "so ranges that do not overlap give disjoint scene sets (e.g. validation "
               "scenes for choosing deployment settings, apart from the test scenes)")
        .param("min_objects", sampler_field(&SamplerConfig::min_objects), 1, 50,
               "fewest objects in a scene")
        .param("max_objects", sampler_field(&SamplerConfig::max_objects), 1, 50,
               "most objects in a scene (at most the set's classes)")
        .param("gap", sampler_field(&SamplerConfig::gap), 0.0, 0.5,
               "least free distance between two objects (m)")
        .param("margin", sampler_field(&SamplerConfig::margin), 0.0, 0.5,
               "obstacle inflation of the planner: the target must be approachable with it (m)")
        .param("reach_paths", sampler_field(&SamplerConfig::reach_paths),
               "the target must also be approachable through the arm's reach (for "
               "scene.PlanDemonstration's `reach`, which keeps whole paths in it)")
        .param("region", &SampleOptions::region,
               "placement box of object centres: x_min, y_min, x_max, y_max (base frame, m)")
        .param("start", &SampleOptions::start, "gripper start of the demonstrations (m)")
        .param("image_size", workspace_field(&Workspace::image_size), 16, 2048,
               "square image size (px)")
        .param("camera_eye", &SampleOptions::camera_eye, "camera position (base frame, m)")
        .param("camera_target", &SampleOptions::camera_target, "point the camera looks at (m)")
        .param("camera_fov", workspace_field(&Workspace::camera_fov_deg), 5.0, 150.0,
               "horizontal field of view (degrees)")
        .fingerprint([](const Params& p) {  // the object set is data: its edits re-sample
          const auto o = p.options<SampleOptions>();
          return sha256_file(object_set_file(o.objects, o.objects_dir));
        })
        .reentrant();
  }

  void open(Context& ctx) override {
    const auto o = ctx.options<SampleOptions>();
    set_ = load_object_set(o.objects, o.objects_dir);
    cfg_ = o.config();
    if (cfg_.max_objects > static_cast<int>(set_.classes.size())) {
      throw Error("max_objects = " + std::to_string(cfg_.max_objects) + " but object set '" +
                  set_.name + "' has " + std::to_string(set_.classes.size()) +
                  " classes; objects in a scene have distinct classes");
    }
    (void)cfg_.workspace.camera();  // a degenerate camera fails here, not on tick 0
    if (ctx.has_input("reach")) cfg_.reach_map = &ctx.in<common::ReachMap>("reach");
    per_scene_ = o.demos_per_scene;
    first_ = o.first;
    seed_ = ctx.seed();
    ctx.set_ticks(o.count);
  }

  void process(Context& ctx) override {
    const std::int64_t scene_index = first_ + ctx.tick() / per_scene_;
    SampledScene s = sample_scene(set_, cfg_, derive_seed(seed_, scene_index));
    if (ctx.tick() % per_scene_ == 0) rejected_ += s.stats.scenes_rejected();
    ctx.out<Scene>("scene", std::move(s.scene));
    ctx.out<Task>("task", std::move(s.task));
  }

  void close(Context& ctx) override {
    ctx.log(std::to_string(rejected_.load()) + " candidate scenes rejected (crowded or blocked)");
  }

 private:
  ObjectSet set_;
  SamplerConfig cfg_;
  std::int64_t per_scene_ = 1;
  std::int64_t first_ = 0;
  std::uint64_t seed_ = 0;
  std::atomic<std::int64_t> rejected_{0};
};

// ---------------------------------------------------------------------------------------------
class Render : public Node {
 public:
  static Contract contract() {
    Contract c("scene.Render",
               "The camera's RGB image of a scene (OpenCV, shaded solids, mild jitter), "
               "with the target's mask and box");
    c.input("scene", "Scene", Port::kStream, "the scene to draw")
        .optional_input("task", "Task", Port::kStream, "its target (for the mask and box)")
        .output("image", "Image", Port::kStream, "RGB image with camera and target ground truth")
        .reentrant();
    return render_params(c, [](auto m) { return field(m); });
  }

  void open(Context& ctx) override { cfg_ = ctx.options<RenderConfig>(); }

  void process(Context& ctx) override {
    const Scene& scene = ctx.in<Scene>("scene");
    const int target = ctx.has_input("task") ? ctx.in<Task>("task").target_class : -1;
    ctx.out<Image>("image", render_scene(scene, target, cfg_, ctx.seed()).image);
  }

 private:
  RenderConfig cfg_;
};

// ---------------------------------------------------------------------------------------------
class PlanDemonstration : public Node {
 public:
  static Contract contract() {
    return Contract(
               "scene.PlanDemonstration",
               "A demonstration: OMPL path from the start to the target's grasp point around "
               "the other objects, smoothed, resampled by arc length, with cosine-shaped noise")
        .input("scene", "Scene", Port::kStream, "the scene")
        .input("task", "Task", Port::kStream, "the target to approach")
        .optional_input("reach", "ReachMap", Port::kValue,
                        "the executing arm's reach (baxter.ReachMap); default: a kinematic check")
        .output("trajectory", "Trajectory", Port::kStream, "T x 3 gripper positions (base frame)")
        .output("goal", "Goal", Port::kStream, "the target's grasp point (ground truth)")
        .param("planner", planner_field(&PlannerConfig::planner), {"rrtconnect", "prm"},
               "OMPL planner")
        .param("margin", planner_field(&PlannerConfig::margin), 0.0, 0.5,
               "inflation of the other objects' footprints (m)")
        .param("approach_height", planner_field(&PlannerConfig::approach_height), 0.0, 0.5,
               "final straight descent onto the target (m)")
        .param("samples", planner_field(&PlannerConfig::samples), 2, 100000,
               "T, phase samples by arc length")
        .param("noise", planner_field(&PlannerConfig::noise), 0.0, 1.0,
               "sd of the cosine-shaped noise at mid-phase (m)")
        .param("max_iterations", planner_field(&PlannerConfig::max_iterations), 10, 10000000,
               "planner iterations (PRM: milestones)")
        .param("range", planner_field(&PlannerConfig::range), 0.0, 10.0,
               "RRT-Connect step (m); 0: OMPL's default")
        .param("simplify_rounds", planner_field(&PlannerConfig::simplify_rounds), 0, 100,
               "shortcut + reduce-vertices rounds")
        .param("bspline", planner_field(&PlannerConfig::bspline),
               "round the corners after shortcutting")
        .param("retries", &PlanOptions::retries, 0, 100,
               "new seeds tried when the planner finds no path")
        .param("reach", planner_field(&PlannerConfig::reach),
               "keep the whole path within the arm's top-down reach (the `reach` input, "
               "else a kinematic check), not only its target")
        .reentrant();
  }

  void open(Context& ctx) override {
    opt_ = ctx.options<PlanOptions>();
    if (ctx.has_input("reach")) opt_.planner.reach_map = &ctx.in<common::ReachMap>("reach");
  }

  void process(Context& ctx) override {
    const Scene& scene = ctx.in<Scene>("scene");
    const Task& task = ctx.in<Task>("task");
    for (int attempt = 0;; ++attempt) {
      try {
        const Demonstration d = plan_demonstration(scene, task.target_class, opt_.planner,
                                                   derive_seed(ctx.seed(), attempt));
        Trajectory t;
        t.phase = d.phase;
        t.positions = d.positions;
        ctx.out<Trajectory>("trajectory", std::move(t));
        Goal g;
        g.position = d.goal;
        g.source = common::GoalSource::kGroundTruth;
        ctx.out<Goal>("goal", std::move(g));
        return;
      } catch (const NoPathFound&) {
        if (attempt >= opt_.retries) throw;
      }
    }
  }

 private:
  PlanOptions opt_;
};

// ---------------------------------------------------------------------------------------------
class BuildDataset : public Node {
 public:
  static Contract contract() {
    return Contract("scene.BuildDataset",
                    "Aggregates scenes, images, demonstrations and their weights into one HDF5 "
                    "file with train / val / test splits (in tick order)")
        .input("scene", "Scene", Port::kStream, "scene descriptions")
        .input("task", "Task", Port::kStream, "targets")
        .input("image", "Image", Port::kStream, "rendered images (with target mask and box)")
        .input("trajectory", "Trajectory", Port::kStream, "demonstrations (T x 3)")
        .optional_input("goal", "Goal", Port::kStream, "grasp points (default: from the scene)")
        .optional_input("weights_position", "Weights", Port::kStream, "position-space weights")
        .optional_input("weights_force", "Weights", Port::kStream, "force-space weights")
        .output("dataset", "Dataset", Port::kValue, "handle to the HDF5 file")
        .param("train", &BuildOptions::train, 0, 10000000, "first ticks: the training split")
        .param("val", &BuildOptions::val, 0, 10000000, "next ticks: the validation split")
        .param("test", &BuildOptions::test, 0, 10000000, "last ticks: the test split")
        .param("name", &BuildOptions::name, "file name without .h5 (empty: <object set>-<train>)")
        .version(1);
  }

  void open(Context& ctx) override {
    const auto o = ctx.options<BuildOptions>();
    sizes_ = {{"train", o.train}, {"val", o.val}, {"test", o.test}};
    name_ = o.name;
    seed_ = ctx.seed();
  }

  void process(Context& ctx) override {
    Record r;
    r.scene = ctx.input("scene");
    r.task = ctx.input("task");
    r.image = ctx.input("image");
    r.trajectory = ctx.input("trajectory");
    if (ctx.has_input("goal")) r.goal = ctx.input("goal");
    if (ctx.has_input("weights_position")) r.wp = ctx.input("weights_position");
    if (ctx.has_input("weights_force")) r.wf = ctx.input("weights_force");
    std::lock_guard lock(mutex_);
    records_[ctx.tick()] = std::move(r);
    ctx.progress(static_cast<double>(records_.size()), static_cast<double>(total()), "collecting");
  }

  void close(Context& ctx) override {
    const std::int64_t n = static_cast<std::int64_t>(records_.size());
    if (n != total()) {
      throw Error("got " + std::to_string(n) + " demonstrations, but train + val + test = " +
                  std::to_string(total()) + "; make the source's count equal their sum");
    }
    if (n == 0) throw Error("no demonstrations: train + val + test is 0");
    common::DatasetContents c = header();
    std::int64_t rejected = 0;
    auto it = records_.begin();
    for (const auto& [name, count] : sizes_) {
      common::DatasetSplit s;
      s.name = name;
      for (std::int64_t i = 0; i < count; ++i, ++it) {
        ctx.throw_if_stopped();
        append(s, it->first, it->second);
        rejected += it->second.scene.get<Scene>().rejected;
      }
      // An empty split has the phase samples of the others all the same.
      if (s.size() == 0) s.phase = records_.begin()->second.trajectory.get<Trajectory>().phase;
      c.splits.push_back(std::move(s));
    }
    c.attributes["seed"] = std::to_string(seed_);
    c.attributes["scenes_rejected"] = std::to_string(rejected);
    c.attributes["generator"] = "cmpflow scene.BuildDataset v1";
    const std::string stem =
        name_.empty() ? c.object_set + "-" + std::to_string(sizes_[0].second) : name_;
    const auto path = ctx.artifacts_dir() / (stem + ".h5");
    const Dataset d = common::write_dataset(path, c);
    ctx.log("wrote " + path.string() + ": " + d.summary() + "; " + std::to_string(rejected) +
            " candidate scenes rejected");
    records_.clear();
    ctx.out<Dataset>("dataset", d);
  }

 private:
  struct Record {
    Value scene, task, image, trajectory, goal, wp, wf;
  };

  // What the file says of all its splits, from the first scene: classes, object set, camera,
  // table and start.
  common::DatasetContents header() const {
    common::DatasetContents c;
    const Scene& first = records_.begin()->second.scene.get<Scene>();
    std::tie(c.class_names, c.class_labels) = classes_of(first.num_classes);
    c.object_set = first.object_set;
    c.camera = first.camera;
    c.table = first.table;
    c.start = first.start;
    return c;
  }

  // Appends tick `tick`'s record to a split; its first record also sets the split's phase and
  // weight tables.
  static void append(common::DatasetSplit& s, std::int64_t tick, const Record& r) {
    const Scene& scene = r.scene.get<Scene>();
    const Task& task = r.task.get<Task>();
    const Image& image = r.image.get<Image>();
    const Trajectory& t = r.trajectory.get<Trajectory>();
    const common::SceneObject* target = scene.find_class(task.target_class);
    if (target == nullptr) throw Error("tick " + std::to_string(tick) + ": target not in scene");
    if (!image.has_target()) {
      throw Error("tick " + std::to_string(tick) +
                  ": the image has no target mask; wire scene.Render's task input");
    }
    if (t.positions.cols() != 3) {
      throw Error("tick " + std::to_string(tick) + ": trajectory has " +
                  std::to_string(t.positions.cols()) + " dims, expected 3 (xyz)");
    }
    const Eigen::Vector3d goal = r.goal.empty()
                                     ? common::grasp_point(*target)
                                     : Eigen::Vector3d(r.goal.get<Goal>().position.head<3>());
    const Eigen::VectorXd wp = r.wp.empty() ? Eigen::VectorXd() : r.wp.get<Weights>().w;
    const Eigen::VectorXd wf = r.wf.empty() ? Eigen::VectorXd() : r.wf.get<Weights>().w;
    if (s.size() == 0) {
      s.phase = t.phase;
      if (!r.wp.empty()) s.weights_position = table_of(r.wp.get<Weights>());
      if (!r.wf.empty()) s.weights_force = table_of(r.wf.get<Weights>());
    }
    s.append(image.rgb, image.target_mask, task.target_class, t.positions, wp, wf, goal,
             image.target_box, scene);
  }

  std::int64_t total() const {
    std::int64_t t = 0;
    for (const auto& s : sizes_) t += s.second;
    return t;
  }

  // Class names and labels per class index, from the objects of all the scenes (a class that
  // never occurs is named class_<k>), so no object-set file is needed here.
  std::pair<std::vector<std::string>, std::vector<std::string>> classes_of(int num_classes) const {
    std::vector<std::string> names(num_classes), labels(num_classes);
    for (int i = 0; i < num_classes; ++i) names[i] = "class_" + std::to_string(i);
    for (const auto& [tick, r] : records_) {
      const Scene& s = r.scene.get<Scene>();
      if (s.num_classes != num_classes) {
        throw Error("tick " + std::to_string(tick) + ": scene of " + std::to_string(s.num_classes) +
                    " classes, earlier ones have " + std::to_string(num_classes));
      }
      for (const auto& o : s.objects) {
        names[o.class_index] = o.class_name;
        labels[o.class_index] = o.label;
      }
    }
    return {names, labels};
  }

  static common::WeightsTable table_of(const Weights& w) {
    common::WeightsTable t;
    t.space = common::to_string(w.space);
    t.attributes = {
        {"kernels", w.basis.kernels}, {"width", w.basis.width},
        {"dims", w.basis.dims},       {"stiffness", w.stiffness},
        {"damping", w.damping},       {"min_jerk_reference", w.min_jerk_reference ? 1.0 : 0.0}};
    return t;
  }

  std::vector<std::pair<std::string, std::int64_t>> sizes_;
  std::string name_;
  std::uint64_t seed_ = 0;
  std::mutex mutex_;
  std::map<std::int64_t, Record> records_;
};

// ---------------------------------------------------------------------------------------------
// The scene's truth as a flawless perception would report it. It reads the world, so it is not a
// deployed robot's perception: graphs use it for probes, as the upper bound a learned perception
// is measured against, and until a learned one replaces it (docs/scene.md, "Perception").
// `yaw_error` adds a deliberate error to the target's yaw: the probe of how much yaw error the
// grasp tolerates (graphs/probes/yaw-tolerance.yaml).
struct GroundTruthPerceptionOptions {
  double yaw_error = 0.0;  // degrees
};

class GroundTruthPerception : public Node {
 public:
  using O = GroundTruthPerceptionOptions;
  static Contract contract() {
    return Contract("scene.GroundTruthPerception",
                    "A perfect perception of the scene for the task: the target's true pose, shape "
                    "and grasp point, and every other object as a neighbour (reads the world)")
        .input("scene", "Scene", Port::kStream, "the scene (the world's truth)")
        .input("task", "Task", Port::kStream, "which object is the target")
        .output("perception", "Perception", Port::kStream,
                "the target and its neighbours, confidence 1")
        .param("yaw_error", &O::yaw_error, -180.0, 180.0,
               "degrees added to the target's yaw (a deliberate error, for probes; 0: none)")
        .reentrant();
  }
  void open(Context& ctx) override { opt_ = ctx.options<O>(); }
  void process(Context& ctx) override {
    const Scene& scene = ctx.in<Scene>("scene");
    const Task& task = ctx.in<Task>("task");
    common::Perception p = common::perceive_ground_truth(scene, task.target_class);
    if (opt_.yaw_error != 0.0) {
      p.target.yaw += opt_.yaw_error * M_PI / 180.0;
      char buf[64];
      std::snprintf(buf, sizeof buf, ", target yaw off by %g degrees", opt_.yaw_error);
      p.source += buf;
    }
    ctx.out<common::Perception>("perception", std::move(p));
  }

 private:
  O opt_;
};

// ---------------------------------------------------------------------------------------------
class LoadDataset : public Node {
 public:
  static Contract contract() {
    return Contract("scene.LoadDataset",
                    "A dataset from an HDF5 file written by scene.BuildDataset")
        .output("dataset", "Dataset", Port::kValue, "handle to the file (checked: format, version)")
        .param("path", &LoadOptions::path, "the .h5 file")
        .required()
        .uncacheable();
  }
  void process(Context& ctx) override {
    const common::Dataset d = common::open_dataset(ctx.options<LoadOptions>().path);
    ctx.log(d.summary());
    ctx.out<Dataset>("dataset", d);
  }
};

}  // namespace
}  // namespace cmpflow::scene

CMPFLOW_PLUGIN("scene", "0.1.0", registrar) {
  // A render computes on its tick's one thread: the executor's workers are the parallelism, and
  // OpenCV's own pool (process-wide) would run beside them outside --threads (docs/framework.md,
  // "The core budget"). The pixels do not depend on it.
  cv::setNumThreads(1);
  registrar.add_node<cmpflow::scene::SampleScenes>();
  registrar.add_node<cmpflow::scene::Render>();
  registrar.add_node<cmpflow::scene::PlanDemonstration>();
  registrar.add_node<cmpflow::scene::BuildDataset>();
  registrar.add_node<cmpflow::scene::LoadDataset>();
  registrar.add_node<cmpflow::scene::GroundTruthPerception>();
  cmpflow::scene::register_crop_nodes(registrar);
}
