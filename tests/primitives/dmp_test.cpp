#include "cmpflow/primitives/dmp.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "cmpflow/primitives/position.hpp"
#include "paths.hpp"

// Counting global allocator: the stepper's loop must not allocate.
namespace {
std::atomic<long> g_allocations{0};
}
// GCC 12 sees the malloc/free pair through the replaced operators and warns wrongly.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace cmpflow::primitives {
namespace {

using testing::curved_path;

constexpr int kKernels = 15;
constexpr double kWidth = 1.5;

struct Demo {
  Eigen::VectorXd phase = RbfBasis::uniform_phase(100);
  Eigen::MatrixXd path = curved_path(phase);
  RbfBasis basis{kKernels, kWidth, 3};
  Eigen::VectorXd start() const { return path.row(0).transpose(); }
  Eigen::VectorXd goal() const { return path.row(path.rows() - 1).transpose(); }
  Dmp dmp() const { return Dmp(basis, ForceFit(basis, phase).fit(path)); }
};

// Options whose control steps land on the demonstration's phase samples (99 intervals).
RolloutOptions on_demo_grid(double duration = 0.99) {
  RolloutOptions o;
  o.duration = duration;
  o.dt = duration / 99.0;
  return o;
}

TEST(ForceFit, FitThenIntegrateReproducesTheDemonstration) {
  const Demo demo;
  const Rollout r = demo.dmp().rollout(demo.start(), demo.goal(), on_demo_grid());
  ASSERT_GE(r.position.rows(), 100);
  const double err = path_error(r.position.topRows(100), demo.path).max;
  EXPECT_LT(err, 5e-3);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.position.bottomRows(1).transpose() - demo.goal()).norm(), 1e-3);
}

TEST(ForceFit, BatchEqualsOneByOneAndTargetIsEq9) {
  const Demo demo;
  const ForceFit fit(demo.basis, demo.phase);
  std::vector<Eigen::MatrixXd> demos = {demo.path, curved_path(demo.phase, -0.1, 0.05, 0.0)};
  const Eigen::MatrixXd w = fit.fit_stacked(stack_demos(demos));
  EXPECT_LT((w.col(1) - fit.fit(demos[1])).cwiseAbs().maxCoeff(), 1e-10);
  // Gated basis times w approximates f_target = x'' - K (g - x) + B x' in least squares.
  const Eigen::MatrixXd target = fit.forcing_target(demo.path);
  Eigen::MatrixXd phi = demo.basis.values(demo.phase);
  for (Eigen::Index t = 0; t < phi.rows(); ++t) phi.row(t) *= gate(demo.phase(t));
  const Eigen::MatrixXd f = phi * w.col(0).reshaped(kKernels, 3);
  EXPECT_LT((f - target).norm() / target.norm(), 0.02);
  // At rest at the goal, the target vanishes.
  EXPECT_LT(target.bottomRows(1).norm(), 1e-3 * target.norm());
}

// The minimum-jerk reference (dmp.hpp, DmpGains::min_jerk_reference): zero weights go along the
// straight line from the start to any goal and end there; a straight minimum-jerk demonstration
// needs almost no forcing, while without the reference (eq. 4 as written) its forcing holds its
// whole displacement; and a curved demonstration fitted with the reference is reproduced.
TEST(ForceFit, MinJerkReferenceCarriesTheStraightLine) {
  const Demo demo;
  const DmpGains with{64.0, 24.0, true};
  const Eigen::VectorXd g2 = demo.goal() + Eigen::Vector3d(0.10, -0.08, 0.07);
  const Dmp zero(demo.basis, Eigen::VectorXd::Zero(demo.basis.size()), with);
  const Rollout z = zero.rollout(demo.start(), g2, on_demo_grid());
  const Eigen::Vector3d a = demo.start(), d = (g2 - a).normalized();
  double off_line = 0.0;
  for (Eigen::Index t = 0; t < z.position.rows(); ++t) {
    const Eigen::Vector3d p = z.position.row(t).transpose() - a;
    off_line = std::max(off_line, (p - p.dot(d) * d).norm());
  }
  EXPECT_LT(off_line, 1e-9);
  EXPECT_TRUE(z.converged);
  EXPECT_LT((z.position.bottomRows(1).transpose() - g2).norm(), 1e-3);

  Eigen::MatrixXd line(100, 3);
  for (int t = 0; t < 100; ++t) {
    const double u = demo.phase(t), m = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    line.row(t) = (a + m * (g2 - a)).transpose();
  }
  const Eigen::MatrixXd with_ref = ForceFit(demo.basis, demo.phase, with).forcing_target(line);
  const Eigen::MatrixXd without = ForceFit(demo.basis, demo.phase).forcing_target(line);
  EXPECT_LT(with_ref.rowwise().norm().maxCoeff(), 0.05 * without.rowwise().norm().maxCoeff());

  const ForceFit fit(demo.basis, demo.phase, with);
  const Dmp dmp(demo.basis, fit.fit(demo.path), with);
  const Rollout r = dmp.rollout(demo.start(), demo.goal(), on_demo_grid());
  ASSERT_GE(r.position.rows(), 100);
  EXPECT_LT(path_error(r.position.topRows(100), demo.path).max, 5e-3);
  EXPECT_LT((r.position.bottomRows(1).transpose() - demo.goal()).norm(), 1e-3);
}

