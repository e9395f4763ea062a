#include "cmpflow/primitives/promp.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cmpflow::primitives {

namespace {
std::string size_str(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + " x " + std::to_string(c);
}

Eigen::LLT<Eigen::MatrixXd> factor(const Eigen::MatrixXd& cov, const char* what) {
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument(std::string(what) + " is not positive definite (" +
                                size_str(cov.rows(), cov.cols()) + ")");
  }
  return llt;
}

// log N(r; 0, S) from the Cholesky factor of S: -0.5 (r^T S^-1 r + log|S| + n log 2 pi).
double log_density(const Eigen::VectorXd& r, const Eigen::LLT<Eigen::MatrixXd>& llt) {
  const Eigen::VectorXd z = llt.matrixL().solve(r);
  const double log_det = 2.0 * llt.matrixLLT().diagonal().array().log().sum();
  return -0.5 * (z.squaredNorm() + log_det +
                 static_cast<double>(r.size()) * std::log(2.0 * std::numbers::pi));
}
}  // namespace

double gaussian_log_density(const Eigen::VectorXd& x, const Eigen::VectorXd& mean,
                            const Eigen::MatrixXd& cov) {
  if (x.size() != mean.size() || cov.rows() != mean.size() || cov.cols() != mean.size()) {
    throw std::invalid_argument("gaussian_log_density: x has " + std::to_string(x.size()) +
                                " entries, mean " + std::to_string(mean.size()) + ", cov is " +
                                size_str(cov.rows(), cov.cols()));
  }
  return log_density(x - mean, factor(cov, "covariance"));
}

ProMp::ProMp(const RbfBasis& basis, Eigen::VectorXd mean, Eigen::MatrixXd cov,
             double observation_variance)
    : basis_(basis),
      mean_(std::move(mean)),
      cov_(std::move(cov)),
      observation_variance_(observation_variance) {
  const Eigen::Index n = basis.size();
  if (mean_.size() != n || cov_.rows() != n || cov_.cols() != n) {
    throw std::invalid_argument("weight distribution has a mean of " +
                                std::to_string(mean_.size()) + " entries and a covariance of " +
                                size_str(cov_.rows(), cov_.cols()) + ", the basis expects " +
                                std::to_string(n));
  }
  if (!mean_.allFinite() || !cov_.allFinite()) {
    throw std::invalid_argument("weight distribution is not finite");
  }
  const double scale = cov_.cwiseAbs().maxCoeff();
  if ((cov_ - cov_.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (scale > 0 ? scale : 1.0)) {
    throw std::invalid_argument("weight covariance is not symmetric");
  }
  if (!(observation_variance >= 0.0)) {
    throw std::invalid_argument("observation variance must be >= 0, got " +
                                std::to_string(observation_variance));
  }
  chol_ = factor(cov_, "weight covariance").matrixL();
}

ProMp ProMp::fit(const RbfBasis& basis, const Eigen::MatrixXd& weights, double regularisation,
                 double observation_variance) {
  if (weights.rows() != basis.size() || weights.cols() < 1) {
    throw std::invalid_argument("fitting a weight distribution needs (" +
                                std::to_string(basis.size()) + " x N) weights, N >= 1; got " +
                                size_str(weights.rows(), weights.cols()));
  }
  const Eigen::VectorXd mean = weights.rowwise().mean();
  const Eigen::MatrixXd centred = weights.colwise() - mean;
  Eigen::MatrixXd cov = centred * centred.transpose() / static_cast<double>(weights.cols());
  cov.diagonal().array() += regularisation;
  return ProMp(basis, mean, cov, observation_variance);
}

Eigen::MatrixXd ProMp::sample(std::mt19937_64& rng, Eigen::Index n) const {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd z(mean_.size(), n);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = 0; i < z.rows(); ++i) z(i, j) = normal(rng);
  }
  return (chol_.triangularView<Eigen::Lower>() * z).colwise() + mean_;
}

Eigen::MatrixXd ProMp::trajectory_mean(const Eigen::VectorXd& phase) const {
  return basis_.evaluate(mean_, phase);
}

