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

enum class Reference { kNone, kMinJerk };
enum class TimeLaw { kAsGiven, kMinJerk };

struct FitOptions {
  common::Space space = common::Space::kPosition;
  common::BasisSpec basis;  // kernels and width; its dims are the trajectory's
  double ridge = 1e-6;
  DmpGains gains;  // stiffness and damping; min_jerk_reference follows `reference`
  Reference reference = Reference::kNone;
  TimeLaw time_law = TimeLaw::kAsGiven;
  int derivative_window = 3;
};

// Trajectory -> RBF weights, one per tick. The fit's projection depends only on the phase
// samples and the params, so it is built once and reused while the phase stays the same.
class FitWeights : public Node {
 public:
  static constexpr const char* kType = "primitives.FitWeights";
  static Contract contract() {
    using O = FitOptions;
    Contract c(kType, "Fit RBF weights to a demonstration, in position or force space");
    c.input("trajectory", "Trajectory", Port::kStream, "a demonstration (T x D, T >= kernels)")
        .output("weights", "Weights", Port::kStream, "its weights, with basis, space and gains")
        .output("goal", "Goal", Port::kStream, "its last point (the force-space fit's g)")
        .param("space", &O::space,
               {{"position", common::Space::kPosition}, {"force", common::Space::kForce}},
               "position: tau = Phi^T w (ridge, eqs. 2-3); force: DMP forcing term (eq. 9)")
        .param("kernels", field(&O::basis, &common::BasisSpec::kernels), 2, 500,
               "RBF kernels per dimension")
        .param("width", field(&O::basis, &common::BasisSpec::width), 0.05, 20.0,
               "kernel std as a multiple of the centre spacing")
        .param("ridge", &O::ridge, 0.0, 1e3, "ridge regularisation lambda")
        .param("stiffness", field(&O::gains, &DmpGains::stiffness), 1e-3, 1e6,
               "force space: K, in phase time")
        .param("damping", field(&O::gains, &DmpGains::damping), 1e-3, 1e4,
               "force space: B (critical: 2 sqrt(K))")
        .param("reference", &O::reference,
               {{"none", Reference::kNone}, {"min_jerk", Reference::kMinJerk}},
               "force space: none = the paper's eq. 4; min_jerk = the spring tracks a "
               "minimum-jerk line from the start to the goal and the weights hold only the "
               "departure from it (docs/primitives.md, \"Reference\")")
        .param("time_law", &O::time_law,
               {{"as_given", TimeLaw::kAsGiven}, {"min_jerk", TimeLaw::kMinJerk}},
               "as_given: fit the samples at their phases; min_jerk: re-time the path "
               "rest-to-rest first (for constant-speed demonstrations, e.g. by arc length)")
        .param("derivative_window", &O::derivative_window, 1, 50,
               "force space: half-window of the Savitzky-Golay derivatives (cubic)")
        .reentrant();
    return c;
  }

  void open(Context& ctx) override {
    opt_ = ctx.options<FitOptions>();
    opt_.gains.min_jerk_reference = opt_.reference == Reference::kMinJerk;
  }

  void process(Context& ctx) override {
    const auto& t = ctx.in<common::Trajectory>("trajectory");
    check_samples(t);
    const bool force = opt_.space == common::Space::kForce;
    const auto dims = static_cast<int>(t.dims());
    common::Weights w;
    w.basis = {opt_.basis.kernels, opt_.basis.width, dims};
    w.space = opt_.space;
    const bool retime = opt_.time_law == TimeLaw::kMinJerk;
    const Eigen::MatrixXd retimed =
        retime ? retime_min_jerk(t.phase, t.positions) : Eigen::MatrixXd();
    const Eigen::MatrixXd& y = retime ? retimed : t.positions;
    if (force) {
      w.w = force_fit(t.phase, dims)->fit(y);
      w.stiffness = opt_.gains.stiffness;
      w.damping = opt_.gains.damping;
      w.min_jerk_reference = opt_.gains.min_jerk_reference;
    } else {
      w.w = position_fit(t.phase, dims)->fit(y);
    }
    common::Goal g;
    g.position = t.positions.row(t.samples() - 1).transpose();
    g.source = common::GoalSource::kLastPoint;
    ctx.out("weights", std::move(w));
    ctx.out("goal", std::move(g));
  }

