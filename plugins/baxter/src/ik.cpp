#include "cmpflow/baxter/ik.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "cmpflow/error.hpp"
#include "cmpflow/seed.hpp"

namespace cmpflow::baxter {
namespace {

// The rotation vector (log map) of r: axis * angle, angle in [0, pi].
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

// The rotation vector taking unit a onto unit b (about a x b), angle in [0, pi].
Eigen::Vector3d rotation_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d axis = a.cross(b);
  const double s = axis.norm(), c = a.dot(b);
  if (s < 1e-12) {
    if (c > 0.0) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d any = a.unitOrthogonal();  // antipodal: any perpendicular axis
    return any * M_PI;
  }
  return axis * (std::atan2(s, c) / s);
}

// The task error at `tip` (Jacobian j) against `target`, weighted (orientation by w): the
// position error ep, the rotation error er, the stacked error e and its Jacobian jr. Rows == 6:
// full pose; Rows == 5: position + the tool z axis along `approach`.
template <int Rows>
void weighted_error(const Eigen::Isometry3d& target, const Eigen::Vector3d& approach,
                    const Eigen::Isometry3d& tip, const Jacobian& j, double w, Eigen::Vector3d& ep,
                    Eigen::Vector3d& er, Eigen::Matrix<double, Rows, 1>& e,
                    Eigen::Matrix<double, Rows, kArmDof>& jr) {
  ep = target.translation() - tip.translation();
  if constexpr (Rows == 6) {
    er = rotation_vector(target.linear() * tip.linear().transpose());
    e.template head<3>() = ep;
    e.template tail<3>() = w * er;
    jr.template topRows<3>() = j.template topRows<3>();
    jr.template bottomRows<3>() = w * j.template bottomRows<3>();
  } else {
    const Eigen::Vector3d z = tip.linear().col(2);
    er = rotation_between(z, approach);
    // Two directions orthogonal to the current tool axis: rotations about the axis itself are
    // free, so they are not constrained.
    const Eigen::Vector3d u1 = tip.linear().col(0), u2 = tip.linear().col(1);
    e.template head<3>() = ep;
    e(3) = w * u1.dot(er);
    e(4) = w * u2.dot(er);
    jr.template topRows<3>() = j.template topRows<3>();
    jr.row(3) = w * u1.transpose() * j.template bottomRows<3>();
    jr.row(4) = w * u2.transpose() * j.template bottomRows<3>();
  }
}

// One damped least-squares step from q for the weighted error e (cost = |e|^2), with the
// rest-pose pull in the null space; not yet limited to max_step.
template <int Rows>
JointVector damped_step(const Eigen::Matrix<double, Rows, kArmDof>& jr,
                        const Eigen::Matrix<double, Rows, 1>& e, double cost, const JointVector& q,
                        const IkOptions& o) {
  using RowVector = Eigen::Matrix<double, Rows, 1>;
  Eigen::Matrix<double, Rows, Rows> m;
  const double lambda = cost + o.damping;
  m.noalias() = jr * jr.transpose();
  m.diagonal().array() += lambda;
  // The pull fades out as the task error vanishes: a null-space move of finite size adds a
  // second-order task error, which would otherwise keep the error above the tolerance.
  const double fade = std::min(1.0, std::sqrt(cost) / o.null_space_fade);
  const JointVector pull = (o.null_space_gain * fade) * (o.rest - q);
  // dq = J^T (J J^T + lambda I)^-1 (e - J n) + n: the task step plus the rest-pose pull n with
  // its task-space effect removed (the damped form of (I - J+ J) n).
  RowVector rhs = e;
  rhs.noalias() -= jr * pull;
  JointVector dq = pull;
  dq.noalias() += jr.transpose() * m.llt().solve(rhs);
  return dq;
}

}  // namespace

