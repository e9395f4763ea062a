#include "cmpflow/primitives/dmp.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "cmpflow/primitives/position.hpp"

namespace cmpflow::primitives {

namespace {
void check_gains(DmpGains gains) {
  if (!(gains.stiffness > 0.0) || !(gains.damping > 0.0) || !std::isfinite(gains.stiffness) ||
      !std::isfinite(gains.damping)) {
    throw std::invalid_argument("DMP gains must be positive and finite, got stiffness " +
                                std::to_string(gains.stiffness) + ", damping " +
                                std::to_string(gains.damping));
  }
}

void check_point(const char* what, const Eigen::VectorXd& x, int dims) {
  if (x.size() != dims) {
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(x.size()) +
                                " entries, the primitive has " + std::to_string(dims) + " dims");
  }
  if (!x.allFinite()) throw std::invalid_argument(std::string(what) + " is not finite");
}
}  // namespace

ForceFit::ForceFit(const RbfBasis& basis, const Eigen::VectorXd& phase, DmpGains gains,
                   double ridge, int half_window, int degree)
    : basis_(basis),
      phase_(phase),
      gains_(gains),
      derivative_((check_gains(gains), PositionFit(basis, phase, ridge), phase), half_window,
                  degree) {
  const Eigen::Index n = phase.size();
  // f_target = M y with M = D2 + B D1 + K (I - 1 e_T^T)  (paper eq. 9, g = y_T).
  Eigen::MatrixXd m =
      Eigen::MatrixXd(derivative_.second()) + gains.damping * Eigen::MatrixXd(derivative_.first());
  m.diagonal().array() += gains.stiffness;
  m.col(n - 1).array() -= gains.stiffness;
  // Regress gamma(s) Phi(s)^T w on f_target: G = diag(gamma) Phi, P = (G^T G + lambda I)^-1 G^T M.
  Eigen::MatrixXd g = basis.values(phase);
  for (Eigen::Index t = 0; t < n; ++t) g.row(t) *= gate(phase(t));
  Eigen::MatrixXd gram = g.transpose() * g;
  gram.diagonal().array() += ridge;
  projection_ = gram.llt().solve(g.transpose() * m);
}

Eigen::MatrixXd ForceFit::fit_stacked(const Eigen::MatrixXd& stacked) const {
  if (stacked.rows() != phase_.size() || stacked.cols() % basis_.dims() != 0) {
    throw std::invalid_argument("stacked demonstrations are " + std::to_string(stacked.rows()) +
                                " x " + std::to_string(stacked.cols()) + ", expected " +
                                std::to_string(phase_.size()) + " x (N * " +
                                std::to_string(basis_.dims()) + ")");
  }
  const Eigen::MatrixXd w = projection_ * stacked;
  return w.reshaped(basis_.size(), stacked.cols() / basis_.dims());
}

Eigen::VectorXd ForceFit::fit(const Eigen::MatrixXd& positions) const {
  if (positions.rows() != phase_.size() || positions.cols() != basis_.dims()) {
    throw std::invalid_argument("trajectory is " + std::to_string(positions.rows()) + " x " +
                                std::to_string(positions.cols()) + ", expected " +
                                std::to_string(phase_.size()) + " x " +
                                std::to_string(basis_.dims()));
  }
  return (projection_ * positions).reshaped();
}

Eigen::MatrixXd ForceFit::forcing_target(const Eigen::MatrixXd& positions) const {
  const Eigen::MatrixXd d1 = derivative_.first() * positions;
  const Eigen::MatrixXd d2 = derivative_.second() * positions;
  const Eigen::RowVectorXd g = positions.row(positions.rows() - 1);
  return d2 + gains_.damping * d1 -
         gains_.stiffness * (g.replicate(positions.rows(), 1) - positions);
}

Dmp::Dmp(const RbfBasis& basis, const Eigen::VectorXd& w, DmpGains gains, int table_intervals)
    : basis_(basis), w_(w), gains_(gains), intervals_(table_intervals) {
  if (w.size() != basis.size()) {
    throw std::invalid_argument("weight vector has " + std::to_string(w.size()) +
                                " entries, the basis expects " + std::to_string(basis.kernels()) +
                                " kernels x " + std::to_string(basis.dims()) +
                                " dims = " + std::to_string(basis.size()));
  }
  if (!w.allFinite()) throw std::invalid_argument("weight vector is not finite");
  check_gains(gains);
  if (table_intervals < 16) {
    throw std::invalid_argument("forcing table needs >= 16 intervals, got " +
                                std::to_string(table_intervals));
  }
  const Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(intervals_ + 1, 0.0, 1.0);
  const Eigen::Map<const Eigen::MatrixXd> wm(w_.data(), basis.kernels(), basis.dims());
  const Eigen::MatrixXd phi_w = basis.values(s) * wm;        // (N+1) x D
  const Eigen::MatrixXd dphi_w = basis.derivatives(s) * wm;  // (N+1) x D
  table_f_.resize(basis.dims(), intervals_ + 1);
  table_df_.resize(basis.dims(), intervals_ + 1);
  for (int i = 0; i <= intervals_; ++i) {
    // f = gamma Phi^T w, f' = gamma' Phi^T w + gamma dPhi^T w with gamma' = -1.
    const double gamma = gate(s(i));
    table_f_.col(i) = gamma * phi_w.row(i).transpose();
    table_df_.col(i) = (gamma * dphi_w.row(i) - phi_w.row(i)).transpose();
  }
}

