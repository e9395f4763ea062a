// primitives.SyntheticDemos: smooth 3-D approach paths made from a seed, so that graphs, tests
// and docs can exercise the primitives without the scene plugin's planner.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "node_util.hpp"

namespace cmpflow::primitives::nodes {
namespace {

struct DemoOptions {
  std::int64_t count = 10;
  int samples = 100;
  std::array<double, 3> start{0.6, 0.2, 0.3};
  std::array<double, 3> end{1.4, 0.8, 0.3};
  double side = 0.15;
  double lift = 0.1;
};

class SyntheticDemos : public Node {
 public:
  static constexpr const char* kType = "primitives.SyntheticDemos";
  static Contract contract() {
    Contract c(kType,
               "Emit smooth minimum-jerk approach paths from start to end with random sideways "
               "and vertical bumps (test data)");
    c.output("trajectory", "Trajectory", Port::kStream, "a path per tick, at rest at both ends")
        .param("count", &DemoOptions::count, 0, 10000000, "ticks")
        .param("samples", &DemoOptions::samples, 2, 1000000, "phase samples per path")
        .param("start", &DemoOptions::start, "start point (m, base frame)")
        .param("end", &DemoOptions::end, "end point")
        .param("side", &DemoOptions::side, 0.0, 10.0, "m: sideways bump drawn from [-side, side]")
        .param("lift", &DemoOptions::lift, 0.0, 10.0, "m: vertical bump drawn from [0, lift]")
        .reentrant();
    return c;
  }
  void open(Context& ctx) override {
    opt_ = ctx.options<DemoOptions>();
    ctx.set_ticks(opt_.count);
  }
  void process(Context& ctx) override {
    const Eigen::Vector3d a(opt_.start.data()), b(opt_.end.data());
    auto rng = ctx.rng();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double side = opt_.side * (2.0 * u(rng) - 1.0);
    const double lift = opt_.lift * u(rng);
    // Sideways: horizontal and perpendicular to the straight line.
    Eigen::Vector3d dir = b - a;
    Eigen::Vector3d across(-dir.y(), dir.x(), 0.0);
    across = across.norm() > 1e-12 ? across.normalized() : Eigen::Vector3d::UnitY();
    common::Trajectory t;
    t.phase = RbfBasis::uniform_phase(opt_.samples);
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

 private:
  DemoOptions opt_;
};

}  // namespace

void register_demo_nodes(Registrar& r) { r.add_node<SyntheticDemos>(); }

}  // namespace cmpflow::primitives::nodes
