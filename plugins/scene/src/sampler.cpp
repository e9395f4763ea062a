#include "cmpflow/scene/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <numbers>
#include <queue>

#include "cmpflow/scene/footprint.hpp"
#include "cmpflow/scene/random.hpp"

namespace cmpflow::scene {

common::Camera Workspace::camera() const {
  return common::Camera::look_at(camera_eye, camera_target, Eigen::Vector3d::UnitX(),
                                 camera_fov_deg, image_size, image_size);
}

bool target_approachable(const common::Scene& scene, const common::SceneObject& target,
                         double margin,
                         const std::function<bool(const Eigen::Vector3d&)>& reachable) {
  std::vector<Footprint> obstacles;
  for (const auto& o : scene.objects) {
    if (o.id != target.id) obstacles.push_back(Footprint::of(o));
  }
  const double z_low = common::grasp_point(target).z();
  const double z_high = scene.start.z() + 0.05;
  auto free_at = [&](const Eigen::Vector2d& p) {
    for (const auto& f : obstacles) {
      if (distance(f, p) <= margin) return false;
    }
    if (!reachable) return true;
    constexpr int kLevels = 12;
    for (int i = 0; i <= kLevels; ++i) {
      const double z = z_low + (z_high - z_low) * i / kLevels;
      if (reachable(Eigen::Vector3d(p.x(), p.y(), z))) return true;
    }
    return false;
  };
  const Eigen::Vector2d goal = target.position.head<2>();
  const Eigen::Vector2d start = scene.start.head<2>();
  if (!free_at(goal) || !free_at(start)) return false;
  // Flood fill on a 1 cm grid over the table (plus the start, which may lie off the table).
  constexpr double kCell = 0.01;
  const Eigen::Vector2d lo = (scene.table.centre - 0.5 * scene.table.size).cwiseMin(start);
  const Eigen::Vector2d hi = (scene.table.centre + 0.5 * scene.table.size).cwiseMax(start);
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / kCell)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / kCell)) + 1;
  auto cell = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2i(
        std::clamp(static_cast<int>(std::lround((p.x() - lo.x()) / kCell)), 0, nx - 1),
        std::clamp(static_cast<int>(std::lround((p.y() - lo.y()) / kCell)), 0, ny - 1));
  };
  auto centre = [&](int i, int j) {
    return Eigen::Vector2d(lo.x() + i * kCell, lo.y() + j * kCell);
  };
  std::vector<char> seen(static_cast<std::size_t>(nx) * ny, 0);
  const Eigen::Vector2i s = cell(start), g = cell(goal);
  std::queue<Eigen::Vector2i> q;
  q.push(s);
  seen[s.y() * nx + s.x()] = 1;
  while (!q.empty()) {
    const Eigen::Vector2i c = q.front();
    q.pop();
    if ((c - g).cwiseAbs().maxCoeff() <= 1) return true;
    static const int kD[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : kD) {
      const int i = c.x() + d[0], j = c.y() + d[1];
      if (i < 0 || j < 0 || i >= nx || j >= ny || seen[j * nx + i]) continue;
      seen[j * nx + i] = 1;
      if (free_at(centre(i, j))) q.push(Eigen::Vector2i(i, j));
    }
  }
  return false;
}

