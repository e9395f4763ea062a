// Normalised Gaussian radial basis functions over the phase s in [0, 1] (cmp-method.md,
// "Trajectory representation"; Paraschos et al. 2013, eq. 7 and after):
//
//   b_k(s)   = exp(-(s - c_k)^2 / (2 sigma^2)),  c_k = k / (K - 1),  sigma = width / (K - 1)
//   phi_k(s) = b_k(s) / sum_j b_j(s)
//   dphi_k/ds = phi_k(s) (beta_k(s) - sum_j phi_j(s) beta_j(s)),  beta_k(s) = -(s - c_k) / sigma^2
//
// K kernels per dimension, repeated block-diagonally over D dimensions: the weight vector is
// dimension-major (w[d K + k]) and a trajectory stacked time-major (y[t D + d]).
#pragma once

#include <Eigen/Core>

namespace cmpflow::primitives {

// The minimum-jerk time law on the phase, m(s) = 10 s^3 - 15 s^4 + 6 s^5: m(0) = 0, m(1) = 1, at
// rest (first and second derivatives 0) at both ends. Used to re-time paths, by the DMP's
// reference term and by the synthetic demonstrations.
inline double min_jerk(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }

class RbfBasis {
 public:
  // Throws std::invalid_argument for kernels < 2, width <= 0 or dims < 1.
  RbfBasis(int kernels, double width, int dims = 1);

  int kernels() const { return kernels_; }
  double width() const { return width_; }
  int dims() const { return dims_; }
  Eigen::Index size() const { return static_cast<Eigen::Index>(kernels_) * dims_; }
  double sigma() const { return sigma_; }
  double centre(int k) const { return static_cast<double>(k) / (kernels_ - 1); }

  // One dimension's basis at each phase sample: T x K (row t is phi(s_t)^T), and dPhi/ds.
  Eigen::MatrixXd values(const Eigen::VectorXd& phase) const;
  Eigen::MatrixXd derivatives(const Eigen::VectorXd& phase) const;

  // The block-diagonal basis for all dims, stacked time-major: (T D) x (K D); row t D + d holds
  // phi(s_t)^T in the columns of dimension d. Maps a weight vector to a stacked trajectory.
  Eigen::MatrixXd block(const Eigen::VectorXd& phase) const;

  // Allocation-free evaluation at one phase into caller storage of K doubles.
  void values_at(double s, double* phi) const;
  void values_and_derivatives_at(double s, double* phi, double* dphi) const;

  // tau(s) = Phi(s)^T w for every sample: T x D (w dimension-major, size() entries).
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& w, const Eigen::VectorXd& phase) const;
  Eigen::MatrixXd evaluate_derivative(const Eigen::VectorXd& w, const Eigen::VectorXd& phase) const;

  // Phase samples 0, 1/(T-1), ..., 1.
  static Eigen::VectorXd uniform_phase(Eigen::Index samples);

 private:
  int kernels_;
  double width_;
  int dims_;
  double sigma_;
};

}  // namespace cmpflow::primitives