// Demonstrations sampled at constant speed (the scene's planner resamples by arc length) do not
// start at rest; a DMP does. Re-timed rest-to-rest along the same path, they are reproduced.
TEST(ForceFit, ConstantSpeedDemonstrationsNeedARestToRestTimeLaw) {
  const Eigen::VectorXd s = RbfBasis::uniform_phase(100);
  Eigen::MatrixXd path(100, 3);
  for (int t = 0; t < 100; ++t) {
    const double u = s(t), b = std::sin(std::numbers::pi * u);
    path.row(t) << 0.6 + 0.8 * u - 0.1 * b, 0.2 + 0.6 * u + 0.12 * b, 0.3 - 0.2 * u + 0.05 * b;
  }
  const RbfBasis basis(kKernels, kWidth, 3);
  const Eigen::VectorXd x0 = path.row(0).transpose(), g = path.row(99).transpose();
  auto rollout_error = [&](const Eigen::MatrixXd& demo) {
    const Dmp dmp(basis, ForceFit(basis, s).fit(demo));
    return path_error(dmp.rollout(x0, g, on_demo_grid()).position.topRows(100), demo).max;
  };
  EXPECT_GT(rollout_error(path), 0.01);  // measured: 37 mm
  const Eigen::MatrixXd retimed = retime_min_jerk(s, path);
  EXPECT_LT(rollout_error(retimed), 1e-3);
  // Same end points, same point at s = 0.5 (m(0.5) = 0.5), at rest at both ends.
  EXPECT_EQ(retimed.row(0), path.row(0));
  EXPECT_EQ(retimed.row(99), path.row(99));
  EXPECT_LT((retimed.row(1) - retimed.row(0)).norm(), 1e-4);
  EXPECT_LT((retimed.row(99) - retimed.row(98)).norm(), 1e-4);
  EXPECT_GT((path.row(1) - path.row(0)).norm(), 1e-2);
}

TEST(Dmp, TableMatchesExactForcing) {
  const Demo demo;
  const Dmp dmp = demo.dmp();
  double worst = 0.0, scale = 0.0;
  for (int i = 0; i <= 9973; ++i) {
    const double s = i / 9973.0;
    double a[3], b[3];
    dmp.forcing(s, a);
    dmp.forcing_exact(s, b);
    for (int d = 0; d < 3; ++d) {
      worst = std::max(worst, std::abs(a[d] - b[d]));
      scale = std::max(scale, std::abs(b[d]));
    }
  }
  EXPECT_GT(scale, 1.0);
  EXPECT_LT(worst / scale, 1e-7);
}

TEST(Dmp, SameWeightsSamePathForAnyDuration) {
  const Demo demo;
  const Dmp dmp = demo.dmp();
  const Rollout slow = dmp.rollout(demo.start(), demo.goal(), on_demo_grid(4.0));
  const Rollout fast = dmp.rollout(demo.start(), demo.goal(), on_demo_grid(0.5));
  EXPECT_LT(path_error(slow.position.topRows(100), fast.position.topRows(100)).max, 1e-9);
  // Real-time velocities scale with 1 / duration.
  EXPECT_NEAR(fast.velocity.row(50).norm(), 8.0 * slow.velocity.row(50).norm(), 1e-9);
}

TEST(Dmp, Rk4ConvergesAndEulerIsClose) {
  const Demo demo;
  const Dmp dmp = demo.dmp();
  RolloutOptions o = on_demo_grid();
  const Rollout rk4 = dmp.rollout(demo.start(), demo.goal(), o);
  o.substeps = 100;
  const Rollout fine = dmp.rollout(demo.start(), demo.goal(), o);
  o.substeps = 10;
  o.integrator = Integrator::kSemiImplicitEuler;
  const Rollout euler = dmp.rollout(demo.start(), demo.goal(), o);
  EXPECT_LT(path_error(rk4.position.topRows(100), fine.position.topRows(100)).max, 1e-8);
  const double e = path_error(euler.position.topRows(100), fine.position.topRows(100)).max;
  EXPECT_LT(e, 2e-3);
  EXPECT_GT(e, 1e-7);  // a first-order method: visibly less exact than RK4
}

