// Shared by the primitives plugin's nodes: the checks every node runs on its inputs before the
// numerics see them (errors name the port and the sizes; the framework adds node, type and tick),
// and the params the rollout-style nodes share.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cmpflow/error.hpp>
#include <cmpflow/node.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/goal.hpp>
#include <cmpflow/types/trajectory.hpp>
#include <cmpflow/types/weights.hpp>
#include <string>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/policies.hpp"

namespace cmpflow::primitives::nodes {

inline std::string size_str(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + " x " + std::to_string(c);
}

// Shape, phase range and finiteness of a trajectory on `port`.
inline void check_trajectory(const std::string& port, const common::Trajectory& t) {
  if (t.positions.rows() == 0 || t.positions.cols() == 0) {
    throw Error("input '" + port + "' is an empty trajectory (" +
                size_str(t.positions.rows(), t.positions.cols()) + " positions)");
  }
  if (t.phase.size() != t.positions.rows()) {
    throw Error("input '" + port + "' has " + std::to_string(t.phase.size()) +
                " phase samples for " + std::to_string(t.positions.rows()) + " positions (" +
                size_str(t.positions.rows(), t.positions.cols()) + "); they must match");
  }
  if (t.times.size() != 0 && t.times.size() != t.positions.rows()) {
    throw Error("input '" + port + "' has " + std::to_string(t.times.size()) + " times for " +
                std::to_string(t.positions.rows()) + " positions");
  }
  for (Eigen::Index i = 0; i < t.positions.rows(); ++i) {
    for (Eigen::Index d = 0; d < t.positions.cols(); ++d) {
      if (!std::isfinite(t.positions(i, d))) {
        throw Error("input '" + port + "' has a non-finite position at sample " +
                    std::to_string(i) + ", dim " + std::to_string(d));
      }
    }
    if (!std::isfinite(t.phase(i))) {
      throw Error("input '" + port + "' has a non-finite phase at sample " + std::to_string(i));
    }
  }
}

inline void check_point(const std::string& what, const Eigen::VectorXd& x, Eigen::Index dims) {
  if (x.size() != dims) {
    throw Error(what + " has " + std::to_string(x.size()) + " coordinates, the weights have " +
                std::to_string(dims) + " dims");
  }
  if (!x.allFinite()) throw Error(what + " is not finite");
}

// The params every rollout-style node shares (Integrate, MakePolicy), bound to the
// RolloutOptions field `rollout` of the node's options struct O.
template <class O>
Contract& rollout_params(Contract& c, RolloutOptions O::*rollout) {
  return c
      .param("substeps", field(rollout, &RolloutOptions::substeps), 1, 10000,
             "integration steps per control step")
      .param("integrator", field(rollout, &RolloutOptions::integrator),
             {{"rk4", Integrator::kRk4}, {"euler", Integrator::kSemiImplicitEuler}},
             "RK4, or semi-implicit (symplectic) Euler")
      .param("tolerance", field(rollout, &RolloutOptions::tolerance), 1e-9, 1.0,
             "m: done once s = 1 and |x - g| <= tolerance")
      .param("max_extra", field(rollout, &RolloutOptions::max_extra), 0.0, 1000.0,
             "at most this many durations of unforced running after s = 1");
}

void register_fit_nodes(Registrar& r);
void register_rollout_nodes(Registrar& r);
void register_promp_nodes(Registrar& r);
void register_demo_nodes(Registrar& r);

}  // namespace cmpflow::primitives::nodes
