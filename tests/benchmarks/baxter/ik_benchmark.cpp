// IK on 10,000 random reachable Baxter left-arm poses, TRAC-IK's protocol (Beeson & Ames 2015,
// trac_ik_examples): FK of joint vectors drawn uniformly within the limits, every solve seeded at
// mid-range, tolerance 1e-5. The same poses go to cmpflow's solver and, as the baseline, to KDL's
// ChainIkSolverPos_LMA and ChainIkSolverPos_NR_JL (the latter looped one iteration at a time until
// a 5 ms (CPU) timeout, as TRAC-IK's "KDL" column). One criterion decides "solved" for all three:
// the answer lies within the joint limits and its FK is within 1e-5 m and 1e-5 rad of the target.
// Counters: solve_rate (%), mean_ms (thread CPU time over all poses, failures included), and for
// KDL's LMA, which has no limits, rate_ignoring_limits, and rate_kdl_says (its own return code).
#include <benchmark/benchmark.h>
#include <time.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <random>
#include <vector>

#include "cmpflow/baxter/ik.hpp"

namespace cmpflow::baxter {
namespace {

constexpr int kPoses = 10000;
constexpr double kTolerance = 1e-5;

const ArmChain& chain() {
  static const ArmChain c = ArmChain::from_model(RobotModel::from_file(default_urdf_path()));
  return c;
}

const std::vector<Eigen::Isometry3d>& poses() {
  static const std::vector<Eigen::Isometry3d> out = [] {
    std::mt19937_64 rng(20150101);
    std::vector<Eigen::Isometry3d> v;
    for (int k = 0; k < kPoses; ++k) {
      JointVector q;
      for (int i = 0; i < kArmDof; ++i) {
        q(i) = std::uniform_real_distribution<double>(chain().lower()(i), chain().upper()(i))(rng);
      }
      v.push_back(chain().fk(q));
    }
    return v;
  }();
  return out;
}

// Thread CPU time: the machine is shared, and wall time would count other processes' slices.
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

bool reaches(const JointVector& q, const Eigen::Isometry3d& target, bool check_limits = true) {
  if (check_limits && !chain().within_limits(q, 1e-12)) return false;
  const Eigen::Isometry3d got = chain().fk(q);
  return (got.translation() - target.translation()).norm() <= kTolerance &&
         Eigen::AngleAxisd(got.linear() * target.linear().transpose()).angle() <= kTolerance;
}

// The KDL chain built from cmpflow's own kinematic model (not from a URDF parser of KDL's).
KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

KDL::Chain kdl_chain() {
  KDL::Chain c;
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(chain().before()[0])));
  for (int i = 0; i < kArmDof; ++i) {
    const Eigen::Isometry3d next = i + 1 < kArmDof ? chain().before()[i + 1] : chain().after();
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), to_kdl(next)));
  }
  return c;
}

JointVector from_kdl(const KDL::JntArray& a) {
  JointVector q;
  for (int i = 0; i < kArmDof; ++i) q(i) = a(i);
  return q;
}

void report(benchmark::State& state, int solved, double seconds) {
  state.counters["solve_rate"] = 100.0 * solved / kPoses;
  state.counters["mean_ms"] = 1e3 * seconds / kPoses;
}

void BM_CmpflowIk(benchmark::State& state) {
  const IkSolver ik(chain());
  const auto& targets = poses();
  const JointVector seed = chain().mid_range();
  int solved = 0;
  double seconds = 0.0;
  long iterations = 0;
  for (auto _ : state) {
    solved = 0;
    iterations = 0;
    const double t0 = cpu_seconds();
    for (const auto& target : targets) {
      const IkResult r = ik.solve(target, seed);
      solved += r.ok && reaches(r.q, target);
      iterations += r.iterations;
    }
    seconds = cpu_seconds() - t0;
  }
  report(state, solved, seconds);
  state.counters["mean_iterations"] = static_cast<double>(iterations) / kPoses;
}

// KDL's LMA weights the error with L = (1, 1, 1, 0.01, 0.01, 0.01) by default, so its own 1e-5
// stop leaves up to ~1e-3 rad of orientation error; range(0) = 1 runs it with unit weights instead.
void BM_KdlLma(benchmark::State& state) {
  const KDL::Chain c = kdl_chain();
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, 0.01, 0.01, 0.01;
  if (state.range(0) == 1) weights.setOnes();
  KDL::ChainIkSolverPos_LMA solver(c, weights, kTolerance, 500, 1e-15);
  KDL::JntArray seed(kArmDof), out(kArmDof);
  for (int i = 0; i < kArmDof; ++i) seed(i) = chain().mid_range()(i);
  int solved = 0, solved_any = 0, reported = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    solved = solved_any = reported = 0;
    const double t0 = cpu_seconds();
    for (const auto& target : poses()) {
      reported += solver.CartToJnt(seed, to_kdl(target), out) >= 0;
      const JointVector q = from_kdl(out);
      solved += reaches(q, target);
      solved_any += reaches(q, target, false);
    }
    seconds = cpu_seconds() - t0;
  }
  report(state, solved, seconds);
  state.counters["rate_ignoring_limits"] = 100.0 * solved_any / kPoses;
  state.counters["rate_kdl_says"] = 100.0 * reported / kPoses;
}

void BM_KdlNrJl(benchmark::State& state) {
  const KDL::Chain c = kdl_chain();
  KDL::JntArray lower(kArmDof), upper(kArmDof), seed(kArmDof), q(kArmDof), out(kArmDof);
  for (int i = 0; i < kArmDof; ++i) {
    lower(i) = chain().lower()(i);
    upper(i) = chain().upper()(i);
    seed(i) = chain().mid_range()(i);
  }
  KDL::ChainFkSolverPos_recursive fk(c);
  KDL::ChainIkSolverVel_pinv vel(c);
  KDL::ChainIkSolverPos_NR_JL solver(c, lower, upper, fk, vel, 1, kTolerance);
  const double timeout = 5e-3;
  int solved = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    solved = 0;
    const double t0 = cpu_seconds();
    for (const auto& target : poses()) {
      const KDL::Frame f = to_kdl(target);
      const double start = cpu_seconds();
      out = seed;
      int rc;
      do {
        q = out;
        rc = solver.CartToJnt(q, f, out);
      } while (rc < 0 && cpu_seconds() - start < timeout);
      solved += reaches(from_kdl(out), target);
    }
    seconds = cpu_seconds() - t0;
  }
  report(state, solved, seconds);
}

BENCHMARK(BM_CmpflowIk)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KdlLma)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KdlNrJl)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmpflow::baxter

BENCHMARK_MAIN();
