// primitives.Condition and primitives.Sample: the ProMP toolkit on WeightDistribution values.
#include <cstdint>
#include <memory>
#include <vector>

#include "cmpflow/primitives/promp.hpp"
#include "node_util.hpp"

namespace cmpflow::primitives::nodes {
namespace {

void check_distribution(const common::WeightDistribution& d) {
  const Eigen::Index n = d.basis.size();
  if (d.basis.kernels < 2 || d.basis.dims < 1 || d.mean.size() != n || d.cov.rows() != n ||
      d.cov.cols() != n) {
    throw Error("distribution has a mean of " + std::to_string(d.mean.size()) +
                " entries and a covariance of " + size_str(d.cov.rows(), d.cov.cols()) + " for " +
                std::to_string(d.basis.kernels) + " kernels x " + std::to_string(d.basis.dims) +
                " dims (" + std::to_string(n) + ")");
  }
}

ProMp to_promp(const common::WeightDistribution& d) {
  check_distribution(d);
  return ProMp(basis_of(d.basis), d.mean, d.cov, d.observation_variance);
}

common::WeightDistribution with(const common::WeightDistribution& like, const ProMp& p) {
  common::WeightDistribution d = like;
  d.mean = p.mean();
  d.cov = p.cov();
  return d;
}

struct ConditionOptions {
  std::vector<double> phases, points;
  double sigma = 1e-3;
};

// Via-point conditioning (Paraschos et al. 2013): points from the params and/or a goal at s = 1.
class Condition : public Node {
 public:
  static constexpr const char* kType = "primitives.Condition";
  static Contract contract() {
    Contract c(kType, "Condition a position-space weight distribution on via-points");
    c.input("distribution", "WeightDistribution", Port::kValue, "position-space N(mu_w, Sigma_w)")
        .optional_input("goal", "Goal", Port::kValue, "an extra via-point at s = 1")
        .output("distribution", "WeightDistribution", Port::kValue, "the conditioned distribution")
        .param("phases", &ConditionOptions::phases, "phases of the via-points, each in [0, 1]")
        .param("points", &ConditionOptions::points,
               "the via-points, D coordinates each, one after the other")
        .param("sigma", &ConditionOptions::sigma, 0.0, 10.0,
               "m: std of each via-point observation");
    return c;
  }
  void open(Context& ctx) override { opt_ = ctx.options<ConditionOptions>(); }
  void process(Context& ctx) override {
    const auto& d = ctx.in<common::WeightDistribution>("distribution");
    if (d.space != common::Space::kPosition) {
      throw Error(
          "distribution is in force space: via-points are positions, condition a "
          "position-space distribution");
    }
    const ProMp prior = to_promp(d);
    const int dims = d.basis.dims;
    const auto& phases = opt_.phases;
    const auto& points = opt_.points;
    if (points.size() != phases.size() * static_cast<std::size_t>(dims)) {
      throw Error("'points' has " + std::to_string(points.size()) + " numbers for " +
                  std::to_string(phases.size()) + " phases of " + std::to_string(dims) +
                  " dims (expected " + std::to_string(phases.size() * dims) + ")");
    }
    const bool goal = ctx.has_input("goal");
    const auto m = static_cast<Eigen::Index>(phases.size()) + (goal ? 1 : 0);
    if (m == 0) throw Error("no via-points: set 'phases' and 'points' or wire 'goal'");
    Eigen::VectorXd s(m);
    Eigen::MatrixXd y(m, dims);
    for (std::size_t i = 0; i < phases.size(); ++i) {
      if (!(phases[i] >= 0.0 && phases[i] <= 1.0)) {
        throw Error("via-point phase " + std::to_string(phases[i]) + " is not in [0, 1]");
      }
      s(static_cast<Eigen::Index>(i)) = phases[i];
      for (int k = 0; k < dims; ++k) y(static_cast<Eigen::Index>(i), k) = points[i * dims + k];
    }
    if (goal) {
      const Eigen::VectorXd& g = ctx.in<common::Goal>("goal").position;
      check_point("goal", g, dims);
      s(m - 1) = 1.0;
      y.row(m - 1) = g.transpose();
    }
    const double sigma = opt_.sigma;
    const ProMp post = prior.condition(s, y, sigma * sigma);
    ctx.out("distribution", with(d, post));
  }

 private:
  ConditionOptions opt_;
};

struct SampleOptions {
  std::int64_t count = 10;
  bool mean = false;
};

// Draws weight vectors from a distribution: a stream source of `count` ticks.
class Sample : public Node {
 public:
  static constexpr const char* kType = "primitives.Sample";
  static Contract contract() {
    Contract c(kType, "Draw weight vectors from a weight distribution, one per tick");
    c.input("distribution", "WeightDistribution", Port::kValue, "N(mu_w, Sigma_w)")
        .output("weights", "Weights", Port::kStream, "a draw per tick (seeded per tick)")
        .param("count", &SampleOptions::count, 0, 100000000, "ticks")
        .param("mean", &SampleOptions::mean, "emit the mean on every tick instead of draws")
        .reentrant();
    return c;
  }
  void open(Context& ctx) override {
    opt_ = ctx.options<SampleOptions>();
    promp_ = std::make_unique<ProMp>(to_promp(ctx.in<common::WeightDistribution>("distribution")));
    ctx.set_ticks(opt_.count);
  }
  void process(Context& ctx) override {
    const auto& d = ctx.in<common::WeightDistribution>("distribution");
    common::Weights w;
    w.basis = d.basis;
    w.space = d.space;
    w.stiffness = d.stiffness;
    w.damping = d.damping;
    w.min_jerk_reference = d.min_jerk_reference;
    if (opt_.mean) {
      w.w = promp_->mean();
    } else {
      auto rng = ctx.rng();
      w.w = promp_->sample(rng, 1).col(0);
    }
    ctx.out("weights", std::move(w));
  }

 private:
  SampleOptions opt_;
  std::unique_ptr<ProMp> promp_;
};

}  // namespace

void register_promp_nodes(Registrar& r) {
  r.add_node<Condition>();
  r.add_node<Sample>();
}

}  // namespace cmpflow::primitives::nodes
