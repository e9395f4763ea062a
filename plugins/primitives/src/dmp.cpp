#include "cmpflow/primitives/dmp.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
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
  // f_target = M y with M = D2 + B D1 + K (I - 1 e_T^T) - diag(c) (e_T - e_0)^T
  // (paper eq. 9 with g = y_T, minus the reference's input c(s) (g - x0), see dmp.hpp).
  Eigen::MatrixXd m =
      Eigen::MatrixXd(derivative_.second()) + gains.damping * Eigen::MatrixXd(derivative_.first());
  m.diagonal().array() += gains.stiffness;
  m.col(n - 1).array() -= gains.stiffness;
  for (Eigen::Index t = 0; t < n; ++t) {
    const double c = reference_input(gains, phase(t));
    m(t, n - 1) -= c;
    m(t, 0) += c;
  }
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
  const Eigen::RowVectorXd delta = g - positions.row(0);
  Eigen::MatrixXd f = d2 + gains_.damping * d1 -
                      gains_.stiffness * (g.replicate(positions.rows(), 1) - positions);
  for (Eigen::Index t = 0; t < f.rows(); ++t) f.row(t) -= reference_input(gains_, phase_(t)) * delta;
  return f;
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
  // Hermite on [s_i, s_i+1] with h = 1 / N, values f0, f1 and slopes m = h f':
  //   f = f0 + m0 t + (-3 f0 - 2 m0 + 3 f1 - m1) t^2 + (2 f0 + m0 - 2 f1 + m1) t^3.
  // f = gamma Phi^T w and f' = gamma' Phi^T w + gamma dPhi^T w with gamma' = -1.
  const int dims = basis.dims();
  const double h = 1.0 / intervals_;
  const Eigen::VectorXd gamma = s.unaryExpr([](double x) { return gate(x); });
  const Eigen::MatrixXd f = phi_w.array().colwise() * gamma.array();
  const Eigen::MatrixXd m = h * ((dphi_w.array().colwise() * gamma.array()).matrix() - phi_w);
  coeffs_.resize(static_cast<Eigen::Index>(intervals_) * 4 * dims);
  for (int i = 0; i < intervals_; ++i) {
    double* c = coeffs_.data() + static_cast<Eigen::Index>(i) * 4 * dims;
    for (int d = 0; d < dims; ++d) {
      const double f0 = f(i, d), f1 = f(i + 1, d), m0 = m(i, d), m1 = m(i + 1, d);
      c[d] = f0;
      c[dims + d] = m0;
      c[2 * dims + d] = -3.0 * f0 - 2.0 * m0 + 3.0 * f1 - m1;
      c[3 * dims + d] = 2.0 * f0 + m0 - 2.0 * f1 + m1;
    }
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

namespace {
// Cubic Hermite interpolation on the table, by Horner: exact at the nodes in value and slope.
// D > 0 fixes the number of dims at compile time (the loops unroll); D = 0 reads `dims`.
template <int D>
inline void table_lookup(const double* coeffs, int intervals, int dims, double s, double* out) {
  if constexpr (D > 0) dims = D;
  if (s >= 1.0) {
    for (int d = 0; d < dims; ++d) out[d] = 0.0;
    return;
  }
  const double x = (s > 0.0 ? s : 0.0) * intervals;
  int i = static_cast<int>(x);
  if (i >= intervals) i = intervals - 1;
  const double t = x - i;
  const double* c = coeffs + static_cast<std::ptrdiff_t>(i) * 4 * dims;
  for (int d = 0; d < dims; ++d) {
    out[d] = c[d] + t * (c[dims + d] + t * (c[2 * dims + d] + t * c[3 * dims + d]));
  }
}
}  // namespace

void Dmp::forcing(double s, double* out) const {
  table_lookup<0>(coeffs_.data(), intervals_, basis_.dims(), s, out);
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
                       double duration, int substeps, Integrator integrator, Forcing forcing)
    : dmp_(&dmp),
      duration_(duration),
      substeps_(substeps),
      integrator_(integrator),
      forcing_(forcing) {
  const int dims = dmp.dims();
  check_point("start", x0, dims);
  check_point("goal", goal, dims);
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    throw std::invalid_argument("duration must be positive, got " + std::to_string(duration));
  }
  if (substeps < 1)
    throw std::invalid_argument("substeps must be >= 1, got " + std::to_string(substeps));
  x_ = x0;
  x0_ = x0;
  g_ = goal;
  v_ = Eigen::VectorXd::Zero(dims);
  for (auto* b : {&a_, &f0_, &fh_, &f1_}) {
    b->setZero(dims);
  }
}

void DmpStepper::reset(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal) {
  check_point("start", x0, dmp_->dims());
  check_point("goal", goal, dmp_->dims());
  x_ = x0;
  x0_ = x0;
  g_ = goal;
  v_.setZero();
  u_ = 0.0;
}

void DmpStepper::forcing(double u, double* out) const {
  if (forcing_ == Forcing::kTable) {
    dmp_->forcing(u, out);
  } else {
    dmp_->forcing_exact(u, out);
  }
  if (dmp_->gains().min_jerk_reference) add_shift(u, dmp_->dims(), out);
}

