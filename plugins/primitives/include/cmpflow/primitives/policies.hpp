// The two motion control systems (paper section 4.4) as common::Policy values, so that an
// executor in another plugin runs them through plugins/common's interface alone:
//   - force space: a closed-loop DMP (DmpStepper) that continues from every measured state and
//     follows a moved goal, converging to it;
//   - position space: the open-loop trajectory solver, replaying tau(s) = Phi(s)^T w on the
//     phase clock; it ignores measurements, the start and the goal (a position-space path has
//     its own start and end), which is what the paper contrasts the DMP with.
#pragma once

#include <Eigen/Core>
#include <cmpflow/policy/policy.hpp>
#include <cmpflow/types/weights.hpp>
#include <memory>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/dmp.hpp"

namespace cmpflow::primitives {

// The basis a Weights or WeightDistribution value was made with (throws std::invalid_argument,
// as RbfBasis does, when the spec is not a basis).
RbfBasis basis_of(const common::BasisSpec& spec);
// The force-space formulation a Weights value was fitted with (gains and reference term).
DmpGains gains_of(const common::Weights& weights);
// Weights about to be used: a valid basis, as many entries as it needs, finite, and positive
// gains in force space. Throws std::invalid_argument naming what is wrong and the sizes.
void check_weights(const common::Weights& weights);

// Force space: the policy steps its DMP with options.substeps, options.integrator and stops by
// options.tolerance and options.max_extra; the duration and the control period come from
// start() and step() (options.duration and options.dt are not used). default_goal: used when
// start() gets an empty goal (force space); may be empty.
std::shared_ptr<const common::Policy> make_policy(const common::Weights& weights,
                                                  const RolloutOptions& options = {},
                                                  const Eigen::VectorXd& default_goal = {});

}  // namespace cmpflow::primitives
