// learning.EvaluatePerception: how well a perception model sees what the grasp needs, against the
// dataset's scenes (the judge may read the world; the actor may not): the target's yaw error
// modulo its symmetry, the grasp point's error, and the neighbours found and imagined.
#include <algorithm>
#include <cmath>
#include <cmpflow/dataset/dataset.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/report/table.hpp>
#include <map>

#include "cmpflow/learning/environment.hpp"
#include "cmpflow/learning/learning.hpp"
#include "node_support.hpp"

namespace cmpflow::learning {
namespace {

using common::Cell;

struct PerceptionEvalOptions {
  std::string split = "test";
  double yaw_tolerance = 25.0;  // degrees: docs/baxter.md, "How much yaw error the grasp tolerates"
  bool by_class = true;
};

// One example's errors.
struct Seen {
  int task = 0;
  bool found = false;
  double yaw_error = -1;  // degrees modulo the symmetry; -1: a round target (no yaw)
  double goal_error = 0;  // m
  int neighbours = 0, neighbours_found = 0, imagined = 0;
};

bool inside(const common::PerceivedObject& box, const Eigen::Vector2d& p, double margin) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector2d d = p - box.position.head<2>();
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  return std::abs(local.x()) <= 0.5 * box.size.x() + margin &&
         std::abs(local.y()) <= 0.5 * box.size.y() + margin;
}

Seen judge(const common::Perception& p, const common::Scene& scene, int task) {
  Seen r;
  r.task = task;
  r.found = p.found;
  const common::SceneObject* target = scene.find_class(task);
  if (!target) return r;
  r.goal_error = (p.grasp_point - common::grasp_point(*target)).norm();
  const int k = common::yaw_symmetry(target->shape, target->size);
  if (k > 0) {
    const double period = 2.0 * M_PI / k;
    r.yaw_error = std::abs(std::remainder(p.target.yaw - target->yaw, period)) * 180.0 / M_PI;
  }
  std::vector<bool> matched(p.neighbours.size(), false);
  for (const common::SceneObject& o : scene.objects) {
    if (&o == target) continue;
    ++r.neighbours;
    bool seen = false;
    for (std::size_t j = 0; j < p.neighbours.size(); ++j) {
      if (inside(p.neighbours[j], o.position.head<2>(), 0.02)) seen = matched[j] = true;
    }
    r.neighbours_found += seen;
  }
  r.imagined = static_cast<int>(std::count(matched.begin(), matched.end(), false));
  return r;
}

// A row of the table: yaw error median, p90 and share beyond the tolerance; goal error; found.
void add_row(common::Table& t, const std::string& label, const std::vector<Seen>& seen,
             double tolerance) {
  std::vector<double> yaw, goal;
  int found = 0, neighbours = 0, neighbours_found = 0, imagined = 0;
  for (const Seen& s : seen) {
    if (s.yaw_error >= 0) yaw.push_back(s.yaw_error);
    goal.push_back(100.0 * s.goal_error);
    found += s.found;
    neighbours += s.neighbours;
    neighbours_found += s.neighbours_found;
    imagined += s.imagined;
  }
  auto quantile = [](std::vector<double> v, double q) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
  };
  const double beyond =
      yaw.empty() ? std::nan("") : 100.0 * std::count_if(yaw.begin(), yaw.end(), [&](double e) {
                                     return e > tolerance;
                                   }) / yaw.size();
  const double n = static_cast<double>(seen.size());
  t.add_row({Cell::text(label), Cell::num(n), Cell::num(100.0 * found / n),
             Cell::num(quantile(yaw, 0.5)), Cell::num(quantile(yaw, 0.9)), Cell::num(beyond),
             Cell::num(quantile(goal, 0.5)),
             Cell::num(neighbours ? 100.0 * neighbours_found / neighbours : std::nan("")),
             Cell::num(imagined / n)});
}

class EvaluatePerception : public Node {
 public:
  using O = PerceptionEvalOptions;
  static Contract contract() {
    return Contract("learning.EvaluatePerception",
                    "How well a perception model sees what the grasp needs, on a split: the "
                    "target's yaw error modulo its symmetry, the grasp point's error, the "
                    "neighbours found and imagined (against the scenes' truth)")
        .input("model", "Model", Port::kValue, "a perception model")
        .input("dataset", "Dataset", Port::kValue, "the demonstrations and their scenes")
        .output("table", "Table", Port::kValue,
                "rows: every example, then one per target class (by_class); columns: n, found %, "
                "yaw error median and p90 (deg), beyond the tolerance %, goal error median (cm), "
                "neighbours found %, imagined neighbours per image")
        .param("split", &O::split, "the split evaluated")
        .param("yaw_tolerance", &O::yaw_tolerance, 0.0, 90.0,
               "yaw error (degrees) counted as beyond what the grasp tolerates")
        .param("by_class", &O::by_class, "add a row per target class (object name)")
        .own_thread()
        .depends_on_threads()
        .version(1);
  }

  void process(Context& ctx) override {
    const O opt = ctx.options<O>();
    const auto& model = ctx.in<common::Model>("model");
    const auto& d = ctx.in<common::Dataset>("dataset");
    const auto predictor = Predictor::load(model, "perception");
    const common::DatasetSplit split = common::read_split(d.path, opt.split);
    if (static_cast<std::int64_t>(split.scenes.size()) != split.size()) {
      throw Error("split '" + opt.split + "' has no scenes to judge the perception against");
    }
    set_compute_threads(ctx.threads());
    std::vector<Seen> seen;
    std::map<int, std::string> names;
    for (std::int64_t i = 0; i < split.size(); ++i) {
      const common::Scene& scene = split.scenes[i];
      const int task = split.tasks[i];
      seen.push_back(judge(predictor->perceive(split.image(i), scene.camera, task), scene, task));
      if (const common::SceneObject* o = scene.find_class(task)) names.emplace(task, o->class_name);
      if (i % 50 == 0)
        ctx.progress(static_cast<double>(i), static_cast<double>(split.size()), "perceiving");
    }
    common::Table t(
        "Grasp perception on the " + opt.split + " split",
        {"target", "n", "found %", "yaw error median", "yaw error p90", "yaw beyond tolerance %",
         "goal error median cm", "neighbours found %", "imagined per image"});
    add_row(t, "all", seen, opt.yaw_tolerance);
    if (opt.by_class) {
      for (const auto& [k, name] : names) {
        std::vector<Seen> of;
        for (const Seen& s : seen)
          if (s.task == k) of.push_back(s);
        add_row(t, name, of, opt.yaw_tolerance);
      }
    }
    char note[200];
    std::snprintf(note, sizeof note,
                  "yaw errors in degrees modulo the shape's symmetry (round targets have none); "
                  "tolerance %g degrees; a neighbour is found when a perceived footprint (+2 cm) "
                  "covers its centre",
                  opt.yaw_tolerance);
    t.set_note(note);
    ctx.out<common::Table>("table", std::move(t));
  }
};

}  // namespace

void register_perception_evaluation(Registrar& r) { r.add_node<EvaluatePerception>(); }

}  // namespace cmpflow::learning