Eigen::Matrix3d top_down_rotation(double yaw) {
  const Eigen::Vector3d z(0, 0, -1), x(std::cos(yaw), std::sin(yaw), 0);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

IkSolver::IkSolver(ArmChain chain, IkOptions options)
    : chain_(std::move(chain)), options_(std::move(options)) {
  if (options_.max_attempts < 1 || options_.max_iterations < 1) {
    throw Error("IK options: max_attempts and max_iterations must be >= 1");
  }
  if (!(options_.position_tolerance > 0.0) || !(options_.orientation_tolerance > 0.0)) {
    throw Error("IK options: tolerances must be > 0");
  }
}

// Rows == 6: full pose; Rows == 5: position + the tool z axis along target.linear().col(2).
template <int Rows>
IkResult IkSolver::run(const Eigen::Isometry3d& target, const JointVector& seed) const {
  using RowVector = Eigen::Matrix<double, Rows, 1>;
  using RowJacobian = Eigen::Matrix<double, Rows, kArmDof>;
  const IkOptions& o = options_;
  const JointVector lower = chain_.lower(), upper = chain_.upper(), range = upper - lower;
  const Eigen::Vector3d approach = target.linear().col(2);
  SplitMix64 rng{o.seed};  // restart samples

  IkResult best;
  best.position_error = best.orientation_error = std::numeric_limits<double>::infinity();
  double best_cost = std::numeric_limits<double>::infinity();
  JointVector q = chain_.clamp(seed);
  Eigen::Isometry3d tip;
  Jacobian j;
  RowVector e;
  RowJacobian jr;
  const double w = o.orientation_weight;

  for (int attempt = 0; attempt < o.max_attempts; ++attempt) {
    if (attempt > 0) {
      for (int i = 0; i < kArmDof; ++i) q(i) = lower(i) + range(i) * rng.uniform();
    }
    ++best.attempts;
    double attempt_best = std::numeric_limits<double>::infinity();
    int since_progress = 0;
    for (int it = 0; it < o.max_iterations; ++it) {
      chain_.fk_jacobian(q, tip, j);
      Eigen::Vector3d ep, er;
      weighted_error<Rows>(target, approach, tip, j, w, ep, er, e, jr);
      ++best.iterations;
      const double pe = ep.norm(), oe = er.norm();
      const double cost = e.squaredNorm();
      if (cost < best_cost) {
        best_cost = cost;
        best.q = q;
        best.position_error = pe;
        best.orientation_error = oe;
      }
      if (pe <= o.position_tolerance && oe <= o.orientation_tolerance) {
        best.ok = true;
        best.q = q;
        best.position_error = pe;
        best.orientation_error = oe;
        return best;
      }
      // Stall detection: an attempt that has not improved its best cost by 1 % in 8 iterations
      // is abandoned for a fresh random start.
      if (cost < 0.99 * attempt_best) {
        attempt_best = cost;
        since_progress = 0;
      } else if (++since_progress >= 8) {
        break;
      }
      JointVector dq = damped_step<Rows>(jr, e, cost, q, o);
      const double largest = dq.cwiseAbs().maxCoeff();
      if (largest > o.max_step) dq *= o.max_step / largest;
      q = (q + dq).cwiseMax(lower).cwiseMin(upper);
    }
  }
  return best;
}

IkResult IkSolver::solve(const Eigen::Isometry3d& target, const JointVector& seed) const {
  return run<6>(target, seed);
}

IkResult IkSolver::solve_axis(const Eigen::Vector3d& position, const Eigen::Vector3d& approach,
                              const JointVector& seed) const {
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = position;
  target.linear().col(2) = approach.normalized();
  return run<5>(target, seed);
}

std::vector<IkResult> IkSolver::solve_path(const std::vector<Eigen::Vector3d>& positions,
                                           const Eigen::Vector3d& approach,
                                           const JointVector& seed) const {
  std::vector<IkResult> out;
  out.reserve(positions.size());
  JointVector previous = seed;
  for (const Eigen::Vector3d& p : positions) {
    out.push_back(solve_axis(p, approach, previous));
    if (!out.back().ok) break;
    previous = out.back().q;
  }
  return out;
}

template IkResult IkSolver::run<5>(const Eigen::Isometry3d&, const JointVector&) const;
template IkResult IkSolver::run<6>(const Eigen::Isometry3d&, const JointVector&) const;

}  // namespace cmpflow::baxter
