// The two motion control systems (paper section 4.4) as common::Policy values, so that an
// executor in another plugin runs them through plugins/common's interface alone:
//   - force space: a closed-loop DMP (DmpStepper) that continues from every measured state and
//     follows a moved goal, converging to it;
//   - position space: the open-loop trajectory solver, replaying tau(s) = Phi(s)^T w on the
//     phase clock; it ignores measurements, the start and the goal (a position-space path has
//     its own start and end), which is what the paper contrasts the DMP with.
#pragma once

#include <Eigen/Core>
#include <cmpflow/common/policy.hpp>
#include <cmpflow/common/weights.hpp>
#include <memory>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/dmp.hpp"

namespace cmpflow::primitives {

struct PolicyOptions {
  int substeps = 10;                         // force space: integration steps per control step
  Integrator integrator = Integrator::kRk4;  // force space
  double tolerance = 1e-3;                   // force space: done once s = 1 and |x - g| <= this
  double max_extra = 5.0;                    // force space: unforced durations after s = 1
};

// The basis a Weights value was made with; throws std::invalid_argument if the value is
// inconsistent (size, finiteness, basis, force-space gains).
RbfBasis basis_of(const common::Weights& weights);
// The force-space formulation a Weights value was fitted with (gains and reference term).
DmpGains gains_of(const common::Weights& weights);
void check_weights(const common::Weights& weights);

// default_goal: used when start() gets an empty goal (force space); may be empty.
std::shared_ptr<const common::Policy> make_policy(const common::Weights& weights,
                                                  const PolicyOptions& options = {},
                                                  const Eigen::VectorXd& default_goal = {});

}  // namespace cmpflow::primitives
