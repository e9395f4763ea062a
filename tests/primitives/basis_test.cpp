#include "cmpflow/primitives/basis.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace cmpflow::primitives {
namespace {

TEST(RbfBasis, PartitionOfUnityAndCentres) {
  const RbfBasis basis(15, 1.0, 3);
  EXPECT_EQ(basis.size(), 45);
  EXPECT_DOUBLE_EQ(basis.centre(0), 0.0);
  EXPECT_DOUBLE_EQ(basis.centre(14), 1.0);
  EXPECT_NEAR(basis.sigma(), 1.0 / 14, 1e-15);
  const Eigen::VectorXd s = RbfBasis::uniform_phase(101);
  const Eigen::MatrixXd phi = basis.values(s);
  ASSERT_EQ(phi.rows(), 101);
  ASSERT_EQ(phi.cols(), 15);
  EXPECT_LT((phi.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  EXPECT_GE(phi.minCoeff(), 0.0);
  // Each kernel peaks at its centre: at s = c_k, phi_k is the largest entry.
  for (int k = 0; k < 15; ++k) {
    Eigen::VectorXd at(1);
    at << basis.centre(k);
    Eigen::Index arg;
    basis.values(at).row(0).maxCoeff(&arg);
    EXPECT_EQ(arg, k);
  }
}

TEST(RbfBasis, DerivativeMatchesFiniteDifference) {
  const RbfBasis basis(10, 0.7);
  Eigen::VectorXd s(5), sp(5), sm(5);
  s << 0.0, 0.13, 0.5, 0.77, 1.0;
  const double h = 1e-6;
  sp = s.array() + h;
  sm = s.array() - h;
  const Eigen::MatrixXd fd = (basis.values(sp) - basis.values(sm)) / (2 * h);
  const Eigen::MatrixXd d = basis.derivatives(s);
  EXPECT_LT((fd - d).cwiseAbs().maxCoeff(), 1e-6);
  // Partition of unity: derivatives sum to zero.
  EXPECT_LT(d.rowwise().sum().cwiseAbs().maxCoeff(), 1e-10);
}

TEST(RbfBasis, BlockDiagonalLayoutMatchesEvaluate) {
  const RbfBasis basis(6, 1.0, 3);
  const Eigen::VectorXd s = RbfBasis::uniform_phase(7);
  Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(18, -1.0, 2.0);
  const Eigen::MatrixXd tau = basis.evaluate(w, s);    // 7 x 3
  const Eigen::VectorXd stacked = basis.block(s) * w;  // time-major
  for (Eigen::Index t = 0; t < 7; ++t) {
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(stacked(t * 3 + d), tau(t, d), 1e-14);
  }
  // Dimension d only depends on w[d K .. d K + K).
  Eigen::VectorXd w2 = w;
  for (int i = 6; i < 12; ++i) w2(i) = 0.0;  // (segment().setZero() trips GCC 12 -Warray-bounds)
  const Eigen::MatrixXd tau2 = basis.evaluate(w2, s);
  EXPECT_LT((tau2.col(0) - tau.col(0)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT(tau2.col(1).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(RbfBasis, NoUnderflowForNarrowKernels) {
  const RbfBasis basis(50, 0.05);
  Eigen::VectorXd s(3);
  s << 0.0101, 0.5, 0.99;
  const Eigen::MatrixXd phi = basis.values(s);
  EXPECT_TRUE(phi.allFinite());
  EXPECT_LT((phi.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(RbfBasis, BadArgumentsNameTheValue) {
  auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(message([] { RbfBasis(1, 1.0); }), "RBF basis needs at least 2 kernels, got 1");
  EXPECT_NE(message([] { RbfBasis(5, 0.0); }).find("width must be positive"), std::string::npos);
  EXPECT_NE(message([] { RbfBasis(5, 1.0, 0); }).find("dims >= 1, got 0"), std::string::npos);
  const RbfBasis basis(5, 1.0, 2);
  EXPECT_NE(message([&] {
              basis.evaluate(Eigen::VectorXd::Zero(7), RbfBasis::uniform_phase(3));
            }).find("weight vector has 7 entries, the basis expects 5 kernels x 2 dims = 10"),
            std::string::npos);
}

}  // namespace
}  // namespace cmpflow::primitives
