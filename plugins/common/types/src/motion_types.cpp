// The motion types (Trajectory, Weights, WeightSet, WeightDistribution, Goal): their registration
// with the framework and their versioned binary serializers for the cache. Every serializer
// writes its layout version first; loading another version, impossible sizes or an unknown
// enum value is an Error that says what was found and what to do.
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <string>

#include "cmpflow/types/archive_eigen.hpp"
#include "cmpflow/types/goal.hpp"
#include "cmpflow/types/trajectory.hpp"
#include "cmpflow/types/weight_set.hpp"
#include "cmpflow/types/weights.hpp"
#include "registrations.hpp"

namespace cmpflow::common {
namespace {

constexpr std::int32_t kTrajectoryVersion = 2;    // 2: archive_eigen.hpp
constexpr std::int32_t kWeightsVersion = 3;       // 2: min_jerk_reference; 3: archive_eigen.hpp
constexpr std::int32_t kWeightSetVersion = 1;
constexpr std::int32_t kDistributionVersion = 3;  // 2: min_jerk_reference; 3: archive_eigen.hpp
constexpr std::int32_t kGoalVersion = 2;          // 2: archive_eigen.hpp

template <class Enum>
Enum read_enum(InArchive& a, std::int32_t count, const char* type, const char* what) {
  const auto v = a.read<std::int32_t>();
  if (v < 0 || v >= count) {
    throw Error(std::string("cached ") + type + " has an unknown " + what + " (" +
                std::to_string(v) + "); clear the cache");
  }
  return static_cast<Enum>(v);
}

void save_trajectory(const Trajectory& t, OutArchive& a) {
  a.write(kTrajectoryVersion);
  save_matrix(a, t.phase);
  save_matrix(a, t.positions);
  save_matrix(a, t.times);
}
Trajectory load_trajectory(InArchive& a) {
  check_version(a, kTrajectoryVersion, "Trajectory");
  Trajectory t;
  t.phase = load_matrix<Eigen::VectorXd>(a, "Trajectory", "phase");
  t.positions = load_matrix<Eigen::MatrixXd>(a, "Trajectory", "positions");
  t.times = load_matrix<Eigen::VectorXd>(a, "Trajectory", "times");
  if (t.phase.size() != t.positions.rows() ||
      (t.times.size() != 0 && t.times.size() != t.positions.rows())) {
    throw Error("cached Trajectory is corrupt: " + std::to_string(t.phase.size()) + " phases, " +
                std::to_string(t.positions.rows()) + " positions, " +
                std::to_string(t.times.size()) + " times; clear the cache");
  }
  return t;
}

// The basis and the force-space formulation's constants, shared by Weights and
// WeightDistribution (T is either).
template <class T>
void save_basis(const T& v, OutArchive& a) {
  a.write<std::int32_t>(v.basis.kernels);
  a.write(v.basis.width);
  a.write<std::int32_t>(v.basis.dims);
  a.write<std::int32_t>(static_cast<std::int32_t>(v.space));
  a.write(v.stiffness);
  a.write(v.damping);
  a.write<std::int32_t>(v.min_jerk_reference ? 1 : 0);
}
template <class T>
void load_basis(InArchive& a, const char* type, T& v) {
  v.basis.kernels = a.read<std::int32_t>();
  v.basis.width = a.read<double>();
  v.basis.dims = a.read<std::int32_t>();
  v.space = read_enum<Space>(a, 2, type, "space");
  v.stiffness = a.read<double>();
  v.damping = a.read<double>();
  v.min_jerk_reference = read_enum<std::int32_t>(a, 2, type, "min_jerk_reference") != 0;
}

void save_weights(const Weights& w, OutArchive& a) {
  a.write(kWeightsVersion);
  save_matrix(a, w.w);
  save_basis(w, a);
}
Weights load_weights(InArchive& a) {
  check_version(a, kWeightsVersion, "Weights");
  Weights w;
  w.w = load_matrix<Eigen::VectorXd>(a, "Weights", "w");
  load_basis(a, "Weights", w);
  if (w.basis.kernels < 1 || w.basis.dims < 1 || w.w.size() != w.basis.size()) {
    throw Error("cached Weights is corrupt: " + std::to_string(w.w.size()) + " weights for " +
                std::to_string(w.basis.kernels) + " kernels x " + std::to_string(w.basis.dims) +
                " dims; clear the cache");
  }
  return w;
}

// A set: its size, then each draw as a Weights; every draw has the first one's basis and space.
void save_weight_set(const WeightSet& s, OutArchive& a) {
  a.write(kWeightSetVersion);
  a.write<std::int64_t>(static_cast<std::int64_t>(s.draws.size()));
  for (const Weights& w : s.draws) save_weights(w, a);
}
WeightSet load_weight_set(InArchive& a) {
  check_version(a, kWeightSetVersion, "WeightSet");
  const auto n = a.read<std::int64_t>();
  if (n < 0 || n > 1000000) {
    throw Error("cached WeightSet is corrupt: " + std::to_string(n) + " draws; clear the cache");
  }
  WeightSet s;
  s.draws.reserve(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    s.draws.push_back(load_weights(a));
    const Weights& w = s.draws.back();
    const Weights& first = s.draws.front();
    if (!(w.basis == first.basis) || w.space != first.space) {
      throw Error("cached WeightSet is corrupt: draw " + std::to_string(i) +
                  " has another basis or space than draw 0; clear the cache");
    }
  }
  return s;
}

void save_distribution(const WeightDistribution& d, OutArchive& a) {
  a.write(kDistributionVersion);
  save_matrix(a, d.mean);
  save_matrix(a, d.cov);
  save_basis(d, a);
  a.write(d.observation_variance);
}
WeightDistribution load_distribution(InArchive& a) {
  check_version(a, kDistributionVersion, "WeightDistribution");
  WeightDistribution d;
  d.mean = load_matrix<Eigen::VectorXd>(a, "WeightDistribution", "mean");
  d.cov = load_matrix<Eigen::MatrixXd>(a, "WeightDistribution", "cov");
  load_basis(a, "WeightDistribution", d);
  d.observation_variance = a.read<double>();
  if (d.basis.kernels < 1 || d.basis.dims < 1 || d.mean.size() != d.basis.size() ||
      d.cov.rows() != d.mean.size() || d.cov.cols() != d.mean.size()) {
    throw Error("cached WeightDistribution is corrupt: mean of " + std::to_string(d.mean.size()) +
                ", cov " + std::to_string(d.cov.rows()) + " x " + std::to_string(d.cov.cols()) +
                " for " + std::to_string(d.basis.kernels) + " kernels x " +
                std::to_string(d.basis.dims) + " dims; clear the cache");
  }
  return d;
}

void save_goal(const Goal& g, OutArchive& a) {
  a.write(kGoalVersion);
  save_matrix(a, g.position);
  a.write<std::int32_t>(static_cast<std::int32_t>(g.source));
}
Goal load_goal(InArchive& a) {
  check_version(a, kGoalVersion, "Goal");
  Goal g;
  g.position = load_matrix<Eigen::VectorXd>(a, "Goal", "position");
  g.source = read_enum<GoalSource>(a, 3, "Goal", "source");
  return g;
}

}  // namespace

void register_motion_types(Registrar& r) {
  r.add_type<Trajectory>("Trajectory",
                         "path at phase samples s in [0, 1]: T x D positions, optional times",
                         save_trajectory, load_trajectory);
  r.add_type<Weights>("Weights",
                      "RBF weights with their basis (kernels, width, dims) and space "
                      "(position, or force with the DMP gains)",
                      save_weights, load_weights);
  r.add_type<WeightSet>("WeightSet",
                        "several draws of weights for one image and task, of one basis and space",
                        save_weight_set, load_weight_set);
  r.add_type<WeightDistribution>("WeightDistribution",
                                 "Gaussian N(mean, cov) over RBF weights (ProMP), with its basis",
                                 save_distribution, load_distribution);
  r.add_type<Goal>("Goal", "a point in the base frame, with its source", save_goal, load_goal);
}

}  // namespace cmpflow::common
