// primitives.FitWeights and primitives.FitDistribution.
#include <memory>
#include <mutex>
#include <vector>

#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/position.hpp"
#include "cmpflow/primitives/promp.hpp"
#include "node_util.hpp"

namespace cmpflow::primitives::nodes {
namespace {

// Trajectory -> RBF weights, one per tick. The fit's projection depends only on the phase
// samples and the params, so it is built once and reused while the phase stays the same.
class FitWeights : public Node {
 public:
  static constexpr const char* kType = "primitives.FitWeights";
  static Contract contract() {
    Contract c(kType, "Fit RBF weights to a demonstration, in position or force space");
    c.input("trajectory", "Trajectory", Port::kStream, "a demonstration (T x D, T >= kernels)")
        .output("weights", "Weights", Port::kStream, "its weights, with basis, space and gains")
        .output("goal", "Goal", Port::kStream, "its last point (the force-space fit's g)")
        .param_choice("space", "position", {"position", "force"},
                      "position: tau = Phi^T w (ridge, eqs. 2-3); force: DMP forcing term (eq. 9)")
        .param_int("kernels", 15, 2, 500, "RBF kernels per dimension")
        .param_float("width", 1.5, 0.05, 20.0, "kernel std as a multiple of the centre spacing")
        .param_float("ridge", 1e-6, 0.0, 1e3, "ridge regularisation lambda")
        .param_float("stiffness", 64.0, 1e-3, 1e6, "force space: K, in phase time")
        .param_float("damping", 24.0, 1e-3, 1e4, "force space: B (critical: 2 sqrt(K))")
        .param_choice("reference", "none", {"none", "min_jerk"},
                      "force space: none = the paper's eq. 4; min_jerk = the spring tracks a "
                      "minimum-jerk line from the start to the goal and the weights hold only the "
                      "departure from it (docs/primitives.md, \"Reference\")")
        .param_choice("time_law", "as_given", {"as_given", "min_jerk"},
                      "as_given: fit the samples at their phases; min_jerk: re-time the path "
                      "rest-to-rest first (for constant-speed demonstrations, e.g. by arc length)")
        .param_int("derivative_window", 3, 1, 50,
                   "force space: half-window of the Savitzky-Golay derivatives (cubic)")
        .reentrant();
    return c;
  }

  void open(Context& ctx) override {
    const Params& p = ctx.params();
    force_ = p.get_string("space") == "force";
    kernels_ = static_cast<int>(p.get_int("kernels"));
    width_ = p.get_float("width");
    ridge_ = p.get_float("ridge");
    gains_ = {p.get_float("stiffness"), p.get_float("damping"),
              p.get_string("reference") == "min_jerk"};
    window_ = static_cast<int>(p.get_int("derivative_window"));
    retime_ = p.get_string("time_law") == "min_jerk";
  }

  void process(Context& ctx) override {
    const auto& t = ctx.in<common::Trajectory>("trajectory");
    check_trajectory(ctx, kType, "trajectory", t);
    if (t.samples() < kernels_) {
      fail(ctx, kType,
           "trajectory has " + std::to_string(t.samples()) + " samples, too few for " +
               std::to_string(kernels_) + " kernels (need at least as many samples as kernels)");
    }
    if (force_ && t.samples() < 2 * window_ + 1) {
      fail(ctx, kType,
           "trajectory has " + std::to_string(t.samples()) +
               " samples, too few for force-space derivatives over a window of " +
               std::to_string(2 * window_ + 1));
    }
    const auto dims = static_cast<int>(t.dims());
    common::Weights w;
    w.basis = {kernels_, width_, dims};
    w.space = force_ ? common::Space::kForce : common::Space::kPosition;
    guarded(ctx, kType, [&] {
      const Eigen::MatrixXd retimed =
          retime_ ? retime_min_jerk(t.phase, t.positions) : Eigen::MatrixXd();
      const Eigen::MatrixXd& y = retime_ ? retimed : t.positions;
      if (force_) {
        w.w = force_fit(t.phase, dims)->fit(y);
        w.stiffness = gains_.stiffness;
        w.damping = gains_.damping;
        w.min_jerk_reference = gains_.min_jerk_reference;
      } else {
        w.w = position_fit(t.phase, dims)->fit(y);
      }
      return 0;
    });
    common::Goal g;
    g.position = t.positions.row(t.samples() - 1).transpose();
    g.source = common::GoalSource::kLastPoint;
    ctx.out("weights", std::move(w));
    ctx.out("goal", std::move(g));
  }

