// The examples plugin: a stream source, a reentrant map, an aggregator and a report writer.
// Domain-free; the smallest complete picture of values, streams, params, seeds and artifacts.
#include <cmath>
#include <fstream>
#include <random>

#include <cmpflow/plugin.hpp>

namespace cmpflow::examples {
namespace {

class Range : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Range", "Emits count numbers start, start+step, ... (a stream source)")
        .output("x", "Float", Port::kStream, "one number per tick")
        .param_int("count", 10, 0, 100000000, "how many ticks")
        .param_float("start", 0.0, -1e12, 1e12, "first number")
        .param_float("step", 1.0, -1e12, 1e12, "increment")
        .param_float("noise", 0.0, 0.0, 1e6, "std. dev. of Gaussian noise, seeded per tick")
        .reentrant();
  }
  void open(Context& ctx) override { ctx.set_ticks(ctx.params().get_int("count")); }
  void process(Context& ctx) override {
    const Params& p = ctx.params();
    double x = p.get_float("start") + p.get_float("step") * static_cast<double>(ctx.tick());
    if (p.get_float("noise") > 0) {
      auto rng = ctx.rng();
      x += std::normal_distribution<double>(0.0, p.get_float("noise"))(rng);
    }
    ctx.out<double>("x", x);
  }
};

class Power : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Power", "Raises each packet to a power (reentrant: ticks in parallel)")
        .input("x", "Float", Port::kStream, "numbers")
        .output("y", "Float", Port::kStream, "x^exponent")
        .param_float("exponent", 2.0, -10.0, 10.0, "the power")
        .reentrant();
  }
  void process(Context& ctx) override {
    ctx.out<double>("y", std::pow(ctx.in<double>("x"), ctx.params().get_float("exponent")));
  }
};

class Summary : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Summary", "Count, mean and standard deviation of a stream")
        .input("x", "Float", Port::kStream, "numbers")
        .output("mean", "Float", Port::kValue, "their mean")
        .output("std", "Float", Port::kValue, "their sample standard deviation")
        .output("count", "Int", Port::kValue, "how many");
  }
  void process(Context& ctx) override {
    // Welford's update: one pass, numerically stable.
    const double x = ctx.in<double>("x");
    ++n_;
    const double d = x - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (x - mean_);
  }
  void close(Context& ctx) override {
    ctx.out<double>("mean", mean_);
    ctx.out<double>("std", n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0);
    ctx.out<std::int64_t>("count", n_);
  }

 private:
  std::int64_t n_ = 0;
  double mean_ = 0, m2_ = 0;
};

class Report : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Report", "Writes a Markdown report of a summary to the run directory")
        .input("mean", "Float", Port::kValue, "a mean")
        .input("std", "Float", Port::kValue, "a standard deviation")
        .input("count", "Int", Port::kValue, "a count")
        .output("path", "String", Port::kValue, "the report's path")
        .param_string("title", "Summary", "the report's heading")
        .uncacheable();  // it writes into this run's directory
  }
  void process(Context& ctx) override {
    const auto path = ctx.artifacts_dir() / "report.md";
    std::ofstream(path) << "# " << ctx.params().get_string("title") << "\n\n"
                        << "| count | mean | std |\n|---|---|---|\n| " << ctx.in<std::int64_t>("count")
                        << " | " << ctx.in<double>("mean") << " | " << ctx.in<double>("std") << " |\n";
    ctx.log("wrote " + path.string());
    ctx.out<std::string>("path", path.string());
  }
};

}  // namespace
}  // namespace cmpflow::examples

CMPFLOW_PLUGIN("examples", "0.1.0", r) {
  r.add_node<cmpflow::examples::Range>();
  r.add_node<cmpflow::examples::Power>();
  r.add_node<cmpflow::examples::Summary>();
  r.add_node<cmpflow::examples::Report>();
}