// The reference's input c(s) (g - x0), added to f wherever it is evaluated.
void DmpStepper::add_shift(double u, int dims, double* out) const {
  const double c = reference_input(dmp_->gains(), u);
  if (c == 0.0) return;
  const double* g = g_.data();
  const double* x0 = x0_.data();
  for (int d = 0; d < dims; ++d) out[d] += c * (g[d] - x0[d]);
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

// RK4 on a linear system with a phase-dependent input: for y = (x - g, x'),
// y' = A y + (0, f(u)) with A = [0 1; -K -B], so one classical RK4 step of size h is exactly
//   y+ = M y + p0 f(u) + ph f(u + h/2) + p1 f(u + h),
// with the 2 x 2 matrix M and the 2-vectors p found once per h by running the RK4 formula on
// unit inputs. Same numbers as the four-stage loop (up to rounding), a fraction of the work.
void DmpStepper::update_rk4(double h) {
  const double k = dmp_->gains().stiffness, b = dmp_->gains().damping;
  Eigen::Matrix2d a;
  a << 0.0, 1.0, -k, -b;
  auto rk4 = [&](const Eigen::Vector2d& y, double f0, double fh, double f1) {
    const Eigen::Vector2d k1 = a * y + Eigen::Vector2d(0.0, f0);
    const Eigen::Vector2d k2 = a * (y + 0.5 * h * k1) + Eigen::Vector2d(0.0, fh);
    const Eigen::Vector2d k3 = a * (y + 0.5 * h * k2) + Eigen::Vector2d(0.0, fh);
    const Eigen::Vector2d k4 = a * (y + h * k3) + Eigen::Vector2d(0.0, f1);
    return Eigen::Vector2d(y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  };
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  m_.col(0) = rk4(Eigen::Vector2d(1.0, 0.0), 0.0, 0.0, 0.0);
  m_.col(1) = rk4(Eigen::Vector2d(0.0, 1.0), 0.0, 0.0, 0.0);
  p0_ = rk4(zero, 1.0, 0.0, 0.0);
  ph_ = rk4(zero, 0.0, 1.0, 0.0);
  p1_ = rk4(zero, 0.0, 0.0, 1.0);
  rk4_h_ = h;
}

namespace {
struct Rk4Coefficients {
  double m00, m01, m10, m11, p0x, p0v, phx, phv, p1x, p1v;
};

// `substeps` RK4 steps of y+ = M y + p0 f(u) + ph f(u + h/2) + p1 f(u + h) (see update_rk4);
// f[0..2] are caller buffers of dims doubles, f[0] holding f(u) on entry.
template <int D, class Lookup>
inline void rk4_loop(const Rk4Coefficients& c, const Lookup& lookup, int dims, int substeps,
                     double h, double& u, double* x, double* v, const double* g, double** f) {
  if constexpr (D > 0) dims = D;
  double* f0 = f[0];
  double* fh = f[1];
  double* f1 = f[2];
  lookup(u, f0);
  for (int i = 0; i < substeps; ++i) {
    lookup(u + 0.5 * h, fh);
    lookup(u + h, f1);
    for (int d = 0; d < dims; ++d) {
      const double e = x[d] - g[d], w = v[d];
      x[d] = g[d] + c.m00 * e + c.m01 * w + c.p0x * f0[d] + c.phx * fh[d] + c.p1x * f1[d];
      v[d] = c.m10 * e + c.m11 * w + c.p0v * f0[d] + c.phv * fh[d] + c.p1v * f1[d];
    }
    u += h;
    std::swap(f0, f1);
  }
}
}  // namespace

void DmpStepper::step(double dt) {
  const int dims = dmp_->dims();
  const double h = dt / (duration_ * substeps_);
  double* x = x_.data();
  double* v = v_.data();
  const double* g = g_.data();
  if (integrator_ == Integrator::kSemiImplicitEuler) {
    double* a = a_.data();
    for (int i = 0; i < substeps_; ++i) {
      forcing(u_, f0_.data());
      accel(f0_.data(), x, v, a);
      for (int d = 0; d < dims; ++d) {
        v[d] += h * a[d];
        x[d] += h * v[d];
      }
      u_ += h;
    }
    return;
  }
  if (h != rk4_h_) update_rk4(h);
  const Rk4Coefficients c{m_(0, 0), m_(0, 1), m_(1, 0), m_(1, 1), p0_(0),
                          p0_(1),   ph_(0),   ph_(1),   p1_(0),   p1_(1)};
  double* f[3] = {f0_.data(), fh_.data(), f1_.data()};
  // The reference term c(s) (g - x0) is added to f only when the weights were fitted with it;
  // eq. 4's loop (no reference) reads the table alone.
  const auto run = [&](auto lookup, auto dims_tag, int n_dims) {
    constexpr int kDims = decltype(dims_tag)::value;
    if (!dmp_->gains().min_jerk_reference) {
      rk4_loop<kDims>(c, lookup, n_dims, substeps_, h, u_, x, v, g, f);
      return;
    }
    rk4_loop<kDims>(
        c,
        [&](double s, double* out) {
          lookup(s, out);
          add_shift(s, n_dims, out);
        },
        n_dims, substeps_, h, u_, x, v, g, f);
  };
  if (forcing_ == Forcing::kExact) {
    run([this](double s, double* out) { dmp_->forcing_exact(s, out); },
        std::integral_constant<int, 0>{}, dims);
  } else if (dims == 3) {
    const double* table = dmp_->table();
    const int n = dmp_->table_intervals();
    run([=](double s, double* out) { table_lookup<3>(table, n, 3, s, out); },
        std::integral_constant<int, 3>{}, 3);
  } else {
    const double* table = dmp_->table();
    const int n = dmp_->table_intervals();
    run([=](double s, double* out) { table_lookup<0>(table, n, dims, s, out); },
        std::integral_constant<int, 0>{}, dims);
  }
}

}  // namespace cmpflow::primitives