Eigen::MatrixXd ProMp::trajectory_std(const Eigen::VectorXd& phase) const {
  // Marginal variance of dim d at s: phi(s)^T Sigma_dd phi(s) + sigma_y^2 (Sigma_dd: d's block).
  const Eigen::MatrixXd phi = basis_.values(phase);  // T x K
  const int k = basis_.kernels();
  Eigen::MatrixXd out(phase.size(), basis_.dims());
  for (int d = 0; d < basis_.dims(); ++d) {
    const auto block =
        cov_.block(static_cast<Eigen::Index>(d) * k, static_cast<Eigen::Index>(d) * k, k, k);
    out.col(d) = ((phi * block).cwiseProduct(phi).rowwise().sum().array() + observation_variance_)
                     .sqrt()
                     .matrix();
  }
  return out;
}

Eigen::MatrixXd ProMp::trajectory_cov(const Eigen::VectorXd& phase) const {
  const Eigen::MatrixXd psi = basis_.block(phase);
  Eigen::MatrixXd c = psi * cov_ * psi.transpose();
  c.diagonal().array() += observation_variance_;
  return c;
}

ProMp ProMp::condition(const Eigen::VectorXd& phase, const Eigen::MatrixXd& points,
                       double variance) const {
  if (points.rows() != phase.size() || points.cols() != basis_.dims() || phase.size() == 0) {
    throw std::invalid_argument("via-points are " + size_str(points.rows(), points.cols()) +
                                " at " + std::to_string(phase.size()) + " phases, expected m x " +
                                std::to_string(basis_.dims()) + " at m >= 1 phases");
  }
  if (!points.allFinite() || !phase.allFinite()) {
    throw std::invalid_argument("via-points are not finite");
  }
  if (!(variance >= 0.0)) {
    throw std::invalid_argument("via-point variance must be >= 0, got " + std::to_string(variance));
  }
  const Eigen::MatrixXd psi = basis_.block(phase);  // (m D) x (K D)
  const Eigen::MatrixXd psi_cov = psi * cov_;       // Psi* Sigma
  Eigen::MatrixXd s = psi_cov * psi.transpose();    // Psi* Sigma Psi*^T
  s.diagonal().array() += variance;
  const auto llt = factor(s, "via-point innovation covariance (give the via-points a variance)");
  const Eigen::VectorXd y = points.transpose().reshaped();  // time-major stacking
  const Eigen::VectorXd innovation = y - psi * mean_;
  Eigen::VectorXd mean = mean_ + psi_cov.transpose() * llt.solve(innovation);
  Eigen::MatrixXd cov = cov_ - psi_cov.transpose() * llt.solve(psi_cov);
  cov = 0.5 * (cov + cov.transpose());
  return ProMp(basis_, std::move(mean), std::move(cov), observation_variance_);
}

double ProMp::log_likelihood(const Eigen::VectorXd& phase, const Eigen::MatrixXd& path) const {
  if (path.rows() != phase.size() || path.cols() != basis_.dims()) {
    throw std::invalid_argument("path is " + size_str(path.rows(), path.cols()) + " at " +
                                std::to_string(phase.size()) + " phases, expected T x " +
                                std::to_string(basis_.dims()));
  }
  const Eigen::MatrixXd psi = basis_.block(phase);
  Eigen::MatrixXd c = psi * cov_ * psi.transpose();
  c.diagonal().array() += observation_variance_;
  const Eigen::VectorXd y = path.transpose().reshaped();
  return log_density(y - psi * mean_,
                     factor(c, "trajectory covariance (observation variance 0 with T D > K D?)"));
}

double ProMp::weight_log_likelihood(const Eigen::VectorXd& w) const {
  if (w.size() != mean_.size()) {
    throw std::invalid_argument("weight vector has " + std::to_string(w.size()) +
                                " entries, the distribution " + std::to_string(mean_.size()));
  }
  Eigen::LLT<Eigen::MatrixXd> llt(cov_);
  return log_density(w - mean_, llt);
}

}  // namespace cmpflow::primitives
