// primitives.Reconstruct, primitives.Integrate and primitives.MakePolicy: from weights to paths
// (open loop) and to policies an executor runs in closed loop.
#include <cmpflow/common/policy.hpp>

#include "cmpflow/primitives/dmp.hpp"
#include "cmpflow/primitives/policies.hpp"
#include "node_util.hpp"

namespace cmpflow::primitives::nodes {
namespace {

// Position-space weights -> tau(s) = Phi(s)^T w at T evenly spaced phases.
class Reconstruct : public Node {
 public:
  static constexpr const char* kType = "primitives.Reconstruct";
  static Contract contract() {
    Contract c(kType, "Reconstruct the path of position-space weights: tau(s) = Phi(s)^T w");
    c.input("weights", "Weights", Port::kStream, "position-space weights")
        .output("trajectory", "Trajectory", Port::kStream, "the path at `samples` phases")
        .param_int("samples", 100, 2, 1000000, "phase samples, evenly spaced on [0, 1]")
        .param_float("duration", 0.0, 0.0, 1e6, "s: when > 0, times = phase * duration")
        .reentrant();
    return c;
  }
  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(ctx, kType, w);
    if (w.space != common::Space::kPosition) {
      fail(ctx, kType,
           "weights are in force space: they encode a forcing term, not a path; use "
           "primitives.Integrate with a start and a goal");
    }
    common::Trajectory t;
    t.phase = RbfBasis::uniform_phase(ctx.params().get_int("samples"));
    t.positions = guarded(ctx, kType, [&] { return basis_of(w.basis).evaluate(w.w, t.phase); });
    if (const double d = ctx.params().get_float("duration"); d > 0.0) t.times = t.phase * d;
    ctx.out("trajectory", std::move(t));
  }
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
        .param_floats("start", {}, "start point when the `start` input is not wired")
        .param_floats("goal", {}, "goal when the `goal` input is not wired")
        .param_float("duration", 1.0, 1e-3, 1e6, "s: time the phase takes from 0 to 1")
        .param_float("dt", 0.01, 1e-6, 10.0, "s: control (output) period");
    rollout_params(c).reentrant();
    return c;
  }
  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(ctx, kType, w);
    if (w.space != common::Space::kForce) {
      fail(ctx, kType,
           "weights are in position space: they are the path itself; use primitives.Reconstruct");
    }
    const Params& p = ctx.params();
    const Eigen::VectorXd x0 = point(ctx, "start", w.basis.dims);
    const Eigen::VectorXd g = point(ctx, "goal", w.basis.dims);
    RolloutOptions o;
    o.duration = p.get_float("duration");
    o.dt = p.get_float("dt");
    o.substeps = static_cast<int>(p.get_int("substeps"));
    o.integrator = integrator_of(p.get_string("integrator"));
    o.tolerance = p.get_float("tolerance");
    o.max_extra = p.get_float("max_extra");
    const Rollout r = guarded(ctx, kType, [&] {
      const Dmp dmp(basis_of(w.basis), w.w, gains_of(w));
      return dmp.rollout(x0, g, o);
    });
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
  static Eigen::VectorXd point(const Context& ctx, const std::string& name, int dims) {
    Eigen::VectorXd x;
    if (ctx.has_input(name)) {
      x = ctx.in<common::Goal>(name).position;
    } else {
      const auto& v = ctx.params().get_floats(name);
      if (v.empty()) {
        fail(ctx, kType,
             "no " + name + ": wire the '" + name + "' input or set the '" + name + "' param (" +
                 std::to_string(dims) + " coordinates)");
      }
      x = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    }
    check_point(ctx, kType, name, x, dims);
    return x;
  }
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
    rollout_params(c).reentrant();
    return c;
  }
  void process(Context& ctx) override {
    const auto& w = ctx.in<common::Weights>("weights");
    check_weights(ctx, kType, w);
    Eigen::VectorXd goal;
    if (ctx.has_input("goal")) {
      goal = ctx.in<common::Goal>("goal").position;
      check_point(ctx, kType, "goal", goal, w.basis.dims);
    }
    const Params& p = ctx.params();
    PolicyOptions o;
    o.substeps = static_cast<int>(p.get_int("substeps"));
    o.integrator = integrator_of(p.get_string("integrator"));
    o.tolerance = p.get_float("tolerance");
    o.max_extra = p.get_float("max_extra");
    common::PolicyHandle h;
    h.policy = guarded(ctx, kType, [&] { return make_policy(w, o, goal); });
    ctx.out("policy", std::move(h));
  }
};

}  // namespace

void register_rollout_nodes(Registrar& r) {
  r.add_node<Reconstruct>();
  r.add_node<Integrate>();
  r.add_node<MakePolicy>();
}

}  // namespace cmpflow::primitives::nodes
