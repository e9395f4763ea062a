// The examples plugin: a stream source, a reentrant map, an aggregator and a report writer.
// Domain-free; the smallest complete picture of values, streams, params, seeds and artifacts.
#include <cmath>
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/plugin.hpp>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>

namespace cmpflow::examples {
namespace {

struct RangeOptions {
  std::int64_t count = 10;
  double start = 0.0, step = 1.0, noise = 0.0;
};

class Range : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Range",
                    "Emits count numbers start, start+step, ... (a stream source)")
        .output("x", "Float", Port::kStream, "one number per tick")
        .param("count", &RangeOptions::count, 0, 100000000, "how many ticks")
        .param("start", &RangeOptions::start, -1e12, 1e12, "first number")
        .param("step", &RangeOptions::step, -1e12, 1e12, "increment")
        .param("noise", &RangeOptions::noise, 0.0, 1e6,
               "std. dev. of Gaussian noise, seeded per tick")
        .reentrant();
  }
  void open(Context& ctx) override {
    opt_ = ctx.options<RangeOptions>();
    ctx.set_ticks(opt_.count);
  }
  void process(Context& ctx) override {
    double x = opt_.start + opt_.step * static_cast<double>(ctx.tick());
    if (opt_.noise > 0) {
      auto rng = ctx.rng();
      x += std::normal_distribution<double>(0.0, opt_.noise)(rng);
    }
    ctx.out<double>("x", x);
  }

 private:
  RangeOptions opt_;
};

struct PowerOptions {
  double exponent = 2.0;
};

class Power : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Power",
                    "Raises each packet to a power (reentrant: ticks in parallel)")
        .input("x", "Float", Port::kStream, "numbers")
        .output("y", "Float", Port::kStream, "x^exponent")
        .param("exponent", &PowerOptions::exponent, -10.0, 10.0, "the power")
        .reentrant();
  }
  void open(Context& ctx) override { opt_ = ctx.options<PowerOptions>(); }
  void process(Context& ctx) override {
    ctx.out<double>("y", std::pow(ctx.in<double>("x"), opt_.exponent));
  }

 private:
  PowerOptions opt_;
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

struct ReportOptions {
  std::string title = "Summary";
};

class Report : public Node {
 public:
  static Contract contract() {
    return Contract("examples.Report", "Writes a Markdown report of a summary to the run directory")
        .input("mean", "Float", Port::kValue, "a mean")
        .input("std", "Float", Port::kValue, "a standard deviation")
        .input("count", "Int", Port::kValue, "a count")
        .output("path", "String", Port::kValue, "the report's path")
        .param("title", &ReportOptions::title, "the report's heading")
        .uncacheable();  // it writes into this run's directory
  }
  void process(Context& ctx) override {
    const auto path = ctx.artifacts_dir() / "report.md";
    std::ostringstream text;
    text << "# " << ctx.options<ReportOptions>().title << "\n\n"
         << "| count | mean | std |\n|---|---|---|\n| " << ctx.in<std::int64_t>("count") << " | "
         << ctx.in<double>("mean") << " | " << ctx.in<double>("std") << " |\n";
    write_file_atomic(path, text.str());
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