 private:
  template <class Fit, class Make>
  std::shared_ptr<const Fit> cached(std::shared_ptr<const Fit>& slot, const Eigen::VectorXd& phase,
                                    int dims, Make make) const {
    {
      std::lock_guard lock(mutex_);
      if (slot && slot->basis().dims() == dims && slot->phase().size() == phase.size() &&
          slot->phase() == phase) {
        return slot;
      }
    }
    auto fit = make();  // outside the lock: ticks with other phases do not wait
    std::lock_guard lock(mutex_);
    slot = fit;
    return fit;
  }
  std::shared_ptr<const PositionFit> position_fit(const Eigen::VectorXd& phase, int dims) const {
    return cached(position_, phase, dims, [&] {
      return std::make_shared<const PositionFit>(RbfBasis(kernels_, width_, dims), phase, ridge_);
    });
  }
  std::shared_ptr<const ForceFit> force_fit(const Eigen::VectorXd& phase, int dims) const {
    return cached(force_fit_, phase, dims, [&] {
      return std::make_shared<const ForceFit>(RbfBasis(kernels_, width_, dims), phase, gains_,
                                              ridge_, window_, 3);
    });
  }

  bool force_ = false, retime_ = false;
  int kernels_ = 15, window_ = 3;
  double width_ = 1.5, ridge_ = 1e-6;
  DmpGains gains_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const PositionFit> position_;
  mutable std::shared_ptr<const ForceFit> force_fit_;
};

// A stream of weights -> their Gaussian N(mu_w, Sigma_w) (aggregates; sets its output in close).
class FitDistribution : public Node {
 public:
  static constexpr const char* kType = "primitives.FitDistribution";
  static Contract contract() {
    Contract c(kType, "Fit a Gaussian over weight vectors (the ProMP weight distribution)");
    c.input("weights", "Weights", Port::kStream, "weight vectors, all of one basis and space")
        .output("distribution", "WeightDistribution", Port::kValue, "N(mean, cov) over them")
        .param_float("regularisation", 1e-8, 0.0, 1e3,
                     "added to the covariance's diagonal (keeps it positive definite)")
        .param_float("observation_std", 1e-3, 0.0, 10.0,
                     "m: std of the trajectory noise around Phi^T w (ProMP's Sigma_y)");
    return c;
  }

  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(ctx, kType, w);
    if (!columns_.empty()) {
      const auto& first = first_;
      if (!(w.basis == first.basis) || w.space != first.space || w.stiffness != first.stiffness ||
          w.damping != first.damping || w.min_jerk_reference != first.min_jerk_reference) {
        fail(ctx, kType,
             std::string("weights differ from the first tick's: ") +
                 std::to_string(w.basis.kernels) + " kernels x " + std::to_string(w.basis.dims) +
                 " dims, " + common::to_string(w.space) + " space, here vs " +
                 std::to_string(first.basis.kernels) + " x " + std::to_string(first.basis.dims) +
                 ", " + common::to_string(first.space) + " at first");
      }
    } else {
      first_ = w;
    }
    columns_.push_back(w.w);
  }

  void close(Context& ctx) override {
    if (columns_.empty()) fail(ctx, kType, "no weights arrived: cannot fit a distribution to none");
    Eigen::MatrixXd m(first_.basis.size(), static_cast<Eigen::Index>(columns_.size()));
    for (std::size_t i = 0; i < columns_.size(); ++i)
      m.col(static_cast<Eigen::Index>(i)) = columns_[i];
    const double sd = ctx.params().get_float("observation_std");
    const ProMp promp = guarded(ctx, kType, [&] {
      return ProMp::fit(basis_of(first_.basis), m, ctx.params().get_float("regularisation"),
                        sd * sd);
    });
    common::WeightDistribution d;
    d.mean = promp.mean();
    d.cov = promp.cov();
    d.basis = first_.basis;
    d.space = first_.space;
    d.stiffness = first_.stiffness;
    d.damping = first_.damping;
    d.min_jerk_reference = first_.min_jerk_reference;
    d.observation_variance = promp.observation_variance();
    ctx.log("fitted N(mu_w, Sigma_w) to " + std::to_string(columns_.size()) +
            " weight vectors of " + std::to_string(m.rows()) + " entries");
    ctx.out("distribution", std::move(d));
  }

 private:
  common::Weights first_;
  std::vector<Eigen::VectorXd> columns_;
};

}  // namespace

void register_fit_nodes(Registrar& r) {
  r.add_node<FitWeights>();
  r.add_node<FitDistribution>();
}

}  // namespace cmpflow::primitives::nodes
