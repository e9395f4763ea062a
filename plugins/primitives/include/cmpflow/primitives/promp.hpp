// Probabilistic movement primitives (Paraschos et al. 2013, "Probabilistic Movement
// Primitives", NIPS): a Gaussian N(mu_w, Sigma_w) over weight vectors gives, through the
// block-diagonal basis Psi(s) (RbfBasis::block), a Gaussian over trajectories
//
//   y(s) ~ N(Psi(s) mu_w, Psi(s) Sigma_w Psi(s)^T + sigma_y^2 I).
//
// Via-point conditioning (their eqs. 5-6): for observations y* at phases s* with noise Sigma*,
//   S = Sigma* + Psi* Sigma_w Psi*^T,  mu' = mu + Sigma_w Psi*^T S^-1 (y* - Psi* mu),
//   Sigma' = Sigma_w - Sigma_w Psi*^T S^-1 Psi* Sigma_w,
// with S factorised by Cholesky (LLT), never inverted. Log-densities use the same factorisation.
#pragma once

#include <Eigen/Core>
#include <random>

#include "cmpflow/primitives/basis.hpp"

namespace cmpflow::primitives {

// log N(x; mean, cov) by Cholesky; throws std::invalid_argument if cov is not positive definite
// or sizes differ.
double gaussian_log_density(const Eigen::VectorXd& x, const Eigen::VectorXd& mean,
                            const Eigen::MatrixXd& cov);

class ProMp {
 public:
  // Throws std::invalid_argument on sizes that do not match the basis, a non-symmetric or
  // non-finite covariance, or a negative observation variance.
  ProMp(const RbfBasis& basis, Eigen::VectorXd mean, Eigen::MatrixXd cov,
        double observation_variance = 1e-6);

  // Maximum-likelihood fit to weight vectors (one per column, (K D) x N), with `regularisation`
  // added to the covariance's diagonal so that it is positive definite for N <= K D.
  static ProMp fit(const RbfBasis& basis, const Eigen::MatrixXd& weights,
                   double regularisation = 1e-8, double observation_variance = 1e-6);

  const RbfBasis& basis() const { return basis_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& cov() const { return cov_; }
  double observation_variance() const { return observation_variance_; }

  // n weight vectors, one per column.
  Eigen::MatrixXd sample(std::mt19937_64& rng, Eigen::Index n) const;

  // Mean path (T x D); marginal standard deviation per sample and dim (T x D, including the
  // observation noise); the full joint covariance of the stacked path ((T D) x (T D)).
  Eigen::MatrixXd trajectory_mean(const Eigen::VectorXd& phase) const;
  Eigen::MatrixXd trajectory_std(const Eigen::VectorXd& phase) const;
  Eigen::MatrixXd trajectory_cov(const Eigen::VectorXd& phase) const;

  // Condition on via-points: row i of `points` (m x D) observed at phase(i) with isotropic
  // variance `variance` (m^2, > 0 unless the observation noise already is).
  ProMp condition(const Eigen::VectorXd& phase, const Eigen::MatrixXd& points,
                  double variance) const;

  // log p(path) of a path (T x D) at the given phases under the trajectory distribution.
  double log_likelihood(const Eigen::VectorXd& phase, const Eigen::MatrixXd& path) const;
  // log N(w; mu_w, Sigma_w).
  double weight_log_likelihood(const Eigen::VectorXd& w) const;

 private:
  RbfBasis basis_;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd cov_;
  Eigen::MatrixXd chol_;  // lower Cholesky factor of cov, for sampling
  double observation_variance_;
};

}  // namespace cmpflow::primitives
