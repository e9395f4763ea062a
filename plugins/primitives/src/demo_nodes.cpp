// primitives.SyntheticDemos: smooth 3-D approach paths made from a seed, so that graphs, tests
// and docs can exercise the primitives without the scene plugin's planner.
#include <cmath>
#include <numbers>
#include <random>

#include "node_util.hpp"

namespace cmpflow::primitives::nodes {
namespace {

class SyntheticDemos : public Node {
 public:
  static constexpr const char* kType = "primitives.SyntheticDemos";
  static Contract contract() {
    Contract c(kType,
               "Emit smooth minimum-jerk approach paths from start to end with random sideways "
               "and vertical bumps (test data)");
    c.output("trajectory", "Trajectory", Port::kStream, "a path per tick, at rest at both ends")
        .param_int("count", 10, 0, 10000000, "ticks")
        .param_int("samples", 100, 2, 1000000, "phase samples per path")
        .param_floats("start", {0.6, 0.2, 0.3}, "start point (m, base frame)")
        .param_floats("end", {1.4, 0.8, 0.3}, "end point")
        .param_float("side", 0.15, 0.0, 10.0, "m: sideways bump drawn from [-side, side]")
        .param_float("lift", 0.1, 0.0, 10.0, "m: vertical bump drawn from [0, lift]")
        .reentrant();
    return c;
  }
  void open(Context& ctx) override {
    const auto& a = ctx.params().get_floats("start");
    const auto& b = ctx.params().get_floats("end");
    if (a.size() != 3 || b.size() != 3) {
      fail(ctx, kType,
           "'start' and 'end' need 3 coordinates, got " + std::to_string(a.size()) + " and " +
               std::to_string(b.size()));
    }
    ctx.set_ticks(ctx.params().get_int("count"));
  }
  void process(Context& ctx) override {
    const Params& p = ctx.params();
    const auto& av = p.get_floats("start");
    const auto& bv = p.get_floats("end");
    const Eigen::Vector3d a(av[0], av[1], av[2]), b(bv[0], bv[1], bv[2]);
    auto rng = ctx.rng();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double side = p.get_float("side") * (2.0 * u(rng) - 1.0);
    const double lift = p.get_float("lift") * u(rng);
    // Sideways: horizontal and perpendicular to the straight line.
    Eigen::Vector3d dir = b - a;
    Eigen::Vector3d across(-dir.y(), dir.x(), 0.0);
    across = across.norm() > 1e-12 ? across.normalized() : Eigen::Vector3d::UnitY();
    common::Trajectory t;
    t.phase = RbfBasis::uniform_phase(p.get_int("samples"));
    t.positions.resize(t.phase.size(), 3);
    for (Eigen::Index i = 0; i < t.phase.size(); ++i) {
      const double s = t.phase(i);
      const double m = min_jerk(s);
      const double bump = std::sin(std::numbers::pi * m);
      t.positions.row(i) =
          (a + dir * m + across * side * bump + Eigen::Vector3d::UnitZ() * lift * bump).transpose();
    }
    ctx.out("trajectory", std::move(t));
  }
};

}  // namespace

void register_demo_nodes(Registrar& r) { r.add_node<SyntheticDemos>(); }

}  // namespace cmpflow::primitives::nodes
