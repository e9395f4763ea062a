#include "cmpflow/scene/planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <cmpflow/error.hpp>
#include <mutex>
#include <numbers>

#include "cmpflow/scene/footprint.hpp"
#include "cmpflow/scene/reachability.hpp"
#include "cmpflow/scene/random.hpp"

namespace cmpflow::scene {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

std::uint_fast32_t seed32(std::uint64_t seed, std::uint64_t stream) {
  // OMPL seeds must be non-zero 32-bit values.
  const auto s = static_cast<std::uint32_t>(derive_seed(seed, stream) >> 32);
  return s == 0 ? 1u : s;
}

// The obstacles: other objects' footprints inflated by the margin, as vertical prisms.
struct Obstacles {
  std::vector<Footprint> footprints;
  double margin = 0.0;

  double clearance(const Eigen::Vector2d& p) const {
    double d = 1e300;
    for (const auto& f : footprints) d = std::min(d, distance(f, p) - margin);
    return d;
  }
  double clearance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const {
    double d = 1e300;
    for (const auto& f : footprints) d = std::min(d, distance(f, a, b) - margin);
    return d;
  }
};

// The arm's top-down reach, as a test on points (PlannerConfig::reach): nullptr-safe, always true
// when off.
struct Reach {
  bool on = false;
  const ReachModel* model = nullptr;
  const common::ReachMap* map = nullptr;
  bool at(const Eigen::Vector3d& p) const {
    return !on || reachable_top_down(p, *model, map);
  }
  // Every point at most kStep apart along [a, b] (the ends included).
  bool along(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    if (!on) return true;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kStep)));
    for (int i = 0; i <= n; ++i) {
      if (!at(a + (b - a) * (static_cast<double>(i) / n))) return false;
    }
    return true;
  }
  static constexpr double kStep = 0.01;  // m
};

Obstacles obstacles_for(const common::Scene& scene, const common::SceneObject& target,
                        double margin) {
  Obstacles o;
  o.margin = margin;
  for (const auto& obj : scene.objects) {
    if (obj.id != target.id) o.footprints.push_back(Footprint::of(obj));
  }
  return o;
}

Eigen::Vector2d xy(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1]};
}
Eigen::Vector3d xyz(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2]};
}

class PrismValidity : public ob::StateValidityChecker {
 public:
  PrismValidity(const ob::SpaceInformationPtr& si, const Obstacles& obs, const Reach& reach)
      : ob::StateValidityChecker(si), obs_(obs), reach_(reach) {}
  bool isValid(const ob::State* s) const override {
    return si_->satisfiesBounds(s) && obs_.clearance(xy(s)) > 0.0 && reach_.at(xyz(s));
  }
  double clearance(const ob::State* s) const override { return obs_.clearance(xy(s)); }

 private:
  const Obstacles& obs_;
  const Reach& reach_;
};

// Motion checks: a straight segment keeps off the prisms iff its xy shadow keeps off every
// inflated footprint (exact; the bounds are a box, hence convex: the end points decide them); the
// reach, not convex, is checked every centimetre along it.
class PrismMotion : public ob::MotionValidator {
 public:
  PrismMotion(const ob::SpaceInformationPtr& si, const Obstacles& obs, const Reach& reach)
      : ob::MotionValidator(si), obs_(obs), reach_(reach) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = si_->isValid(b) && obs_.clearance(xy(a), xy(b)) > 0.0 &&
                    reach_.along(xyz(a), xyz(b));
    if (ok) {
      ++valid_;
    } else {
      ++invalid_;
    }
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(a, b)) return true;
    // Bisection for the last valid fraction along the segment.
    double lo = 0.0, hi = 1.0;
    const Eigen::Vector3d pa = xyz(a), pb = xyz(b);
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      const Eigen::Vector3d pm = pa + mid * (pb - pa);
      if (obs_.clearance(pa.head<2>(), pm.head<2>()) > 0.0 && reach_.along(pa, pm)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(a, b, lo, last_valid.first);
    last_valid.second = lo;
    return false;
  }

 private:
  const Obstacles& obs_;
  const Reach& reach_;
};

// A uniform sampler with its own seed (OMPL's default samplers draw seeds from a global
// generator, which makes results depend on what else ran before).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint_fast32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed)
      : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