void Dmp::forcing_exact(double s, double* out) const {
  const int k = basis_.kernels();
  if (s >= 1.0) {
    for (int d = 0; d < basis_.dims(); ++d) out[d] = 0.0;
    return;
  }
  constexpr int kMaxStack = 256;
  double stack[kMaxStack];
  Eigen::VectorXd heap;
  double* phi = stack;
  if (k > kMaxStack) {
    heap.resize(k);
    phi = heap.data();
  }
  basis_.values_at(s < 0.0 ? 0.0 : s, phi);
  const double gamma = gate(s);
  for (int d = 0; d < basis_.dims(); ++d) {
    double acc = 0.0;
    const double* wd = w_.data() + static_cast<Eigen::Index>(d) * k;
    for (int j = 0; j < k; ++j) acc += phi[j] * wd[j];
    out[d] = gamma * acc;
  }
}

// Cubic Hermite interpolation on the table: exact at the nodes in value and slope.
void Dmp::forcing(double s, double* out) const {
  const int dims = basis_.dims();
  if (s >= 1.0) {
    for (int d = 0; d < dims; ++d) out[d] = 0.0;
    return;
  }
  if (s < 0.0) s = 0.0;
  const double x = s * intervals_;
  int i = static_cast<int>(x);
  if (i >= intervals_) i = intervals_ - 1;
  const double t = x - i, t2 = t * t, t3 = t2 * t;
  const double h = 1.0 / intervals_;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = (t3 - 2 * t2 + t) * h, h01 = -2 * t3 + 3 * t2,
               h11 = (t3 - t2) * h;
  const double* f0 = table_f_.data() + static_cast<Eigen::Index>(i) * dims;
  const double* df0 = table_df_.data() + static_cast<Eigen::Index>(i) * dims;
  for (int d = 0; d < dims; ++d) {
    out[d] = h00 * f0[d] + h10 * df0[d] + h01 * f0[d + dims] + h11 * df0[d + dims];
  }
}

Rollout Dmp::rollout(const Eigen::VectorXd& x0, const Eigen::VectorXd& g,
                     const RolloutOptions& o) const {
  if (!(o.duration > 0.0) || !(o.dt > 0.0) || o.substeps < 1 || !(o.tolerance > 0.0) ||
      !(o.max_extra >= 0.0)) {
    throw std::invalid_argument(
        "rollout needs duration > 0, dt > 0, substeps >= 1, tolerance > 0, max_extra >= 0; got "
        "duration " +
        std::to_string(o.duration) + ", dt " + std::to_string(o.dt) + ", substeps " +
        std::to_string(o.substeps) + ", tolerance " + std::to_string(o.tolerance) + ", max_extra " +
        std::to_string(o.max_extra));
  }
  DmpStepper stepper(*this, x0, g, o.duration, o.substeps, o.integrator);
  const auto max_steps =
      static_cast<Eigen::Index>(std::ceil((1.0 + o.max_extra) * o.duration / o.dt));
  const int dims = basis_.dims();
  Rollout r;
  r.time.resize(max_steps + 1);
  r.phase.resize(max_steps + 1);
  r.position.resize(max_steps + 1, dims);
  r.velocity.resize(max_steps + 1, dims);
  Eigen::VectorXd v(dims);
  Eigen::Index n = 0;
  auto record = [&] {
    r.time(n) = stepper.phase_time() * o.duration;
    r.phase(n) = stepper.phase();
    r.position.row(n) = stepper.position().transpose();
    stepper.velocity(v);
    r.velocity.row(n) = v.transpose();
    ++n;
  };
  record();
  for (Eigen::Index i = 0; i < max_steps; ++i) {
    stepper.step(o.dt);
    record();
    if (stepper.phase_time() >= 1.0 - 1e-9 && stepper.distance_to_goal() <= o.tolerance) {
      r.converged = true;
      break;
    }
  }
  r.time.conservativeResize(n);
  r.phase.conservativeResize(n);
  r.position.conservativeResize(n, dims);
  r.velocity.conservativeResize(n, dims);
  return r;
}