TEST(Dmp, RandomWeightsOfAnyMagnitudeEndAtTheGoal) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  const RbfBasis basis(kKernels, kWidth, 3);
  for (double magnitude : {1.0, 100.0, 1e4}) {
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd w(basis.size()), x0(3), g(3);
      for (auto& v : w) v = magnitude * normal(rng);
      for (auto& v : x0) v = normal(rng);
      for (auto& v : g) v = normal(rng);
      const Rollout r = Dmp(basis, w).rollout(x0, g, RolloutOptions{});
      EXPECT_TRUE(r.converged) << "magnitude " << magnitude;
      EXPECT_LT((r.position.bottomRows(1).transpose() - g).norm(), 1e-3) << magnitude;
      // The forcing really moved the path away from the straight line (the test is not trivial).
      EXPECT_GT((r.position - (x0.transpose()).replicate(r.position.rows(), 1))
                    .rowwise()
                    .norm()
                    .maxCoeff(),
                1e-3 * magnitude);
    }
  }
}

TEST(DmpStepper, GoalMovedMidRunConvergesToTheNewGoal) {
  const Demo demo;
  const Dmp dmp = demo.dmp();
  DmpStepper stepper(dmp, demo.start(), demo.goal(), 1.0);
  const Eigen::VectorXd new_goal = demo.goal() + Eigen::Vector3d(-0.2, 0.15, 0.05);
  int steps = 0;
  while (stepper.phase_time() < 6.0) {
    if (steps == 50) stepper.set_goal(new_goal);
    stepper.step(0.01);
    ++steps;
    if (stepper.phase_time() >= 1.0 && stepper.distance_to_goal() < 1e-3) break;
  }
  EXPECT_LT((stepper.position() - new_goal).norm(), 1e-3);
  EXPECT_GT((stepper.position() - demo.goal()).norm(), 0.2);
}

TEST(DmpStepper, KickedBy10cmAtHalfPhaseRecoversTheDemonstrationsShape) {
  const Demo demo;
  const Dmp dmp = demo.dmp();
  const Rollout nominal = dmp.rollout(demo.start(), demo.goal(), on_demo_grid(1.0));
  DmpStepper stepper(dmp, demo.start(), demo.goal(), 1.0);
  const Eigen::Vector3d kick(0.0, 0.0, 0.10);
  double dev_after_kick = 0.0, dev_at_end = 0.0;
  for (int i = 1; i < 100; ++i) {
    stepper.step(1.0 / 99.0);
    if (i == 50) {
      stepper.set_position(stepper.position() + kick);
      dev_after_kick = (stepper.position() - nominal.position.row(i).transpose()).norm();
    }
    if (i == 99) dev_at_end = (stepper.position() - nominal.position.row(i).transpose()).norm();
  }
  EXPECT_NEAR(dev_after_kick, 0.1, 1e-9);
  // The deviation decays like the unforced system's slow mode, e^{-3.06 du} for K 64, B 24:
  // about 0.1 * 0.22 at s = 1 (and the kick was not along the path, so it cannot hide).
  EXPECT_LT(dev_at_end, 0.03);
  while (stepper.phase_time() < 6.0 && stepper.distance_to_goal() > 1e-3) stepper.step(0.01);
  EXPECT_LT(stepper.distance_to_goal(), 1e-3);
}

TEST(DmpStepper, StepAllocatesNothing) {
  const Demo demo;
  const Dmp dmp = demo.dmp();
  for (Integrator method : {Integrator::kRk4, Integrator::kSemiImplicitEuler}) {
    DmpStepper stepper(dmp, demo.start(), demo.goal(), 2.0, 10, method);
    Eigen::VectorXd measured = demo.start(), v(3);
    const long before = g_allocations.load();
    for (int i = 0; i < 300; ++i) {
      if (i == 100) stepper.set_position(measured);
      if (i == 150) stepper.set_goal(measured);
      stepper.step(0.01);
      stepper.velocity(v);
    }
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

TEST(Dmp, BadInputsNameTheSizes) {
  const RbfBasis basis(kKernels, kWidth, 3);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_EQ(message([&] { Dmp(basis, Eigen::VectorXd::Zero(30)); }),
            "weight vector has 30 entries, the basis expects 15 kernels x 3 dims = 45");
  const Dmp dmp(basis, Eigen::VectorXd::Zero(45));
  EXPECT_EQ(message([&] { dmp.rollout(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2), {}); }),
            "goal has 2 entries, the primitive has 3 dims");
  Eigen::VectorXd nan_start = Eigen::VectorXd::Zero(3);
  nan_start(1) = NAN;
  EXPECT_EQ(message([&] { dmp.rollout(nan_start, Eigen::VectorXd::Zero(3), {}); }),
            "start is not finite");
  EXPECT_NE(message([&] {
              Dmp(basis, Eigen::VectorXd::Zero(45), DmpGains{64, -1});
            }).find("damping -1"),
            std::string::npos);
  EXPECT_EQ(message([&] { ForceFit(basis, RbfBasis::uniform_phase(5)); }),
            "fitting 15 kernels needs at least as many samples, got 5");
}

}  // namespace
}  // namespace cmpflow::primitives