// PRM, solved without its solution-checking thread and wall-clock termination: the roadmap
// grows by a fixed number of milestones per round until start and goal share a component.
class SeededPRM : public og::PRM {
 public:
  SeededPRM(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::PRM(si) {
    rng_.setLocalSeed(seed);
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
    // PRM::setup only sets the distance of the structure it allocates itself.
    nn_->setDistanceFunction(
        [this](const Vertex a, const Vertex b) { return distanceFunction(a, b); });
  }
  std::shared_ptr<og::PathGeometric> solve_rounds(const ob::State* start, const ob::State* goal,
                                                  int milestones, int per_round) {
    if (!isSetup()) setup();
    const Vertex s = addMilestone(si_->cloneState(start));
    const Vertex g = addMilestone(si_->cloneState(goal));
    for (int grown = 0;; grown += per_round) {
      if (sameComponent(s, g)) {
        return std::dynamic_pointer_cast<og::PathGeometric>(constructSolution(s, g));
      }
      if (grown >= milestones) return nullptr;
      const std::size_t target = milestoneCount() + per_round;
      growRoadmap(ob::PlannerTerminationCondition([&] { return milestoneCount() >= target; }));
    }
  }
};

void quiet_ompl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });
}

std::vector<Eigen::Vector3d> to_points(const og::PathGeometric& path) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>();
    out.emplace_back(v->values[0], v->values[1], v->values[2]);
  }
  return out;
}

// Resamples a polyline at T points evenly spaced by arc length.
Eigen::MatrixXd resample(const std::vector<Eigen::Vector3d>& pts, int T, double* length) {
  std::vector<double> cum(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) cum[i] = cum[i - 1] + (pts[i] - pts[i - 1]).norm();
  *length = cum.back();
  Eigen::MatrixXd out(T, 3);
  std::size_t seg = 0;
  for (int k = 0; k < T; ++k) {
    const double s = cum.back() * k / (T - 1);
    while (seg + 2 < pts.size() && cum[seg + 1] < s) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double a = len > 0 ? std::clamp((s - cum[seg]) / len, 0.0, 1.0) : 0.0;
    out.row(k) = ((1 - a) * pts[seg] + a * pts[seg + 1]).transpose();
  }
  out.row(0) = pts.front().transpose();
  out.row(T - 1) = pts.back().transpose();
  return out;
}

// The planning space: the box over the table (and the start) from the lower of the pre-grasp
// point and the start to 5 cm over the higher, with seeded samplers and the prism and reach
// checks (which keep references to `obs` and `reach`).
ob::SpaceInformationPtr planning_space(const common::Scene& scene, const Eigen::Vector3d& pregrasp,
                                       const Obstacles& obs, const Reach& reach,
                                       std::uint64_t seed) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  const Eigen::Vector2d lo =
      (scene.table.centre - 0.5 * scene.table.size).cwiseMin(scene.start.head<2>());
  const Eigen::Vector2d hi =
      (scene.table.centre + 0.5 * scene.table.size).cwiseMax(scene.start.head<2>());
  bounds.setLow(0, lo.x());
  bounds.setHigh(0, hi.x());
  bounds.setLow(1, lo.y());
  bounds.setHigh(1, hi.y());
  bounds.setLow(2, std::min(pregrasp.z(), scene.start.z()));
  bounds.setHigh(2, std::max(pregrasp.z(), scene.start.z()) + 0.05);
  space->setBounds(bounds);
  auto counter = std::make_shared<std::uint64_t>(0);
  space->setStateSamplerAllocator([seed, counter](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed32(seed, 100 + (*counter)++));
  });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<PrismValidity>(si, obs, reach));
  si->setMotionValidator(std::make_shared<PrismMotion>(si, obs, reach));
  si->setup();
  return si;
}

// A path from `from` to `to` by the configured planner, within max_iterations (RRT-Connect) or
// milestones (PRM); nullptr when there is none.
std::shared_ptr<og::PathGeometric> find_path(const ob::SpaceInformationPtr& si,
                                             const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                             const PlannerConfig& cfg, std::uint64_t seed) {
  ob::ScopedState<ob::RealVectorStateSpace> start(si->getStateSpace()), end(si->getStateSpace());
  for (int k = 0; k < 3; ++k) {
    start[k] = from[k];
    end[k] = to[k];
  }
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, end);
  if (cfg.planner == "prm") {
    auto planner = std::make_shared<SeededPRM>(si, seed32(seed, 2));
    planner->setProblemDefinition(pdef);
    return planner->solve_rounds(start.get(), end.get(), cfg.max_iterations, 50);
  }
  auto planner = std::make_shared<SeededRRTConnect>(si, seed32(seed, 1));
  if (cfg.range > 0) planner->setRange(cfg.range);
  planner->setProblemDefinition(pdef);
  planner->setup();
  int iterations = 0;
  const ob::PlannerStatus status = planner->solve(
      ob::PlannerTerminationCondition([&] { return ++iterations > cfg.max_iterations; }));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return nullptr;
  return std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
}

