#include "cmpflow/primitives/derivative.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace cmpflow::primitives {

SmoothDerivative::SmoothDerivative(const Eigen::VectorXd& phase, int half_window, int degree) {
  const Eigen::Index n = phase.size();
  const Eigen::Index window = 2 * static_cast<Eigen::Index>(half_window) + 1;
  if (half_window < 1 || degree < 2 || degree > 2 * half_window) {
    throw std::invalid_argument("smooth derivative needs half_window >= 1 and degree in [2, " +
                                std::to_string(2 * half_window) + "], got half_window " +
                                std::to_string(half_window) + ", degree " + std::to_string(degree));
  }
  if (n < window) {
    throw std::invalid_argument("smooth derivative over a window of " + std::to_string(window) +
                                " samples needs at least that many, got " + std::to_string(n));
  }
  for (Eigen::Index t = 1; t < n; ++t) {
    if (!(phase(t) > phase(t - 1))) {
      throw std::invalid_argument("phase must be strictly increasing for derivatives; sample " +
                                  std::to_string(t) + " is not above sample " +
                                  std::to_string(t - 1));
    }
  }
  std::vector<Eigen::Triplet<double>> t1, t2;
  t1.reserve(static_cast<std::size_t>(n * window));
  t2.reserve(static_cast<std::size_t>(n * window));
  Eigen::MatrixXd vander(window, degree + 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index first = std::clamp<Eigen::Index>(i - half_window, 0, n - window);
    // Polynomial in (s - s_i), scaled by the window's span for conditioning.
    const double scale = phase(first + window - 1) - phase(first);
    for (Eigen::Index j = 0; j < window; ++j) {
      const double x = (phase(first + j) - phase(i)) / scale;
      double p = 1.0;
      for (int c = 0; c <= degree; ++c, p *= x) vander(j, c) = p;
    }
    // Coefficients c = pinv(V) y; derivative 1 = c_1 / scale, derivative 2 = 2 c_2 / scale^2.
    const Eigen::MatrixXd pinv =
        vander.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(window, window));
    for (Eigen::Index j = 0; j < window; ++j) {
      t1.emplace_back(i, first + j, pinv(1, j) / scale);
      t2.emplace_back(i, first + j, 2.0 * pinv(2, j) / (scale * scale));
    }
  }
  d1_.resize(n, n);
  d2_.resize(n, n);
  d1_.setFromTriplets(t1.begin(), t1.end());
  d2_.setFromTriplets(t2.begin(), t2.end());
}

}  // namespace cmpflow::primitives