namespace {

// Object `id` of a scene, of class `class_index` of the set, not yet placed.
common::SceneObject object_of(const ObjectClass& oc, int class_index, int id) {
  common::SceneObject o;
  o.id = id;
  o.class_index = class_index;
  o.class_name = oc.name;
  o.shape = oc.shape;
  o.size = oc.size;
  o.colour = oc.colour;
  o.label = oc.label;
  o.mass = oc.mass;
  return o;
}

// Draws `o`'s pose on the table (boxes get a yaw) until its grasp point is reachable and its
// footprint clears the start by the margin and the scene's objects by the gap, at most
// placement_tries times; false when no draw passes. Counts the rejected draws.
bool place(common::SceneObject& o, const common::Scene& scene, const SamplerConfig& cfg,
           Random& rng, SamplerStats& stats) {
  const Workspace& ws = cfg.workspace;
  for (int t = 0; t < cfg.placement_tries; ++t) {
    o.position = Eigen::Vector3d(rng.uniform(ws.region_min.x(), ws.region_max.x()),
                                 rng.uniform(ws.region_min.y(), ws.region_max.y()),
                                 ws.table.z + 0.5 * o.size.z());
    o.yaw = o.shape == common::Shape::kBox ? rng.uniform(-0.5, 0.5) * std::numbers::pi : 0.0;
    if (!reachable_top_down(common::grasp_point(o), cfg.reach, cfg.reach_map)) {
      ++stats.placements_rejected_reach;
      continue;
    }
    const Footprint f = Footprint::of(o);
    bool ok = distance(f, ws.start.head<2>()) > cfg.margin;
    for (const auto& other : scene.objects) {
      if (!ok) break;
      ok = distance(f, Footprint::of(other)) >= cfg.gap;
    }
    if (ok) return true;
    ++stats.placements_rejected_overlap;
  }
  return false;
}

}  // namespace

SampledScene sample_scene(const ObjectSet& set, const SamplerConfig& cfg, std::uint64_t seed) {
  const int nclasses = static_cast<int>(set.classes.size());
  if (cfg.min_objects < 1 || cfg.min_objects > cfg.max_objects) {
    throw Error("scene sampler: objects range [" + std::to_string(cfg.min_objects) + ", " +
                std::to_string(cfg.max_objects) + "] is empty; expected 1 <= min <= max");
  }
  if (cfg.max_objects > nclasses) {
    throw Error("scene sampler: up to " + std::to_string(cfg.max_objects) +
                " objects asked, but object set '" + set.name + "' has only " +
                std::to_string(nclasses) + " classes (objects in a scene have distinct classes)");
  }
  const Workspace& ws = cfg.workspace;
  if (!(ws.region_min.array() < ws.region_max.array()).all()) {
    throw Error("scene sampler: the placement region is empty (min must be below max)");
  }
  common::Scene base;
  base.table = ws.table;
  base.object_set = set.name;
  base.num_classes = nclasses;
  base.camera = ws.camera();
  base.start = ws.start;
  base.seed = seed;

  std::function<bool(const Eigen::Vector3d&)> reach;  // empty: obstacles only
  if (cfg.reach_paths) {
    reach = [&cfg](const Eigen::Vector3d& p) {
      return reachable_top_down(p, cfg.reach, cfg.reach_map);
    };
  }
  Random rng(seed);
  SamplerStats stats;
  for (int attempt = 0; attempt < cfg.max_scenes; ++attempt) {
    common::Scene scene = base;
    scene.rejected = stats.scenes_rejected();
    const int n = rng.uniform_int(cfg.min_objects, cfg.max_objects);
    std::vector<int> classes(nclasses);
    for (int i = 0; i < nclasses; ++i) classes[i] = i;
    for (int i = nclasses - 1; i > 0; --i) std::swap(classes[i], classes[rng.uniform_int(0, i)]);
    bool crowded = false;
    for (int k = 0; k < n && !crowded; ++k) {
      common::SceneObject o = object_of(set.classes[classes[k]], classes[k], k);
      crowded = !place(o, scene, cfg, rng, stats);
      if (!crowded) scene.objects.push_back(o);
    }
    if (crowded) {
      ++stats.scenes_rejected_crowded;
      continue;
    }
    const common::SceneObject& target = scene.objects[rng.uniform_int(0, n - 1)];
    if (!target_approachable(scene, target, cfg.margin, reach)) {
      ++stats.scenes_rejected_blocked;
      continue;
    }
    SampledScene out;
    out.task.target_class = target.class_index;
    out.task.num_classes = nclasses;
    out.task.target_name = target.class_name;
    out.scene = std::move(scene);
    out.stats = stats;
    return out;
  }
  throw Error("scene sampler: no feasible scene of set '" + set.name + "' in " +
              std::to_string(cfg.max_scenes) + " draws (" +
              std::to_string(stats.scenes_rejected_crowded) + " too crowded, " +
              std::to_string(stats.scenes_rejected_blocked) +
              " blocked); use fewer objects, a smaller gap or margin, or a larger region");
}

}  // namespace cmpflow::scene
