// The scene plugin's nodes: sample scenes (a stream source), render them, plan demonstrations,
// aggregate the streams into an HDF5 dataset, and load a dataset. Every random draw is seeded by
// the node's or the tick's seed, so a dataset is reproducible bit for bit.
#include <atomic>
#include <cmpflow/common/dataset.hpp>
#include <cmpflow/common/goal.hpp>
#include <cmpflow/common/image.hpp>
#include <cmpflow/common/scene.hpp>
#include <cmpflow/common/task.hpp>
#include <cmpflow/common/trajectory.hpp>
#include <cmpflow/common/weights.hpp>
#include <cmpflow/hash.hpp>
#include <cmpflow/plugin.hpp>
#include <map>
#include <mutex>
#include <tuple>

#include "cmpflow/scene/object_set.hpp"
#include "cmpflow/scene/planner.hpp"
#include "cmpflow/scene/random.hpp"
#include "cmpflow/scene/renderer.hpp"
#include "cmpflow/scene/sampler.hpp"

namespace cmpflow::scene {
namespace {

using common::Dataset;
using common::Goal;
using common::Image;
using common::Scene;
using common::Task;
using common::Trajectory;
using common::Weights;

Eigen::Vector3d vec3(const Params& p, const std::string& name) {
  const auto& v = p.get_floats(name);
  if (v.size() != 3) {
    throw Error("param '" + name + "' needs 3 numbers (x, y, z), found " +
                std::to_string(v.size()));
  }
  return {v[0], v[1], v[2]};
}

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
        .param_string("objects", "cubes",
                      "object set: a name in the objects directory or a .yaml path")
        .param_string("objects_dir", "",
                      "where object sets are looked up (empty: the plugin's own)")
        .param_int("count", 100, 1, 10000000, "ticks: demonstrations to emit")
        .param_int("demos_per_scene", 1, 1, 1000,
                   "consecutive ticks that share a scene and target (demos then differ by the "
                   "planner's seed)")
        .param_int("first", 0, 0, 1000000000000,
                   "index of the first scene drawn: scene k is drawn from (node seed, first + k), "
                   "so ranges that do not overlap give disjoint scene sets (e.g. validation "
                   "scenes for choosing deployment settings, apart from the test scenes)")
        .param_int("min_objects", 3, 1, 50, "fewest objects in a scene")
        .param_int("max_objects", 7, 1, 50, "most objects in a scene (at most the set's classes)")
        .param_float("gap", 0.02, 0.0, 0.5, "least free distance between two objects (m)")
        .param_float(
            "margin", 0.03, 0.0, 0.5,
            "obstacle inflation of the planner: the target must be approachable with it (m)")
        .param_bool("reach_paths", true,
                    "the target must also be approachable through the arm's reach (for "
                    "scene.PlanDemonstration's `reach`, which keeps whole paths in it)")
        .param_floats("region", {0.45, -0.15, 0.85, 0.75},
                      "placement box of object centres: x_min, y_min, x_max, y_max (base frame, m)")
        .param_floats("start", {0.40, 0.30, 0.145}, "gripper start of the demonstrations (m)")
        .param_int("image_size", 128, 16, 2048, "square image size (px)")
        .param_floats("camera_eye", {0.45, 0.30, 0.995}, "camera position (base frame, m)")
        .param_floats("camera_target", {0.65, 0.30, -0.155}, "point the camera looks at (m)")
        .param_float("camera_fov", 47.0, 5.0, 150.0, "horizontal field of view (degrees)")
        .fingerprint([](const Params& p) {  // the object set is data: its edits re-sample
          return sha256_file(object_set_file(p.get_string("objects"), p.get_string("objects_dir")));
        })
        .reentrant();
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    set_ = load_object_set(p.get_string("objects"), p.get_string("objects_dir"));
    cfg_.min_objects = static_cast<int>(p.get_int("min_objects"));
    cfg_.max_objects = static_cast<int>(p.get_int("max_objects"));
    cfg_.gap = p.get_float("gap");
    cfg_.margin = p.get_float("margin");
    cfg_.reach_paths = p.get_bool("reach_paths");
    const auto& r = p.get_floats("region");
    if (r.size() != 4) throw Error("param 'region' needs 4 numbers: x_min, y_min, x_max, y_max");
    cfg_.workspace.region_min = Eigen::Vector2d(r[0], r[1]);
    cfg_.workspace.region_max = Eigen::Vector2d(r[2], r[3]);
    cfg_.workspace.start = vec3(p, "start");
    cfg_.workspace.image_size = static_cast<int>(p.get_int("image_size"));
    cfg_.workspace.camera_eye = vec3(p, "camera_eye");
    cfg_.workspace.camera_target = vec3(p, "camera_target");
    cfg_.workspace.camera_fov_deg = p.get_float("camera_fov");
    if (cfg_.max_objects > static_cast<int>(set_.classes.size())) {
      throw Error("max_objects = " + std::to_string(cfg_.max_objects) + " but object set '" +
                  set_.name + "' has " + std::to_string(set_.classes.size()) +
                  " classes; objects in a scene have distinct classes");
    }
    (void)cfg_.workspace.camera();  // a degenerate camera is an error now, not on tick 0
    if (ctx.has_input("reach")) cfg_.reach_map = &ctx.in<common::ReachMap>("reach");
    per_scene_ = p.get_int("demos_per_scene");
    seed_ = ctx.seed();
    first_ = p.get_int("first");
    ctx.set_ticks(p.get_int("count"));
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
    return Contract("scene.Render",
                    "The camera's RGB image of a scene (OpenCV, shaded solids, mild jitter), "
                    "with the target's mask and box")
        .input("scene", "Scene", Port::kStream, "the scene to draw")
        .optional_input("task", "Task", Port::kStream, "its target (for the mask and box)")
        .output("image", "Image", Port::kStream, "RGB image with camera and target ground truth")
        .param_int("supersample", 3, 1, 4, "render this many times larger, then area-reduce")
        .param_float("light_jitter", 0.10, 0.0, 0.5, "relative brightness / light direction jitter")
        .param_float("colour_jitter", 0.05, 0.0, 0.5, "relative per-object colour jitter")
        .param_float("noise", 2.0, 0.0, 50.0, "sensor noise sd (8-bit levels)")
        .param_bool("shadows", true, "soft cast shadows on the table")
        .reentrant();
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    cfg_.supersample = static_cast<int>(p.get_int("supersample"));
    cfg_.light_jitter = p.get_float("light_jitter");
    cfg_.colour_jitter = p.get_float("colour_jitter");
    cfg_.noise = p.get_float("noise");
    cfg_.shadows = p.get_bool("shadows");
  }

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
        .param_choice("planner", "rrtconnect", {"rrtconnect", "prm"}, "OMPL planner")
        .param_float("margin", 0.03, 0.0, 0.5, "inflation of the other objects' footprints (m)")
        .param_float("approach_height", 0.05, 0.0, 0.5,
                     "final straight descent onto the target (m)")
        .param_int("samples", 100, 2, 100000, "T, phase samples by arc length")
        .param_float("noise", 0.01, 0.0, 1.0, "sd of the cosine-shaped noise at mid-phase (m)")
        .param_int("max_iterations", 20000, 10, 10000000, "planner iterations (PRM: milestones)")
        .param_float("range", 0.0, 0.0, 10.0, "RRT-Connect step (m); 0: OMPL's default")
        .param_int("simplify_rounds", 3, 0, 100, "shortcut + reduce-vertices rounds")
        .param_bool("bspline", true, "round the corners after shortcutting")
        .param_int("retries", 3, 0, 100, "new seeds tried when the planner fails")
        .param_bool("reach", true,
                    "keep the whole path within the arm's top-down reach (the `reach` input, "
                    "else a kinematic check), not only its target")
        .reentrant();
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    cfg_.planner = p.get_string("planner");
    cfg_.margin = p.get_float("margin");
    cfg_.approach_height = p.get_float("approach_height");
    cfg_.samples = static_cast<int>(p.get_int("samples"));
    cfg_.noise = p.get_float("noise");
    cfg_.max_iterations = static_cast<int>(p.get_int("max_iterations"));
    cfg_.range = p.get_float("range");
    cfg_.simplify_rounds = static_cast<int>(p.get_int("simplify_rounds"));
    cfg_.bspline = p.get_bool("bspline");
    cfg_.reach = p.get_bool("reach");
    if (ctx.has_input("reach")) cfg_.reach_map = &ctx.in<common::ReachMap>("reach");
    retries_ = static_cast<int>(p.get_int("retries"));
  }

  void process(Context& ctx) override {
    const Scene& scene = ctx.in<Scene>("scene");
    const Task& task = ctx.in<Task>("task");
    for (int attempt = 0;; ++attempt) {
      try {
        const Demonstration d =
            plan_demonstration(scene, task.target_class, cfg_, derive_seed(ctx.seed(), attempt));
        Trajectory t;
        t.phase = d.phase;
        t.positions = d.positions;
        ctx.out<Trajectory>("trajectory", std::move(t));
        Goal g;
        g.position = d.goal;
        g.source = common::GoalSource::kGroundTruth;
        ctx.out<Goal>("goal", std::move(g));
        return;
      } catch (const Error& e) {
        if (attempt >= retries_ ||
            std::string(e.what()).find("found no path") == std::string::npos) {
          throw;
        }
      }
    }
  }

 private:
  PlannerConfig cfg_;
  int retries_ = 3;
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
        .param_int("train", 1000, 0, 10000000, "first ticks: the training split")
        .param_int("val", 200, 0, 10000000, "next ticks: the validation split")
        .param_int("test", 1000, 0, 10000000, "last ticks: the test split")
        .param_string("name", "", "file name without .h5 (empty: <object set>-<train>)")
        .version(1);
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    sizes_ = {
        {"train", p.get_int("train")}, {"val", p.get_int("val")}, {"test", p.get_int("test")}};
    name_ = p.get_string("name");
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
    common::DatasetContents c;
    auto it = records_.begin();
    const Scene& first = it->second.scene.get<Scene>();
    std::tie(c.class_names, c.class_labels) = classes_of(first.num_classes);
    c.object_set = first.object_set;
    c.camera = first.camera;
    c.table = first.table;
    c.start = first.start;
    std::int64_t rejected = 0;
    for (const auto& [name, count] : sizes_) {
      common::DatasetSplit s;
      s.name = name;
      for (std::int64_t i = 0; i < count; ++i, ++it) {
        ctx.throw_if_stopped();
        const Record& r = it->second;
        const Scene& scene = r.scene.get<Scene>();
        const Task& task = r.task.get<Task>();
        const Image& image = r.image.get<Image>();
        const Trajectory& t = r.trajectory.get<Trajectory>();
        const common::SceneObject* target = scene.find_class(task.target_class);
        if (target == nullptr)
          throw Error("tick " + std::to_string(it->first) + ": target not in scene");
        if (!image.has_target()) {
          throw Error("tick " + std::to_string(it->first) +
                      ": the image has no target mask; wire scene.Render's task input");
        }
        if (t.positions.cols() != 3) {
          throw Error("tick " + std::to_string(it->first) + ": trajectory has " +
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
        rejected += scene.rejected;
      }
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
    t.attributes = {{"kernels", w.basis.kernels},
                    {"width", w.basis.width},
                    {"dims", w.basis.dims},
                    {"stiffness", w.stiffness},
                    {"damping", w.damping},
                    {"min_jerk_reference", w.min_jerk_reference ? 1.0 : 0.0}};
    return t;
  }

  std::vector<std::pair<std::string, std::int64_t>> sizes_;
  std::string name_;
  std::uint64_t seed_ = 0;
  std::mutex mutex_;
  std::map<std::int64_t, Record> records_;
};

// ---------------------------------------------------------------------------------------------
class LoadDataset : public Node {
 public:
  static Contract contract() {
    return Contract("scene.LoadDataset",
                    "A dataset from an HDF5 file written by scene.BuildDataset")
        .output("dataset", "Dataset", Port::kValue, "handle to the file (checked: format, version)")
        .param_required("path", Param::kString, "the .h5 file")
        .uncacheable();
  }
  void process(Context& ctx) override {
    const common::Dataset d = common::open_dataset(ctx.params().get_string("path"));
    ctx.log(d.summary());
    ctx.out<Dataset>("dataset", d);
  }
};

}  // namespace
}  // namespace cmpflow::scene

CMPFLOW_PLUGIN("scene", "0.1.0", registrar) {
  registrar.add_node<cmpflow::scene::SampleScenes>();
  registrar.add_node<cmpflow::scene::Render>();
  registrar.add_node<cmpflow::scene::PlanDemonstration>();
  registrar.add_node<cmpflow::scene::BuildDataset>();
  registrar.add_node<cmpflow::scene::LoadDataset>();
}
