// primitives.Reconstruct, primitives.Integrate and primitives.MakePolicy: from weights to paths
// (open loop) and to policies an executor runs in closed loop.
#include <cmpflow/policy/policy.hpp>
#include <string>
#include <vector>

#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/policies.hpp"
#include "node_util.hpp"

namespace cmpflow::primitives::nodes {
namespace {

struct ReconstructOptions {
  int samples = 100;
  double duration = 0.0;
};

// Position-space weights -> tau(s) = Phi(s)^T w at T evenly spaced phases.
class Reconstruct : public Node {
 public:
  static constexpr const char* kType = "primitives.Reconstruct";
  static Contract contract() {
    Contract c(kType, "Reconstruct the path of position-space weights: tau(s) = Phi(s)^T w");
    c.input("weights", "Weights", Port::kStream, "position-space weights")
        .output("trajectory", "Trajectory", Port::kStream, "the path at `samples` phases")
        .param("samples", &ReconstructOptions::samples, 2, 1000000,
               "phase samples, evenly spaced on [0, 1]")
        .param("duration", &ReconstructOptions::duration, 0.0, 1e6,
               "s: when > 0, times = phase * duration")
        .reentrant();
    return c;
  }
  void open(Context& ctx) override { opt_ = ctx.options<ReconstructOptions>(); }
  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(w);
    if (w.space != common::Space::kPosition) {
      throw Error(
          "weights are in force space: they encode a forcing term, not a path; use "
          "primitives.Integrate with a start and a goal");
    }
    common::Trajectory t;
    t.phase = RbfBasis::uniform_phase(opt_.samples);
    t.positions = basis_of(w.basis).evaluate(w.w, t.phase);
    if (opt_.duration > 0.0) t.times = t.phase * opt_.duration;
    ctx.out("trajectory", std::move(t));
  }

 private:
  ReconstructOptions opt_;
};

struct IntegrateOptions {
  std::vector<double> start, goal;  // when the inputs are not wired
  RolloutOptions rollout;
};

// Force-space weights + start + goal -> the DMP's open-loop rollout, sampled every control step.
class Integrate : public Node {
 public:
  static constexpr const char* kType = "primitives.Integrate";
  static Contract contract() {
    Contract c(kType, "Integrate force-space weights from a start to a goal (the DMP rollout)");
    c.input("weights", "Weights", Port::kStream, "force-space weights")
        .optional_input("start", "Goal", Port::kStream,
                        "start point (a Goal value used as a point); else the `start` param")
        .optional_input("goal", "Goal", Port::kStream, "goal g; else the `goal` param")
        .output("trajectory", "Trajectory", Port::kStream,
                "positions every dt from rest at the start until within tolerance of g; phase "
                "and times included")
        .param("start", &IntegrateOptions::start, "start point when the `start` input is not wired")
        .param("goal", &IntegrateOptions::goal, "goal when the `goal` input is not wired")
        .param("duration", field(&IntegrateOptions::rollout, &RolloutOptions::duration), 1e-3, 1e6,
               "s: time the phase takes from 0 to 1")
        .param("dt", field(&IntegrateOptions::rollout, &RolloutOptions::dt), 1e-6, 10.0,
               "s: control (output) period");
    rollout_params(c, &IntegrateOptions::rollout).reentrant();
    return c;
  }
  void open(Context& ctx) override { opt_ = ctx.options<IntegrateOptions>(); }
  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(w);
    if (w.space != common::Space::kForce) {
      throw Error(
          "weights are in position space: they are the path itself; use primitives.Reconstruct");
    }
    const Eigen::VectorXd x0 = point(ctx, "start", opt_.start, w.basis.dims);
    const Eigen::VectorXd g = point(ctx, "goal", opt_.goal, w.basis.dims);
    const Dmp dmp(basis_of(w.basis), w.w, gains_of(w));
    const Rollout r = dmp.rollout(x0, g, opt_.rollout);
    if (!r.converged) {
      ctx.log("rollout ended " + std::to_string((r.position.bottomRows(1).transpose() - g).norm()) +
              " m from the goal after max_extra; raise max_extra or check the weights");
    }
    common::Trajectory t;
    t.phase = r.phase;
    t.positions = r.position;
    t.times = r.time;
    ctx.out("trajectory", std::move(t));
  }

 private:
  // The point on input `name` if it is wired, else the param's list.
  static Eigen::VectorXd point(const Context& ctx, const std::string& name,
                               const std::vector<double>& v, int dims) {
    Eigen::VectorXd x;
    if (ctx.has_input(name)) {
      x = ctx.in<common::Goal>(name).position;
    } else {
      if (v.empty()) {
        throw Error("no " + name + ": wire the '" + name + "' input or set the '" + name +
                    "' param (" + std::to_string(dims) + " coordinates)");
      }
      x = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    }
    check_point(name, x, dims);
    return x;
  }

  IntegrateOptions opt_;
};

struct PolicyNodeOptions {
  RolloutOptions rollout;  // its duration and dt are not params: the executor sets them
};

// Weights (+ a default goal) -> a Policy the Baxter executor steps in closed loop.
class MakePolicy : public Node {
 public:
  static constexpr const char* kType = "primitives.MakePolicy";
  static Contract contract() {
    Contract c(kType,
               "Package weights as a Policy: force space -> closed-loop DMP, position space -> "
               "open-loop trajectory replay");
    c.input("weights", "Weights", Port::kStream, "weights in either space")
        .optional_input("goal", "Goal", Port::kStream,
                        "default goal for the force-space policy (used when the executor "
                        "starts it with an empty goal)")
        .output("policy", "Policy", Port::kStream, "the policy (never cached)");
    rollout_params(c, &PolicyNodeOptions::rollout).reentrant();
    return c;
  }
  void open(Context& ctx) override { opt_ = ctx.options<PolicyNodeOptions>(); }
  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(w);
    Eigen::VectorXd goal;
    if (ctx.has_input("goal")) {
      goal = ctx.in<common::Goal>("goal").position;
      check_point("goal", goal, w.basis.dims);
    }
    common::PolicyHandle h;
    h.policy = make_policy(w, opt_.rollout, goal);
    ctx.out("policy", std::move(h));
  }

 private:
  PolicyNodeOptions opt_;
};

}  // namespace

void register_rollout_nodes(Registrar& r) {
  r.add_node<Reconstruct>();
  r.add_node<Integrate>();
  r.add_node<MakePolicy>();
}

}  // namespace cmpflow::primitives::nodes