DmpStepper::DmpStepper(const Dmp& dmp, const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
                       double duration, int substeps, Integrator integrator)
    : dmp_(&dmp), duration_(duration), substeps_(substeps), integrator_(integrator) {
  const int dims = dmp.dims();
  check_point("start", x0, dims);
  check_point("goal", goal, dims);
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    throw std::invalid_argument("duration must be positive, got " + std::to_string(duration));
  }
  if (substeps < 1)
    throw std::invalid_argument("substeps must be >= 1, got " + std::to_string(substeps));
  x_ = x0;
  g_ = goal;
  v_ = Eigen::VectorXd::Zero(dims);
  for (auto* b : {&kx_, &kv_, &tx_, &tv_, &a_, &sum_x_, &sum_v_, &f0_, &fh_, &f1_}) {
    b->setZero(dims);
  }
}

void DmpStepper::set_position(const Eigen::VectorXd& x) {
  check_point("measured position", x, dmp_->dims());
  x_ = x;
}

void DmpStepper::set_velocity(const Eigen::VectorXd& v) {
  check_point("measured velocity", v, dmp_->dims());
  v_ = v * duration_;  // m/s -> per phase time
}

void DmpStepper::set_goal(const Eigen::VectorXd& g) {
  check_point("goal", g, dmp_->dims());
  g_ = g;
}

void DmpStepper::velocity(Eigen::VectorXd& out) const {
  if (out.size() != v_.size()) out.resize(v_.size());
  out = v_ / duration_;
}

double DmpStepper::distance_to_goal() const { return (x_ - g_).norm(); }

// x'' = K (g - x) - B x' + f, with f already evaluated at the stage's phase.
void DmpStepper::accel(const double* f, const double* x, const double* v, double* a) const {
  const int dims = dmp_->dims();
  const double k = dmp_->gains().stiffness, b = dmp_->gains().damping;
  const double* g = g_.data();
  for (int d = 0; d < dims; ++d) a[d] = k * (g[d] - x[d]) - b * v[d] + f[d];
}

void DmpStepper::step(double dt) {
  const int dims = dmp_->dims();
  const double h = dt / (duration_ * substeps_);
  double* x = x_.data();
  double* v = v_.data();
  double* a = a_.data();
  if (integrator_ == Integrator::kSemiImplicitEuler) {
    for (int i = 0; i < substeps_; ++i) {
      dmp_->forcing(u_, f0_.data());
      accel(f0_.data(), x, v, a);
      for (int d = 0; d < dims; ++d) {
        v[d] += h * a[d];
        x[d] += h * v[d];
      }
      u_ += h;
    }
    return;
  }
  // Classical RK4 on (x, x'); the stage at u + h is the next sub-step's first stage.
  double* kx = kx_.data();
  double* kv = kv_.data();
  double* tx = tx_.data();
  double* tv = tv_.data();
  double* sx = sum_x_.data();
  double* sv = sum_v_.data();
  dmp_->forcing(u_, f0_.data());
  for (int i = 0; i < substeps_; ++i) {
    dmp_->forcing(u_ + 0.5 * h, fh_.data());
    dmp_->forcing(u_ + h, f1_.data());
    accel(f0_.data(), x, v, a);  // k1 = (v, a)
    for (int d = 0; d < dims; ++d) {
      sx[d] = v[d];
      sv[d] = a[d];
      tx[d] = x[d] + 0.5 * h * v[d];
      tv[d] = v[d] + 0.5 * h * a[d];
    }
    accel(fh_.data(), tx, tv, kv);  // k2 = (tv, kv)
    for (int d = 0; d < dims; ++d) {
      kx[d] = tv[d];
      sx[d] += 2.0 * kx[d];
      sv[d] += 2.0 * kv[d];
      tx[d] = x[d] + 0.5 * h * kx[d];
      tv[d] = v[d] + 0.5 * h * kv[d];
    }
    accel(fh_.data(), tx, tv, kv);  // k3 = (tv, kv)
    for (int d = 0; d < dims; ++d) {
      kx[d] = tv[d];
      sx[d] += 2.0 * kx[d];
      sv[d] += 2.0 * kv[d];
      tx[d] = x[d] + h * kx[d];
      tv[d] = v[d] + h * kv[d];
    }
    accel(f1_.data(), tx, tv, kv);  // k4 = (tv, kv)
    for (int d = 0; d < dims; ++d) {
      x[d] += h / 6.0 * (sx[d] + tv[d]);
      v[d] += h / 6.0 * (sv[d] + kv[d]);
    }
    u_ += h;
    f0_.swap(f1_);
  }
}

}  // namespace cmpflow::primitives
