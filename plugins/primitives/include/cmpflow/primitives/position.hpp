// Position space, the MCS as a trajectory solver (paper eqs. 2-3): tau(s) = Phi(s)^T w, with w
// fitted per demonstration and dimension by ridge regression
//
//   w = (Phi^T Phi + lambda I)^-1 Phi^T y.
//
// The projection P = (Phi^T Phi + lambda I)^-1 Phi^T (K x T, one Cholesky factorisation) depends
// only on the phase samples, the basis and lambda, so it is built once and a whole batch of
// demonstrations is fitted by one matrix product P Y, Y = [y_1 ... y_M] (T x M columns).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cmpflow/primitives/basis.hpp"

namespace cmpflow::primitives {

// Packs N demonstrations (each T x D) into the T x (N D) matrix whose column n D + d is
// dimension d of demonstration n. Throws std::invalid_argument on mismatched sizes.
Eigen::MatrixXd stack_demos(const std::vector<Eigen::MatrixXd>& demos);

class PositionFit {
 public:
  // Throws std::invalid_argument if phase has fewer samples than basis.kernels() or is not
  // non-decreasing within [0, 1], or ridge < 0.
  PositionFit(const RbfBasis& basis, const Eigen::VectorXd& phase, double ridge = 1e-6);

  const RbfBasis& basis() const { return basis_; }
  const Eigen::VectorXd& phase() const { return phase_; }
  const Eigen::MatrixXd& projection() const { return projection_; }  // K x T

  // Y (T x (N D), as from stack_demos) -> weights, one demonstration per column ((K D) x N).
  Eigen::MatrixXd fit_stacked(const Eigen::MatrixXd& stacked) const;
  // One demonstration (T x D) -> its weight vector (K D).
  Eigen::VectorXd fit(const Eigen::MatrixXd& positions) const;

 private:
  RbfBasis basis_;
  Eigen::VectorXd phase_;
  Eigen::MatrixXd projection_;
};

// The same path re-timed rest-to-rest: sample t takes the position the input had at phase
// m(s_t), m(s) = 10 s^3 - 15 s^4 + 6 s^5 (minimum jerk), by linear interpolation in the input's
// phase. For demonstrations sampled at constant speed (e.g. by arc length), whose start and end
// velocities are not zero: a DMP starts and ends at rest and cannot follow them otherwise.
// Throws std::invalid_argument on mismatched sizes or a phase not non-decreasing in [0, 1].
Eigen::MatrixXd retime_min_jerk(const Eigen::VectorXd& phase, const Eigen::MatrixXd& positions);

struct ReconstructionError {
  double max = 0.0;  // largest Euclidean distance over the samples
  double rms = 0.0;  // root mean square Euclidean distance
};

// Distances between two sampled paths of the same shape (T x D).
ReconstructionError path_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace cmpflow::primitives
