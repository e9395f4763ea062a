#include "cmpflow/primitives/policies.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cmpflow::primitives {

RbfBasis basis_of(const common::BasisSpec& spec) {
  return RbfBasis(spec.kernels, spec.width, spec.dims);
}

DmpGains gains_of(const common::Weights& weights) {
  return {weights.stiffness, weights.damping, weights.min_jerk_reference};
}

void check_weights(const common::Weights& weights) {
  const common::BasisSpec& b = weights.basis;
  if (b.kernels < 2 || b.dims < 1 || !(b.width > 0.0)) {
    throw std::invalid_argument("weights have an invalid basis (" + std::to_string(b.kernels) +
                                " kernels, width " + std::to_string(b.width) + ", " +
                                std::to_string(b.dims) + " dims)");
  }
  if (weights.w.size() != b.size()) {
    throw std::invalid_argument("weights have " + std::to_string(weights.w.size()) +
                                " entries, their basis (" + std::to_string(b.kernels) +
                                " kernels x " + std::to_string(b.dims) + " dims) needs " +
                                std::to_string(b.size()));
  }
  if (!weights.w.allFinite()) throw std::invalid_argument("weights are not finite");
  if (weights.space == common::Space::kForce &&
      (!(weights.stiffness > 0.0) || !(weights.damping > 0.0))) {
    throw std::invalid_argument("force-space weights need positive gains, got stiffness " +
                                std::to_string(weights.stiffness) + ", damping " +
                                std::to_string(weights.damping));
  }
}

namespace {

class DmpRun final : public common::PolicyRun {
 public:
  DmpRun(std::shared_ptr<const Dmp> dmp, const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
         double duration, const RolloutOptions& o)
      : dmp_(std::move(dmp)),
        stepper_(*dmp_, x0, goal, duration, o.substeps, o.integrator),
        tolerance_(o.tolerance),
        max_u_(1.0 + o.max_extra) {}

  bool step(double dt, const Eigen::VectorXd* measured_pos, const Eigen::VectorXd* measured_vel,
            const Eigen::VectorXd* new_goal, Eigen::VectorXd& target_pos,
            Eigen::VectorXd& target_vel) override {
    if (measured_pos != nullptr) stepper_.set_position(*measured_pos);
    if (measured_vel != nullptr) stepper_.set_velocity(*measured_vel);
    if (new_goal != nullptr) stepper_.set_goal(*new_goal);
    stepper_.step(dt);
    if (target_pos.size() != stepper_.position().size())
      target_pos.resize(stepper_.position().size());
    target_pos = stepper_.position();
    stepper_.velocity(target_vel);
    const double u = stepper_.phase_time();
    const bool done = (u >= 1.0 - 1e-9 && stepper_.distance_to_goal() <= tolerance_) || u >= max_u_;
    return !done;
  }
  double phase() const override { return stepper_.phase(); }

 private:
  std::shared_ptr<const Dmp> dmp_;
  DmpStepper stepper_;
  double tolerance_, max_u_;
};

class DmpPolicy final : public common::Policy {
 public:
  DmpPolicy(std::shared_ptr<const Dmp> dmp, const RolloutOptions& o, Eigen::VectorXd default_goal)
      : dmp_(std::move(dmp)), options_(o), default_goal_(std::move(default_goal)) {}

  std::unique_ptr<common::PolicyRun> start(const Eigen::VectorXd& x0, const Eigen::VectorXd& goal,
                                           double duration_s) const override {
    if (goal.size() == 0 && default_goal_.size() == 0) {
      throw std::invalid_argument("force-space policy started without a goal and has no default");
    }
    return std::make_unique<DmpRun>(dmp_, x0, goal.size() > 0 ? goal : default_goal_, duration_s,
                                    options_);
  }
  std::string describe() const override {
    std::ostringstream s;
    s << "force-space DMP (closed loop): " << dmp_->basis().kernels() << " kernels x "
      << dmp_->dims() << " dims, width " << dmp_->basis().width() << ", K "
      << dmp_->gains().stiffness << ", B " << dmp_->gains().damping << ", "
      << (options_.integrator == Integrator::kRk4 ? "RK4" : "semi-implicit Euler") << " x "
      << options_.substeps << " substeps, tolerance " << options_.tolerance << " m";
    if (default_goal_.size() > 0) s << ", default goal [" << default_goal_.transpose() << "]";
    return s.str();
  }
  bool closed_loop() const override { return true; }
  Eigen::Index dims() const override { return dmp_->dims(); }

