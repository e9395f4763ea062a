// Smooth numerical derivatives of sampled signals, as linear operators: at each sample, a
// least-squares polynomial of degree `degree` over the `2 half_window + 1` nearest samples
// (shifted inside at the ends) is differentiated at that sample — a Savitzky-Golay filter that
// also works for non-uniform phase samples. Exact for polynomials up to `degree`.
//
// Built once per phase vector; first() and second() are sparse T x T matrices, so derivatives
// of a whole batch of signals (the columns of a T x M matrix) are one sparse product.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace cmpflow::primitives {

class SmoothDerivative {
 public:
  // Throws std::invalid_argument if phase is not strictly increasing or has fewer than
  // 2 half_window + 1 samples, or degree is not in [2, 2 half_window].
  SmoothDerivative(const Eigen::VectorXd& phase, int half_window = 3, int degree = 3);

  const Eigen::SparseMatrix<double, Eigen::RowMajor>& first() const { return d1_; }
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& second() const { return d2_; }

 private:
  Eigen::SparseMatrix<double, Eigen::RowMajor> d1_, d2_;
};

}  // namespace cmpflow::primitives