// The demonstration from the planner's path: smoothed, the descent to the goal added, resampled
// by arc length, and perturbed by a Gaussian vector times the raised cosine (1 - cos 2πs) / 2.
Demonstration demonstration_of(og::PathGeometric p, const ob::SpaceInformationPtr& si,
                               const Eigen::Vector3d& goal, const PlannerConfig& cfg,
                               std::uint64_t seed) {
  Demonstration demo;
  demo.raw_path = to_points(p);
  SeededSimplifier simplifier(si, seed32(seed, 3));
  for (int r = 0; r < cfg.simplify_rounds; ++r) {
    simplifier.reduceVertices(p);
    simplifier.shortcutPath(p);
  }
  if (cfg.bspline && p.getStateCount() > 2) simplifier.smoothBSpline(p, 3);
  demo.smoothed_path = to_points(p);

  std::vector<Eigen::Vector3d> full = demo.smoothed_path;
  if (cfg.approach_height > 0.0) full.push_back(goal);
  demo.goal = goal;
  demo.phase = Eigen::VectorXd::LinSpaced(cfg.samples, 0.0, 1.0);
  demo.clean = resample(full, cfg.samples, &demo.length);
  Random rng(derive_seed(seed, 4));
  const Eigen::Vector3d eps(rng.normal(0, cfg.noise), rng.normal(0, cfg.noise),
                            rng.normal(0, cfg.noise));
  demo.positions = demo.clean;
  for (int k = 0; k < cfg.samples; ++k) {
    const double w = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * demo.phase[k]));
    demo.positions.row(k) += w * eps.transpose();
  }
  demo.positions.row(0) = demo.clean.row(0);
  demo.positions.row(cfg.samples - 1) = demo.clean.row(cfg.samples - 1);
  return demo;
}

}  // namespace

Demonstration plan_demonstration(const common::Scene& scene, int target_class,
                                 const PlannerConfig& cfg, std::uint64_t seed) {
  quiet_ompl();
  const common::SceneObject* target = scene.find_class(target_class);
  if (target == nullptr) {
    throw Error("plan: the target class " + std::to_string(target_class) + " is not in the scene");
  }
  if (cfg.planner != "rrtconnect" && cfg.planner != "prm") {
    throw Error("plan: unknown planner '" + cfg.planner + "'; expected rrtconnect or prm");
  }
  if (cfg.samples < 2) throw Error("plan: samples must be at least 2");
  const Obstacles obs = obstacles_for(scene, *target, cfg.margin);
  const Eigen::Vector3d goal = common::grasp_point(*target);
  const Eigen::Vector3d pregrasp = goal + Eigen::Vector3d(0, 0, cfg.approach_height);
  if (obs.clearance(scene.start.head<2>()) <= 0.0) {
    throw Error("plan: the start lies over an (inflated) object; resample the scene");
  }
  if (obs.clearance(goal.head<2>()) <= 0.0) {
    throw Error("plan: the target '" + target->class_name +
                "' lies within the margin of another object; resample the scene");
  }
  const Reach reach{cfg.reach, &cfg.reach_model, cfg.reach_map};
  if (!reach.at(scene.start) || !reach.along(pregrasp, goal)) {
    throw Error("plan: the start or the target '" + target->class_name +
                "' is out of the arm's top-down reach; resample the scene");
  }
  const ob::SpaceInformationPtr si = planning_space(scene, pregrasp, obs, reach, seed);
  const std::shared_ptr<og::PathGeometric> path = find_path(si, scene.start, pregrasp, cfg, seed);
  if (!path) {
    throw NoPathFound("plan: " + cfg.planner + " found no path to '" + target->class_name +
                      "' in " + std::to_string(cfg.max_iterations) +
                      " iterations; raise max_iterations or lower the margin");
  }
  return demonstration_of(*path, si, goal, cfg, seed);  // a copy: the path is the problem's
}

double path_clearance(const common::Scene& scene, int target_class, const Eigen::MatrixXd& points,
                      double margin) {
  const common::SceneObject* target = scene.find_class(target_class);
  if (target == nullptr) throw Error("path_clearance: target class not in the scene");
  const Obstacles obs = obstacles_for(scene, *target, margin);
  double d = 1e300;
  for (Eigen::Index i = 0; i + 1 < points.rows(); ++i) {
    d = std::min(d, obs.clearance(points.row(i).head<2>().transpose(),
                                  points.row(i + 1).head<2>().transpose()));
  }
  return d;
}

}  // namespace cmpflow::scene