 private:
  std::shared_ptr<const Dmp> dmp_;
  RolloutOptions options_;
  Eigen::VectorXd default_goal_;
};

// Replays tau(s) = Phi(s)^T w: allocation-free after construction.
class ReplayRun final : public common::PolicyRun {
 public:
  ReplayRun(const RbfBasis& basis, const Eigen::VectorXd& w, double duration)
      : basis_(basis), w_(w), duration_(duration), phi_(basis.kernels()), dphi_(basis.kernels()) {
    if (!(duration > 0.0) || !std::isfinite(duration)) {
      throw std::invalid_argument("duration must be positive, got " + std::to_string(duration));
    }
  }

  bool step(double dt, const Eigen::VectorXd*, const Eigen::VectorXd*, const Eigen::VectorXd*,
            Eigen::VectorXd& target_pos, Eigen::VectorXd& target_vel) override {
    u_ += dt / duration_;
    const double s = u_ < 1.0 ? u_ : 1.0;
    basis_.values_and_derivatives_at(s, phi_.data(), dphi_.data());
    const int k = basis_.kernels(), dims = basis_.dims();
    if (target_pos.size() != dims) target_pos.resize(dims);
    if (target_vel.size() != dims) target_vel.resize(dims);
    for (int d = 0; d < dims; ++d) {
      const auto wd = w_.segment(static_cast<Eigen::Index>(d) * k, k);
      target_pos(d) = phi_.dot(wd);
      target_vel(d) = u_ < 1.0 ? dphi_.dot(wd) / duration_ : 0.0;
    }
    return u_ < 1.0 - 1e-9;
  }
  double phase() const override { return u_ < 1.0 ? u_ : 1.0; }

 private:
  RbfBasis basis_;
  Eigen::VectorXd w_;
  double duration_;
  double u_ = 0.0;
  Eigen::VectorXd phi_, dphi_;
};

class ReplayPolicy final : public common::Policy {
 public:
  ReplayPolicy(RbfBasis basis, Eigen::VectorXd w) : basis_(std::move(basis)), w_(std::move(w)) {}

  std::unique_ptr<common::PolicyRun> start(const Eigen::VectorXd&, const Eigen::VectorXd&,
                                           double duration_s) const override {
    return std::make_unique<ReplayRun>(basis_, w_, duration_s);
  }
  std::string describe() const override {
    std::ostringstream s;
    s << "position-space trajectory solver (open loop: replays Phi(s)^T w, ignores measurements, "
         "start and goal): "
      << basis_.kernels() << " kernels x " << basis_.dims() << " dims, width " << basis_.width();
    return s.str();
  }
  bool closed_loop() const override { return false; }
  Eigen::Index dims() const override { return basis_.dims(); }

 private:
  RbfBasis basis_;
  Eigen::VectorXd w_;
};

}  // namespace

std::shared_ptr<const common::Policy> make_policy(const common::Weights& weights,
                                                  const RolloutOptions& options,
                                                  const Eigen::VectorXd& default_goal) {
  check_weights(weights);
  if (options.substeps < 1 || !(options.tolerance > 0.0) || !(options.max_extra >= 0.0)) {
    throw std::invalid_argument("policy options need substeps >= 1, tolerance > 0, max_extra >= 0");
  }
  const RbfBasis basis = basis_of(weights.basis);
  if (weights.space == common::Space::kPosition) {
    return std::make_shared<ReplayPolicy>(basis, weights.w);
  }
  if (default_goal.size() != 0 && default_goal.size() != basis.dims()) {
    throw std::invalid_argument("default goal has " + std::to_string(default_goal.size()) +
                                " entries, the weights have " + std::to_string(basis.dims()) +
                                " dims");
  }
  auto dmp = std::make_shared<const Dmp>(basis, weights.w, gains_of(weights));
  return std::make_shared<DmpPolicy>(std::move(dmp), options, default_goal);
}

}  // namespace cmpflow::primitives
