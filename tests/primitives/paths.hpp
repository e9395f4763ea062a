// Small smooth 3-D test paths about 1 m long, made by the tests themselves.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace cmpflow::primitives::testing {

// Minimum-jerk time law: 0 -> 1 with zero velocity and acceleration at both ends.
inline double min_jerk(double s) { return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s); }

// Straight minimum-jerk path from a to b.
inline Eigen::MatrixXd min_jerk_path(const Eigen::VectorXd& phase, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) {
  Eigen::MatrixXd p(phase.size(), 3);
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    p.row(t) = (a + (b - a) * min_jerk(phase(t))).transpose();
  }
  return p;
}

// A curved approach, 1 m from start to end, with sideways and vertical bumps (sums of sines of
// the minimum-jerk phase, so the path starts and ends at rest).
inline Eigen::MatrixXd curved_path(const Eigen::VectorXd& phase, double side = 0.15,
                                   double lift = 0.1, double wiggle = 0.03) {
  const Eigen::Vector3d a(0.6, 0.2, 0.3), b(0.6 + 0.8, 0.2 + 0.6, 0.3 - 0.0);
  Eigen::MatrixXd p(phase.size(), 3);
  const double pi = std::numbers::pi;
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    const double m = min_jerk(phase(t));
    Eigen::Vector3d x = a + (b - a) * m;
    x.x() += -0.6 * side * std::sin(pi * m) + wiggle * std::sin(3 * pi * m);
    x.y() += 0.8 * side * std::sin(pi * m);
    x.z() += lift * std::sin(pi * m) + wiggle * std::sin(2 * pi * m);
    p.row(t) = x.transpose();
  }
  return p;
}

// Sum of sines (not at rest at the ends), about 1 m end to end.
inline Eigen::MatrixXd sines_path(const Eigen::VectorXd& phase) {
  Eigen::MatrixXd p(phase.size(), 3);
  const double pi = std::numbers::pi;
  for (Eigen::Index t = 0; t < phase.size(); ++t) {
    const double s = phase(t);
    p(t, 0) = 0.7 * s + 0.05 * std::sin(2 * pi * s) + 0.02 * std::cos(3 * pi * s);
    p(t, 1) = 0.7 * s + 0.08 * std::sin(pi * s) - 0.03 * std::sin(4 * pi * s);
    p(t, 2) = 0.2 * std::sin(pi * s) + 0.04 * std::cos(2 * pi * s);
  }
  return p;
}

}  // namespace cmpflow::primitives::testing
