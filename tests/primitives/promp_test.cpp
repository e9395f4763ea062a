#include "cmpflow/primitives/promp.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmpflow/primitives/position.hpp"
#include "paths.hpp"

namespace cmpflow::primitives {
namespace {

// A ProMP fitted to 60 varied curved demonstrations.
ProMp make_promp(const RbfBasis& basis, const Eigen::VectorXd& phase) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::MatrixXd> demos;
  for (int n = 0; n < 60; ++n) {
    demos.push_back(testing::curved_path(phase, 0.15 * u(rng), 0.1 + 0.05 * u(rng), 0.03 * u(rng)));
  }
  const PositionFit fit(basis, phase);
  return ProMp::fit(basis, fit.fit_stacked(stack_demos(demos)), 1e-8, 1e-6);
}

// log N(x; m, C) written out with an explicit inverse and determinant (the reference).
double direct_log_normal(const Eigen::VectorXd& x, const Eigen::VectorXd& m,
                         const Eigen::MatrixXd& c) {
  const Eigen::VectorXd r = x - m;
  const double quad = r.dot(c.inverse() * r);
  return -0.5 * quad - 0.5 * std::log(c.determinant()) -
         0.5 * static_cast<double>(x.size()) * std::log(2.0 * std::numbers::pi);
}

TEST(ProMp, ConditionedMeanPassesThroughTheViaPointAndVarianceShrinks) {
  const RbfBasis basis(15, 1.5, 3);
  const Eigen::VectorXd phase = RbfBasis::uniform_phase(100);
  const ProMp prior = make_promp(basis, phase);
  Eigen::VectorXd s_via(1);
  s_via << 0.4;
  const Eigen::MatrixXd prior_mean = prior.trajectory_mean(s_via);
  const Eigen::MatrixXd prior_std = prior.trajectory_std(s_via);
  // A via-point on a path of the demonstrations' family (so inside the prior's support: the
  // family is linear in its three parameters) but beyond the range they were drawn from.
  const Eigen::MatrixXd via = testing::curved_path(s_via, 0.25, 0.17, -0.05);
  const double sigma = 1e-3;
  const ProMp post = prior.condition(s_via, via, sigma * sigma);
  const Eigen::MatrixXd post_mean = post.trajectory_mean(s_via);
  const Eigen::MatrixXd post_std = post.trajectory_std(s_via);
  // A tighter via-point pulls the mean closer (the prior is 3 sigma away in dim 0).
  const ProMp tight = prior.condition(s_via, via, 1e-8);
  for (int d = 0; d < 3; ++d) {
    EXPECT_LT(std::abs(post_mean(0, d) - via(0, d)), post_std(0, d)) << "dim " << d;
    EXPECT_LT(std::abs(tight.trajectory_mean(s_via)(0, d) - via(0, d)), 1e-4) << "dim " << d;
    EXPECT_LT(post_std(0, d), 0.1 * prior_std(0, d)) << "dim " << d;
  }
  EXPECT_GT(std::abs(prior_mean(0, 0) - via(0, 0)), 2.5 * prior_std(0, 0));
  // The posterior is still a proper distribution, and no less certain anywhere.
  const Eigen::MatrixXd all_prior = prior.trajectory_std(phase),
                        all_post = post.trajectory_std(phase);
  EXPECT_TRUE(((all_post.array() - all_prior.array()) <= 1e-12).all());
  EXPECT_NO_THROW(post.weight_log_likelihood(post.mean()));
}

TEST(ProMp, ConditioningOnSeveralPointsAtOnceEqualsOneAfterAnother) {
  const RbfBasis basis(10, 1.5, 3);
  const Eigen::VectorXd phase = RbfBasis::uniform_phase(50);
  const ProMp prior = make_promp(basis, phase);
  Eigen::VectorXd s(2);
  s << 0.3, 1.0;
  Eigen::MatrixXd pts(2, 3);
  pts << 0.7, 0.4, 0.45, 1.4, 0.8, 0.3;
  const ProMp both = prior.condition(s, pts, 1e-6);
  const ProMp seq = prior.condition(s.head(1), pts.topRows(1), 1e-6)
                        .condition(s.tail(1), pts.bottomRows(1), 1e-6);
  EXPECT_LT((both.mean() - seq.mean()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((both.cov() - seq.cov()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(ProMp, TrajectoryLikelihoodEqualsDirectMultivariateNormal) {
  const RbfBasis basis(8, 1.5, 3);
  const Eigen::VectorXd phase = RbfBasis::uniform_phase(12);
  const ProMp promp = make_promp(basis, phase);
  const Eigen::MatrixXd path = testing::curved_path(phase, 0.05, 0.12, 0.01);
  // Reference: stack the path time-major and evaluate N(Psi mu, Psi Sigma Psi^T + s2 I) directly.
  const Eigen::MatrixXd psi = basis.block(phase);
  Eigen::MatrixXd c = psi * promp.cov() * psi.transpose();
  c.diagonal().array() += promp.observation_variance();
  Eigen::VectorXd y(36);
  for (int t = 0; t < 12; ++t) {
    for (int d = 0; d < 3; ++d) y(t * 3 + d) = path(t, d);
  }
  const double direct = direct_log_normal(y, psi * promp.mean(), c);
  EXPECT_NEAR(promp.log_likelihood(phase, path), direct, 1e-6 * std::abs(direct));
  EXPECT_LT((promp.trajectory_cov(phase) - c).cwiseAbs().maxCoeff(), 1e-15);
  // Weight space too.
  const Eigen::VectorXd w = promp.mean() + 0.01 * Eigen::VectorXd::Ones(basis.size());
  EXPECT_NEAR(promp.weight_log_likelihood(w), direct_log_normal(w, promp.mean(), promp.cov()),
              1e-6 * std::abs(promp.weight_log_likelihood(w)));
  // A path far from the demonstrations is less likely.
  EXPECT_LT(promp.log_likelihood(phase, path.array() + 0.05),
            promp.log_likelihood(phase, path) - 10.0);
}

TEST(ProMp, SamplesHaveTheDistributionsMoments) {
  const RbfBasis basis(4, 1.5, 2);
  Eigen::VectorXd mean = Eigen::VectorXd::LinSpaced(8, -1.0, 1.0);
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(8, 8);
  const Eigen::MatrixXd cov = a * a.transpose() + 0.1 * Eigen::MatrixXd::Identity(8, 8);
  const ProMp promp(basis, mean, cov);
  std::mt19937_64 rng(5);
  const Eigen::MatrixXd w = promp.sample(rng, 40000);
  const ProMp refit = ProMp::fit(basis, w, 0.0);
  EXPECT_LT((refit.mean() - mean).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_LT((refit.cov() - cov).cwiseAbs().maxCoeff() / cov.cwiseAbs().maxCoeff(), 0.03);
}

TEST(ProMp, BadInputsNameTheSizes) {
  const RbfBasis basis(5, 1.5, 2);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(
      message([&] { ProMp(basis, Eigen::VectorXd::Zero(9), Eigen::MatrixXd::Identity(10, 10)); }),
      "weight distribution has a mean of 9 entries and a covariance of 10 x 10, the basis "
      "expects 10");
  EXPECT_EQ(
      message([&] { ProMp(basis, Eigen::VectorXd::Zero(10), -Eigen::MatrixXd::Identity(10, 10)); }),
      "weight covariance is not positive definite (10 x 10)");
  const ProMp promp(basis, Eigen::VectorXd::Zero(10), Eigen::MatrixXd::Identity(10, 10));
  Eigen::VectorXd s(1);
  s << 0.5;
  EXPECT_EQ(message([&] { promp.condition(s, Eigen::MatrixXd::Zero(1, 3), 1e-6); }),
            "via-points are 1 x 3 at 1 phases, expected m x 2 at m >= 1 phases");
  EXPECT_EQ(message([&] { ProMp::fit(basis, Eigen::MatrixXd::Zero(8, 4)); }),
            "fitting a weight distribution needs (10 x N) weights, N >= 1; got 8 x 4");
}

}  // namespace
}  // namespace cmpflow::primitives
