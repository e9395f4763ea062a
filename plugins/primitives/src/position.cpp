#include "cmpflow/primitives/position.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cmpflow::primitives {

namespace {
void check_phase(const Eigen::VectorXd& phase, const RbfBasis& basis) {
  if (phase.size() < basis.kernels()) {
    throw std::invalid_argument("fitting " + std::to_string(basis.kernels()) +
                                " kernels needs at least as many samples, got " +
                                std::to_string(phase.size()));
  }
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    if (!std::isfinite(phase(t)) || phase(t) < 0.0 || phase(t) > 1.0 ||
        (t > 0 && phase(t) < phase(t - 1))) {
      throw std::invalid_argument("phase must be non-decreasing within [0, 1]; sample " +
                                  std::to_string(t) + " is " + std::to_string(phase(t)));
    }
  }
}
}  // namespace

Eigen::MatrixXd stack_demos(const std::vector<Eigen::MatrixXd>& demos) {
  if (demos.empty()) return {};
  const Eigen::Index rows = demos[0].rows(), dims = demos[0].cols();
  Eigen::MatrixXd out(rows, dims * static_cast<Eigen::Index>(demos.size()));
  for (std::size_t n = 0; n < demos.size(); ++n) {
    if (demos[n].rows() != rows || demos[n].cols() != dims) {
      throw std::invalid_argument("demonstration " + std::to_string(n) + " is " +
                                  std::to_string(demos[n].rows()) + " x " +
                                  std::to_string(demos[n].cols()) + ", demonstration 0 is " +
                                  std::to_string(rows) + " x " + std::to_string(dims));
    }
    out.middleCols(static_cast<Eigen::Index>(n) * dims, dims) = demos[n];
  }
  return out;
}

PositionFit::PositionFit(const RbfBasis& basis, const Eigen::VectorXd& phase, double ridge)
    : basis_(basis), phase_(phase) {
  check_phase(phase, basis);
  if (!(ridge >= 0.0))
    throw std::invalid_argument("ridge must be >= 0, got " + std::to_string(ridge));
  const Eigen::MatrixXd phi = basis.values(phase);  // T x K
  Eigen::MatrixXd gram = phi.transpose() * phi;
  gram.diagonal().array() += ridge;
  projection_ = gram.llt().solve(phi.transpose());  // (Phi^T Phi + lambda I)^-1 Phi^T
}

Eigen::MatrixXd PositionFit::fit_stacked(const Eigen::MatrixXd& stacked) const {
  if (stacked.rows() != phase_.size() || stacked.cols() % basis_.dims() != 0) {
    throw std::invalid_argument("stacked demonstrations are " + std::to_string(stacked.rows()) +
                                " x " + std::to_string(stacked.cols()) + ", expected " +
                                std::to_string(phase_.size()) + " x (N * " +
                                std::to_string(basis_.dims()) + ")");
  }
  const Eigen::MatrixXd w = projection_ * stacked;  // K x (N D), column n D + d
  return w.reshaped(basis_.size(), stacked.cols() / basis_.dims());
}

Eigen::VectorXd PositionFit::fit(const Eigen::MatrixXd& positions) const {
  if (positions.rows() != phase_.size() || positions.cols() != basis_.dims()) {
    throw std::invalid_argument("trajectory is " + std::to_string(positions.rows()) + " x " +
                                std::to_string(positions.cols()) + ", expected " +
                                std::to_string(phase_.size()) + " x " +
                                std::to_string(basis_.dims()));
  }
  return (projection_ * positions).reshaped();
}

Eigen::MatrixXd retime_min_jerk(const Eigen::VectorXd& phase, const Eigen::MatrixXd& positions) {
  if (phase.size() != positions.rows() || phase.size() < 2) {
    throw std::invalid_argument("retime: " + std::to_string(phase.size()) + " phases for " +
                                std::to_string(positions.rows()) + " positions");
  }
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    if (!(phase(t) >= 0.0 && phase(t) <= 1.0) || (t > 0 && phase(t) < phase(t - 1))) {
      throw std::invalid_argument("phase must be non-decreasing within [0, 1]; sample " +
                                  std::to_string(t) + " is " + std::to_string(phase(t)));
    }
  }
  // Phases are mapped through m relative to the input's own phase range [s_0, s_T-1].
  const double first = phase(0), span = phase(phase.size() - 1) - phase(0);
  Eigen::MatrixXd out(positions.rows(), positions.cols());
  Eigen::Index j = 0;
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    const double x = span > 0.0 ? (phase(t) - first) / span : 0.0;
    const double m = first + span * min_jerk(x);
    while (j + 2 < phase.size() && phase(j + 1) < m) ++j;
    const double gap = phase(j + 1) - phase(j);
    const double a = gap > 0.0 ? std::clamp((m - phase(j)) / gap, 0.0, 1.0) : 0.0;
    out.row(t) = (1.0 - a) * positions.row(j) + a * positions.row(j + 1);
  }
  return out;
}

ReconstructionError path_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.rows() == 0) {
    throw std::invalid_argument("path_error: paths are " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + " and " + std::to_string(b.rows()) +
                                " x " + std::to_string(b.cols()));
  }
  const Eigen::VectorXd d = (a - b).rowwise().norm();
  return {d.maxCoeff(), std::sqrt(d.squaredNorm() / static_cast<double>(d.size()))};
}

}  // namespace cmpflow::primitives
