// Shared by the primitives plugin's nodes: errors that name the node (type and id), the tick and
// the sizes, and the checks every node runs on its inputs before the numerics see them.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cmpflow/common/goal.hpp>
#include <cmpflow/common/trajectory.hpp>
#include <cmpflow/common/weights.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/node.hpp>
#include <cmpflow/plugin.hpp>
#include <stdexcept>
#include <string>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/dmp.hpp"

namespace cmpflow::primitives::nodes {

// "primitives.FitWeights (node 'fit', tick 3): <message>"
[[noreturn]] inline void fail(const Context& ctx, const std::string& type,
                              const std::string& message) {
  std::string where = type + " (node '" + ctx.node_id() + "'";
  if (ctx.tick() >= 0) where += ", tick " + std::to_string(ctx.tick());
  throw Error(where + "): " + message);
}

// Runs f; the library's std::invalid_argument becomes an Error naming the node.
template <class F>
auto guarded(const Context& ctx, const std::string& type, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    fail(ctx, type, e.what());
  }
}

inline std::string size_str(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + " x " + std::to_string(c);
}

// Shape, phase range and finiteness of a trajectory on `port`.
inline void check_trajectory(const Context& ctx, const std::string& type, const std::string& port,
                             const common::Trajectory& t) {
  if (t.positions.rows() == 0 || t.positions.cols() == 0) {
    fail(ctx, type,
         "input '" + port + "' is an empty trajectory (" +
             size_str(t.positions.rows(), t.positions.cols()) + " positions)");
  }
  if (t.phase.size() != t.positions.rows()) {
    fail(ctx, type,
         "input '" + port + "' has " + std::to_string(t.phase.size()) + " phase samples for " +
             std::to_string(t.positions.rows()) + " positions (" +
             size_str(t.positions.rows(), t.positions.cols()) + "); they must match");
  }
  if (t.times.size() != 0 && t.times.size() != t.positions.rows()) {
    fail(ctx, type,
         "input '" + port + "' has " + std::to_string(t.times.size()) + " times for " +
             std::to_string(t.positions.rows()) + " positions");
  }
  for (Eigen::Index i = 0; i < t.positions.rows(); ++i) {
    for (Eigen::Index d = 0; d < t.positions.cols(); ++d) {
      if (!std::isfinite(t.positions(i, d))) {
        fail(ctx, type,
             "input '" + port + "' has a non-finite position at sample " + std::to_string(i) +
                 ", dim " + std::to_string(d));
      }
    }
    if (!std::isfinite(t.phase(i))) {
      fail(ctx, type, "input '" + port + "' has a non-finite phase at sample " + std::to_string(i));
    }
  }
}

inline void check_point(const Context& ctx, const std::string& type, const std::string& what,
                        const Eigen::VectorXd& x, Eigen::Index dims) {
  if (x.size() != dims) {
    fail(ctx, type,
         what + " has " + std::to_string(x.size()) + " coordinates, the weights have " +
             std::to_string(dims) + " dims");
  }
  if (!x.allFinite()) fail(ctx, type, what + " is not finite");
}

// Weights a node is about to use: consistent sizes, finite, and (when `space` is given) in it.
inline void check_weights(const Context& ctx, const std::string& type, const common::Weights& w) {
  if (w.basis.kernels < 2 || w.basis.dims < 1 || !(w.basis.width > 0.0)) {
    fail(ctx, type,
         "weights have an invalid basis (" + std::to_string(w.basis.kernels) + " kernels, width " +
             std::to_string(w.basis.width) + ", " + std::to_string(w.basis.dims) + " dims)");
  }
  if (w.w.size() != w.basis.size()) {
    fail(ctx, type,
         "weights have " + std::to_string(w.w.size()) + " entries, their basis (" +
             std::to_string(w.basis.kernels) + " kernels x " + std::to_string(w.basis.dims) +
             " dims) needs " + std::to_string(w.basis.size()));
  }
  if (!w.w.allFinite()) fail(ctx, type, "weights are not finite");
  if (w.space == common::Space::kForce && (!(w.stiffness > 0.0) || !(w.damping > 0.0))) {
    fail(ctx, type,
         "force-space weights need positive gains, got stiffness " + std::to_string(w.stiffness) +
             ", damping " + std::to_string(w.damping));
  }
}

inline RbfBasis basis_of(const common::BasisSpec& b) {
  return RbfBasis(b.kernels, b.width, b.dims);
}

inline Integrator integrator_of(const std::string& name) {
  return name == "euler" ? Integrator::kSemiImplicitEuler : Integrator::kRk4;
}

// The params every rollout-style node shares (Integrate, MakePolicy).
inline Contract& rollout_params(Contract& c) {
  return c.param_int("substeps", 10, 1, 10000, "integration steps per control step")
      .param_choice("integrator", "rk4", {"rk4", "euler"},
                    "RK4, or semi-implicit (symplectic) Euler")
      .param_float("tolerance", 1e-3, 1e-9, 1.0, "m: done once s = 1 and |x - g| <= tolerance")
      .param_float("max_extra", 5.0, 0.0, 1000.0,
                   "at most this many durations of unforced running after s = 1");
}

void register_fit_nodes(Registrar& r);
void register_rollout_nodes(Registrar& r);
void register_promp_nodes(Registrar& r);
void register_demo_nodes(Registrar& r);

}  // namespace cmpflow::primitives::nodes
