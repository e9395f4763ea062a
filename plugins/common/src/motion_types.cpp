// The motion types (Trajectory, Weights, WeightDistribution, Goal, Policy): their registration
// with the framework and their versioned binary serializers for the cache. Every serializer
// writes its layout version first; loading another version, impossible sizes or an unknown
// enum value is an Error that says what was found and what to do.
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <string>

#include "cmpflow/common/goal.hpp"
#include "cmpflow/common/policy.hpp"
#include "cmpflow/common/trajectory.hpp"
#include "cmpflow/common/types.hpp"
#include "cmpflow/common/weights.hpp"

namespace cmpflow::common {
namespace {

constexpr std::int32_t kTrajectoryVersion = 1;
constexpr std::int32_t kWeightsVersion = 2;  // 2: min_jerk_reference
constexpr std::int32_t kDistributionVersion = 2;  // 2: min_jerk_reference
constexpr std::int32_t kGoalVersion = 1;

// Sizes above this are a corrupt entry, not data (a 100 x 3 trajectory has 300 entries).
constexpr std::uint64_t kMaxEntries = std::uint64_t{1} << 32;

void check_version(InArchive& a, std::int32_t expected, const char* type) {
  const auto v = a.read<std::int32_t>();
  if (v != expected) {
    throw Error(std::string("cached ") + type + " has layout version " + std::to_string(v) +
                ", this build reads version " + std::to_string(expected) +
                "; rerun the node (--rerun) or clear the cache");
  }
}

std::uint64_t read_size(InArchive& a, const char* type, const char* what) {
  const auto n = a.read<std::uint64_t>();
  if (n > kMaxEntries) {
    throw Error(std::string("cached ") + type + " is corrupt: " + what + " has " +
                std::to_string(n) + " entries; clear the cache");
  }
  return n;
}

// Matrices: rows, cols, then the column-major doubles.
void write_matrix(OutArchive& a, const Eigen::MatrixXd& m) {
  a.write<std::uint64_t>(static_cast<std::uint64_t>(m.rows()));
  a.write<std::uint64_t>(static_cast<std::uint64_t>(m.cols()));
  a.write_bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(double));
}
Eigen::MatrixXd read_matrix(InArchive& a, const char* type, const char* what) {
  const auto rows = read_size(a, type, what), cols = read_size(a, type, what);
  if (rows * cols > kMaxEntries) {
    throw Error(std::string("cached ") + type + " is corrupt: " + what + " is " +
                std::to_string(rows) + " x " + std::to_string(cols) + "; clear the cache");
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  a.read_bytes(m.data(), static_cast<std::size_t>(m.size()) * sizeof(double));
  return m;
}
void write_vector(OutArchive& a, const Eigen::VectorXd& v) {
  a.write<std::uint64_t>(static_cast<std::uint64_t>(v.size()));
  a.write_bytes(v.data(), static_cast<std::size_t>(v.size()) * sizeof(double));
}
Eigen::VectorXd read_vector(InArchive& a, const char* type, const char* what) {
  const auto n = read_size(a, type, what);
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  a.read_bytes(v.data(), static_cast<std::size_t>(n) * sizeof(double));
  return v;
}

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
  write_vector(a, t.phase);
  write_matrix(a, t.positions);
  write_vector(a, t.times);
}
Trajectory load_trajectory(InArchive& a) {
  check_version(a, kTrajectoryVersion, "Trajectory");
  Trajectory t;
  t.phase = read_vector(a, "Trajectory", "phase");
  t.positions = read_matrix(a, "Trajectory", "positions");
  t.times = read_vector(a, "Trajectory", "times");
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
  write_vector(a, w.w);
  save_basis(w, a);
}
Weights load_weights(InArchive& a) {
  check_version(a, kWeightsVersion, "Weights");
  Weights w;
  w.w = read_vector(a, "Weights", "w");
  load_basis(a, "Weights", w);
  if (w.basis.kernels < 1 || w.basis.dims < 1 || w.w.size() != w.basis.size()) {
    throw Error("cached Weights is corrupt: " + std::to_string(w.w.size()) + " weights for " +
                std::to_string(w.basis.kernels) + " kernels x " + std::to_string(w.basis.dims) +
                " dims; clear the cache");
  }
  return w;
}

void save_distribution(const WeightDistribution& d, OutArchive& a) {
  a.write(kDistributionVersion);
  write_vector(a, d.mean);
  write_matrix(a, d.cov);
  save_basis(d, a);
  a.write(d.observation_variance);
}
WeightDistribution load_distribution(InArchive& a) {
  check_version(a, kDistributionVersion, "WeightDistribution");
  WeightDistribution d;
  d.mean = read_vector(a, "WeightDistribution", "mean");
  d.cov = read_matrix(a, "WeightDistribution", "cov");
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
  write_vector(a, g.position);
  a.write<std::int32_t>(static_cast<std::int32_t>(g.source));
}
Goal load_goal(InArchive& a) {
  check_version(a, kGoalVersion, "Goal");
  Goal g;
  g.position = read_vector(a, "Goal", "position");
  g.source = read_enum<GoalSource>(a, 3, "Goal", "source");
  return g;
}

void register_motion_types(Registrar& r) {
  r.add_type<Trajectory>("Trajectory",
                         "path at phase samples s in [0, 1]: T x D positions, optional times",
                         save_trajectory, load_trajectory);
  r.add_type<Weights>("Weights",
                      "RBF weights with their basis (kernels, width, dims) and space "
                      "(position, or force with the DMP gains)",
                      save_weights, load_weights);
  r.add_type<WeightDistribution>("WeightDistribution",
                                 "Gaussian N(mean, cov) over RBF weights (ProMP), with its basis",
                                 save_distribution, load_distribution);
  r.add_type<Goal>("Goal", "a point in the base frame, with its source", save_goal, load_goal);
  r.add_type<PolicyHandle>("Policy",
                           "a movement primitive an executor runs in closed loop (not cached)");
}

}  // namespace

CMPFLOW_COMMON_TYPES(register_motion_types);

}  // namespace cmpflow::common