 private:
  void check_samples(const common::Trajectory& t) const {
    check_trajectory("trajectory", t);
    if (t.samples() < opt_.basis.kernels) {
      throw Error("trajectory has " + std::to_string(t.samples()) + " samples, too few for " +
                  std::to_string(opt_.basis.kernels) +
                  " kernels (need at least as many samples as kernels)");
    }
    const int window = opt_.derivative_window;
    if (opt_.space == common::Space::kForce && t.samples() < 2 * window + 1) {
      throw Error("trajectory has " + std::to_string(t.samples()) +
                  " samples, too few for force-space derivatives over a window of " +
                  std::to_string(2 * window + 1));
    }
  }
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
      return std::make_shared<const PositionFit>(
          RbfBasis(opt_.basis.kernels, opt_.basis.width, dims), phase, opt_.ridge);
    });
  }
  std::shared_ptr<const ForceFit> force_fit(const Eigen::VectorXd& phase, int dims) const {
    return cached(force_fit_, phase, dims, [&] {
      return std::make_shared<const ForceFit>(RbfBasis(opt_.basis.kernels, opt_.basis.width, dims),
                                              phase, opt_.gains, opt_.ridge, opt_.derivative_window,
                                              3);
    });
  }

  FitOptions opt_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const PositionFit> position_;
  mutable std::shared_ptr<const ForceFit> force_fit_;
};

struct DistributionOptions {
  double regularisation = 1e-8;
  double observation_std = 1e-3;
};

// A stream of weights -> their Gaussian N(mu_w, Sigma_w) (aggregates; sets its output in close).
class FitDistribution : public Node {
 public:
  static constexpr const char* kType = "primitives.FitDistribution";
  static Contract contract() {
    Contract c(kType, "Fit a Gaussian over weight vectors (the ProMP weight distribution)");
    c.input("weights", "Weights", Port::kStream, "weight vectors, all of one basis and space")
        .output("distribution", "WeightDistribution", Port::kValue, "N(mean, cov) over them")
        .param("regularisation", &DistributionOptions::regularisation, 0.0, 1e3,
               "added to the covariance's diagonal (keeps it positive definite)")
        .param("observation_std", &DistributionOptions::observation_std, 0.0, 10.0,
               "m: std of the trajectory noise around Phi^T w (ProMP's Sigma_y)");
    return c;
  }

  void open(Context& ctx) override { opt_ = ctx.options<DistributionOptions>(); }

  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(w);
    if (!columns_.empty()) {
      const auto& first = first_;
      if (!(w.basis == first.basis) || w.space != first.space || w.stiffness != first.stiffness ||
          w.damping != first.damping || w.min_jerk_reference != first.min_jerk_reference) {
        throw Error(std::string("weights differ from the first tick's: ") +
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
    if (columns_.empty()) throw Error("no weights arrived: cannot fit a distribution to none");
    Eigen::MatrixXd m(first_.basis.size(), static_cast<Eigen::Index>(columns_.size()));
    for (std::size_t i = 0; i < columns_.size(); ++i)
      m.col(static_cast<Eigen::Index>(i)) = columns_[i];
    const double sd = opt_.observation_std;
    const ProMp promp = ProMp::fit(basis_of(first_.basis), m, opt_.regularisation, sd * sd);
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
  DistributionOptions opt_;
  common::Weights first_;
  std::vector<Eigen::VectorXd> columns_;
};

}  // namespace

void register_fit_nodes(Registrar& r) {
  r.add_node<FitWeights>();
  r.add_node<FitDistribution>();
}

}  // namespace cmpflow::primitives::nodes
