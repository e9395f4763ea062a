// Force space, the MCS as a dynamic control system (paper eqs. 4 and 9; Ijspeert et al. 2013,
// written in phase time). With u the phase time (u = t / duration; the phase is s = min(u, 1)),
// x' = dx/du and x'' = d^2x/du^2, per dimension:
//
//   x'' = K (g - x) - B x' + c(s) (g - x0) + f(s),   f(s) = gamma(s) Phi(s)^T w,   gamma(s) = 1 - s
//
// with x0 the start. The reference term c(s) (g - x0) is chosen by DmpGains::min_jerk_reference:
//   - off (c = 0): the paper's eq. 4 as written. f must cancel the spring's pull K (g - x0), so
//     every demonstration's weights hold its displacement, and weights predicted for one goal but
//     run towards another bend the path into a hook near the goal (docs/primitives.md, "Reference").
//   - on: c(s) = m'' + B m' - K (1 - m) with m(s) = 10 s^3 - 15 s^4 + 6 s^5 (minimum jerk; 0 for
//     s >= 1). This is the same system written as x'' = K (r - x) + B (r' - x') + r'' + f with the
//     reference r(s) = x0 + m(s) (g - x0): the spring and damper track a minimum-jerk straight
//     line from the start to the goal (Pastor et al. 2009's start-goal term, in the paper's form),
//     and f carries only how the movement departs from that line. Zero weights go straight to any
//     goal; after s = 1 both forms are the same unforced spring-damper, so convergence to g (and
//     to a changed goal) is unchanged.
// Because the system lives in phase time, the same w gives the same path for any duration;
// real-time velocities are x' / duration. The gate vanishes at s = 1 (the paper's lim f = 0 as
// s -> 1), after which the unforced system, critically damped for B = 2 sqrt(K) and over-damped
// above (the authors' K = 64, B = 24), converges to g.
//
// Fit (paper eq. 9): least squares of gamma Phi^T w against
// f_target = x'' - K (g - x) + B x' - c(s) (g - x0), with g and x0 the demonstration's last and
// first points and x', x'' from SmoothDerivative. Everything but the demonstration is fixed by the
// phase samples, so, as in PositionFit, w = P y with one K x T projection P for a whole batch.
//
// Integration: fixed sub-steps (RK4 or semi-implicit Euler). f(s) is a fixed function of the
// phase, so it is tabulated once per Dmp on a fine grid with its analytic derivative and read by
// cubic Hermite interpolation (relative error ~1e-8 at the default 2000 intervals): the loop then
// evaluates no exponentials and allocates nothing.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "cmpflow/primitives/basis.hpp"
#include "cmpflow/primitives/derivative.hpp"

namespace cmpflow::primitives {

// The constants of the formulation: force-space weights must be integrated with the ones they
// were fitted with (they travel with common::Weights).
struct DmpGains {
  double stiffness = 64.0;  // K, per phase time squared
  double damping = 24.0;    // B, per phase time
  bool min_jerk_reference = false;  // the reference term c(s) (g - x0) above; off = eq. 4
};

// gamma(s) = 1 - s on [0, 1], 0 after (linear gate; dmpbbo's "linear" gating system).
inline double gate(double s) { return s >= 1.0 ? 0.0 : 1.0 - s; }

// c(s) = m'' + B m' - K (1 - m) of the minimum-jerk reference m(s) (see above); 0 for s >= 1
// and when the reference is off.
inline double reference_input(const DmpGains& gains, double s) {
  if (!gains.min_jerk_reference || s >= 1.0) return 0.0;
  const double u = s < 0.0 ? 0.0 : s, u2 = u * u;
  const double m = min_jerk(u);
  const double m1 = 30.0 * u2 * (1.0 - 2.0 * u + u2);
  const double m2 = 60.0 * u * (1.0 - 3.0 * u + 2.0 * u2);
  return m2 + gains.damping * m1 - gains.stiffness * (1.0 - m);
}

class ForceFit {
 public:
  // Throws std::invalid_argument (see PositionFit, SmoothDerivative; gains must be positive).
  ForceFit(const RbfBasis& basis, const Eigen::VectorXd& phase, DmpGains gains = {},
           double ridge = 1e-6, int half_window = 3, int degree = 3);

  const RbfBasis& basis() const { return basis_; }
  const Eigen::VectorXd& phase() const { return phase_; }
  DmpGains gains() const { return gains_; }
  // K x T: w_d = P y_d for one dimension's samples y_d (the goal term included).
  const Eigen::MatrixXd& projection() const { return projection_; }

  Eigen::MatrixXd fit_stacked(const Eigen::MatrixXd& stacked) const;  // as PositionFit
  Eigen::VectorXd fit(const Eigen::MatrixXd& positions) const;
  // f_target of one demonstration (T x D), for inspection and tests.
  Eigen::MatrixXd forcing_target(const Eigen::MatrixXd& positions) const;

