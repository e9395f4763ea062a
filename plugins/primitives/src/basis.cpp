#include "cmpflow/primitives/basis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cmpflow::primitives {

RbfBasis::RbfBasis(int kernels, double width, int dims)
    : kernels_(kernels), width_(width), dims_(dims), sigma_(0.0) {
  if (kernels < 2) {
    throw std::invalid_argument("RBF basis needs at least 2 kernels, got " +
                                std::to_string(kernels));
  }
  if (!(width > 0.0) || !std::isfinite(width)) {
    throw std::invalid_argument("RBF width must be positive and finite, got " +
                                std::to_string(width));
  }
  if (dims < 1)
    throw std::invalid_argument("RBF basis needs dims >= 1, got " + std::to_string(dims));
  sigma_ = width / (kernels - 1);
}

// The exponents are shifted by their maximum before exp(): the normalisation cancels the shift,
// and no s can underflow every kernel.
void RbfBasis::values_at(double s, double* phi) const {
  const double inv = 1.0 / (2.0 * sigma_ * sigma_);
  double emax = -INFINITY;
  for (int k = 0; k < kernels_; ++k) {
    const double d = s - centre(k);
    phi[k] = -d * d * inv;
    emax = std::max(emax, phi[k]);
  }
  double sum = 0.0;
  for (int k = 0; k < kernels_; ++k) {
    phi[k] = std::exp(phi[k] - emax);
    sum += phi[k];
  }
  for (int k = 0; k < kernels_; ++k) phi[k] /= sum;
}

void RbfBasis::values_and_derivatives_at(double s, double* phi, double* dphi) const {
  values_at(s, phi);
  const double inv_var = 1.0 / (sigma_ * sigma_);
  double mean_beta = 0.0;
  for (int k = 0; k < kernels_; ++k) mean_beta += phi[k] * (-(s - centre(k)) * inv_var);
  for (int k = 0; k < kernels_; ++k) dphi[k] = phi[k] * (-(s - centre(k)) * inv_var - mean_beta);
}

Eigen::MatrixXd RbfBasis::values(const Eigen::VectorXd& phase) const {
  // Row-major scratch so that each sample's K values are contiguous.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(phase.size(),
                                                                             kernels_);
  for (Eigen::Index t = 0; t < phase.size(); ++t) values_at(phase(t), out.row(t).data());
  return out;
}

Eigen::MatrixXd RbfBasis::derivatives(const Eigen::VectorXd& phase) const {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> phi(phase.size(),
                                                                             kernels_),
      dphi(phase.size(), kernels_);
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    values_and_derivatives_at(phase(t), phi.row(t).data(), dphi.row(t).data());
  }
  return dphi;
}

Eigen::MatrixXd RbfBasis::block(const Eigen::VectorXd& phase) const {
  const Eigen::MatrixXd phi = values(phase);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(phase.size() * dims_, size());
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    for (int d = 0; d < dims_; ++d) {
      out.block(t * dims_ + d, static_cast<Eigen::Index>(d) * kernels_, 1, kernels_) = phi.row(t);
    }
  }
  return out;
}

namespace {
void check_weights(const RbfBasis& basis, const Eigen::VectorXd& w) {
  if (w.size() != basis.size()) {
    throw std::invalid_argument("weight vector has " + std::to_string(w.size()) +
                                " entries, the basis expects " + std::to_string(basis.kernels()) +
                                " kernels x " + std::to_string(basis.dims()) +
                                " dims = " + std::to_string(basis.size()));
  }
}
}  // namespace

Eigen::MatrixXd RbfBasis::evaluate(const Eigen::VectorXd& w, const Eigen::VectorXd& phase) const {
  check_weights(*this, w);
  const Eigen::Map<const Eigen::MatrixXd> wm(w.data(), kernels_, dims_);
  return values(phase) * wm;
}

Eigen::MatrixXd RbfBasis::evaluate_derivative(const Eigen::VectorXd& w,
                                              const Eigen::VectorXd& phase) const {
  check_weights(*this, w);
  const Eigen::Map<const Eigen::MatrixXd> wm(w.data(), kernels_, dims_);
  return derivatives(phase) * wm;
}

Eigen::VectorXd RbfBasis::uniform_phase(Eigen::Index samples) {
  if (samples < 2) return Eigen::VectorXd::Zero(std::max<Eigen::Index>(samples, 0));
  return Eigen::VectorXd::LinSpaced(samples, 0.0, 1.0);
}

}  // namespace cmpflow::primitives
