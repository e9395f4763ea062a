#include "cmpflow/primitives/position.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmpflow/primitives/derivative.hpp"
#include "paths.hpp"

namespace cmpflow::primitives {
namespace {

using testing::curved_path;
using testing::min_jerk_path;
using testing::sines_path;

double fit_error(int kernels, const Eigen::MatrixXd& path, double width = 1.5) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(path.rows());
  const RbfBasis basis(kernels, width, 3);
  const PositionFit fit(basis, s);
  return path_error(basis.evaluate(fit.fit(path), s), path).max;
}

TEST(PositionFit, ReconstructsOneMetrePathsBelowOneMillimetre) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(100);
  const std::vector<Eigen::MatrixXd> paths = {min_jerk_path(s, {0.5, -0.1, 0.3}, {1.2, 0.6, 0.05}),
                                              curved_path(s), sines_path(s)};
  for (const auto& p : paths) {
    const double length = (p.row(p.rows() - 1) - p.row(0)).norm();
    EXPECT_GT(length, 0.95);
    EXPECT_LT(fit_error(15, p), 1e-3) << "path of length " << length;
  }
}

TEST(PositionFit, ErrorFallsAsKernelsGrow) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(100);
  const Eigen::MatrixXd p = curved_path(s, 0.2, 0.15, 0.05);
  double previous = 1e9;
  for (int k : {5, 8, 11, 15, 20}) {
    const double e = fit_error(k, p);
    EXPECT_LT(e, 0.7 * previous) << k << " kernels";
    previous = e;
  }
}

TEST(PositionFit, BatchEqualsOneByOne) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(100);
  std::vector<Eigen::MatrixXd> demos;
  for (int n = 0; n < 7; ++n) demos.push_back(curved_path(s, 0.05 * n - 0.15, 0.02 * n, 0.01 * n));
  const RbfBasis basis(15, 1.0, 3);
  const PositionFit fit(basis, s);
  const Eigen::MatrixXd w = fit.fit_stacked(stack_demos(demos));
  ASSERT_EQ(w.rows(), 45);
  ASSERT_EQ(w.cols(), 7);
  for (int n = 0; n < 7; ++n) {
    EXPECT_LT((w.col(n) - fit.fit(demos[n])).cwiseAbs().maxCoeff(), 1e-12);
  }
  // And the per-demo fit is the ridge normal equations' solution.
  const Eigen::MatrixXd phi = basis.values(s);
  Eigen::MatrixXd gram = phi.transpose() * phi;
  gram.diagonal().array() += 1e-6;
  const Eigen::VectorXd w0 = gram.ldlt().solve(phi.transpose() * demos[3].col(1));
  EXPECT_LT((w.col(3).segment(15, 15) - w0).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PositionFit, BadInputsSayWhatAndSizes) {
  const RbfBasis basis(15, 1.0, 3);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(message([&] { PositionFit(basis, RbfBasis::uniform_phase(10)); }),
            "fitting 15 kernels needs at least as many samples, got 10");
  Eigen::VectorXd bad = RbfBasis::uniform_phase(20);
  bad(5) = 0.9;
  EXPECT_NE(message([&] { PositionFit(basis, bad); }).find("sample 6"), std::string::npos);
  const PositionFit fit(basis, RbfBasis::uniform_phase(20));
  EXPECT_EQ(message([&] { fit.fit(Eigen::MatrixXd::Zero(20, 2)); }),
            "trajectory is 20 x 2, expected 20 x 3");
  EXPECT_EQ(message([&] {
              stack_demos({Eigen::MatrixXd::Zero(20, 3), Eigen::MatrixXd::Zero(19, 3)});
            }),
            "demonstration 1 is 19 x 3, demonstration 0 is 20 x 3");
}

TEST(SmoothDerivative, ExactForCubicsAndAccurateForSines) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(100);
  const SmoothDerivative d(s);
  const Eigen::VectorXd y = (s.array().cube() - 2 * s.array().square() + 0.5).matrix();
  const Eigen::VectorXd d1 = d.first() * y, d2 = d.second() * y;
  const Eigen::VectorXd e1 = (3 * s.array().square() - 4 * s.array()).matrix();
  const Eigen::VectorXd e2 = (6 * s.array() - 4).matrix();
  EXPECT_LT((d1 - e1).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((d2 - e2).cwiseAbs().maxCoeff(), 1e-7);
  const Eigen::VectorXd sine = (3.0 * s.array()).sin().matrix();
  const Eigen::VectorXd sd2 = d.second() * sine;
  EXPECT_LT((sd2 + 9.0 * sine).cwiseAbs().maxCoeff(), 1e-2);
}

}  // namespace
}  // namespace cmpflow::primitives