 private:
  RbfBasis basis_;
  Eigen::VectorXd phase_;
  DmpGains gains_;
  SmoothDerivative derivative_;
  Eigen::MatrixXd projection_;
};

enum class Integrator { kRk4, kSemiImplicitEuler };

// How the stepper evaluates f(s): the tabulated Hermite interpolant (default) or the exact
// exponentials (the reference, and the benchmark's baseline).
enum class Forcing { kTable, kExact };

struct RolloutOptions {
  double duration = 1.0;  // s, the time the phase takes from 0 to 1
  double dt = 0.01;       // s, control (and output) period
  int substeps = 10;      // integration steps per control period
  Integrator integrator = Integrator::kRk4;
  double tolerance = 1e-3;  // m: stop once s = 1 and |x - g| <= tolerance
  double max_extra = 5.0;   // at most this many durations of unforced running after s = 1
};

struct Rollout {
  Eigen::VectorXd time;      // s, one entry per control step, from 0
  Eigen::VectorXd phase;     // s in [0, 1]
  Eigen::MatrixXd position;  // samples x D
  Eigen::MatrixXd velocity;  // samples x D, m/s
  bool converged = false;    // ended within tolerance of g (else: max_extra ran out)
};

class Dmp {
 public:
  // Throws std::invalid_argument if w.size() != basis.size(), w is not finite, or gains <= 0.
  Dmp(const RbfBasis& basis, const Eigen::VectorXd& w, DmpGains gains = {},
      int table_intervals = 2000);

  const RbfBasis& basis() const { return basis_; }
  const Eigen::VectorXd& weights() const { return w_; }
  DmpGains gains() const { return gains_; }
  int dims() const { return basis_.dims(); }

  // f(s) into out[0..D): exact (exponentials, allocation-free), and from the table.
  void forcing_exact(double s, double* out) const;
  void forcing(double s, double* out) const;
  // The table itself (see coeffs_), for the stepper's unrolled loops.
  const double* table() const { return coeffs_.data(); }
  int table_intervals() const { return intervals_; }

  // Open-loop rollout from rest at x0 towards g (both D). Throws std::invalid_argument on
  // wrong sizes, non-finite values or bad options.
  Rollout rollout(const Eigen::VectorXd& x0, const Eigen::VectorXd& g,
                  const RolloutOptions& options) const;

 private:
  RbfBasis basis_;
  Eigen::VectorXd w_;
  DmpGains gains_;
  int intervals_;
  // Per interval i of the phase grid, the cubic Hermite interpolant of f as polynomial
  // coefficients in t = s N - i: coeffs_[(4 i + p) D + d] multiplies t^p in dimension d.
  Eigen::VectorXd coeffs_;
};

// Step-wise closed-loop integration of a Dmp (which must outlive it). After construction,
// step() allocates nothing. State is kept in phase units; the accessors convert to seconds.
class DmpStepper {
 public:
  DmpStepper(const Dmp& dmp, const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
             double duration, int substeps = 10, Integrator integrator = Integrator::kRk4,
             Forcing forcing = Forcing::kTable);

  // Start again from rest at x0 with the goal g, at phase 0; allocation-free.
  void reset(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal);

  // Replace the state with a measurement (position in m, velocity in m/s) or the goal.
  void set_position(const Eigen::VectorXd& x);
  void set_velocity(const Eigen::VectorXd& v);
  void set_goal(const Eigen::VectorXd& g);

  // Advance by dt seconds in `substeps` equal steps.
  void step(double dt);

  const Eigen::VectorXd& position() const { return x_; }
  // Velocity in m/s into out (resized only if its size differs).
  void velocity(Eigen::VectorXd& out) const;
  const Eigen::VectorXd& goal() const { return g_; }
  double phase() const { return u_ < 1.0 ? u_ : 1.0; }
  double phase_time() const { return u_; }
  double duration() const { return duration_; }
  double distance_to_goal() const;

 private:
  void accel(const double* f, const double* x, const double* v, double* a) const;
  void forcing(double u, double* out) const;
  void add_shift(double u, int dims, double* out) const;
  void update_rk4(double h);

  const Dmp* dmp_;
  double duration_;
  int substeps_;
  Integrator integrator_;
  Forcing forcing_;
  double u_ = 0.0;
  Eigen::VectorXd x_, v_, g_;         // position, phase velocity dx/du, goal
  Eigen::VectorXd x0_;                // the start (the reference's origin)
  Eigen::VectorXd a_, f0_, fh_, f1_;  // acceleration; forcing at u, u + h/2, u + h
  Eigen::Matrix2d m_;                 // RK4 step of the linear part, for the step rk4_h_
  Eigen::Vector2d p0_, ph_, p1_;      // RK4 step's response to the forcing at its stages
  double rk4_h_ = -1.0;
};

}  // namespace cmpflow::primitives
