// Trajectory: a path sampled at phase values s in [0, 1] (T samples, non-decreasing), with its
// positions (T x D; D = 3 for the end effector's xyz in the robot's base frame, metres) and,
// optionally, the times (seconds) at which the samples are reached. The phase is what the
// movement primitives are written in; the times say how fast a rollout or an execution went.
#pragma once

#include <Eigen/Core>

namespace cmpflow::common {

struct Trajectory {
  Eigen::VectorXd phase;      // T phase samples in [0, 1]
  Eigen::MatrixXd positions;  // T x D, row t at phase(t)
  Eigen::VectorXd times;      // empty (no time law), or T times in seconds

  Eigen::Index samples() const { return positions.rows(); }
  Eigen::Index dims() const { return positions.cols(); }
  bool has_times() const { return times.size() > 0; }
};

}  // namespace cmpflow::common
