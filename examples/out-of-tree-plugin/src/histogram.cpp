// The histogram plugin: a value type of its own (Histogram, with a serializer, so the cache stores
// it) and one node that counts a stream of numbers into it. Built outside cmpflow's tree against
// an installed cmpflow (see ../README.md).
#include <cmath>
#include <cmpflow/plugin.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "histogram.hpp"

namespace histogram {

struct Options {  // the node's settings: each default is written once, here
  std::int64_t bins = 10;
  double lo = 0.0;
  double hi = 1.0;
};

class Count : public cmpflow::Node {
 public:
  // The contract: what the node takes and gives, readable without the body.
  static cmpflow::Contract contract() {
    return cmpflow::Contract("histogram.Count",
                             "Counts a stream of numbers into equal-width bins over [lo, hi)")
        .input("x", "Float", cmpflow::Port::kStream, "the numbers, one per tick")
        .output("histogram", "Histogram", cmpflow::Port::kValue, "the counts per bin")
        .output("outside", "Int", cmpflow::Port::kValue,
                "numbers below lo, at or above hi, or not finite")
        .param("bins", &Options::bins, 1, 100000, "how many bins")
        .param("lo", &Options::lo, -1e12, 1e12, "the first bin's lower edge")
        .param("hi", &Options::hi, -1e12, 1e12, "the last bin's upper edge (exclusive)");
  }

  void open(cmpflow::Context& ctx) override {
    const Options opt = ctx.options<Options>();
    if (!(opt.hi > opt.lo)) {
      throw cmpflow::Error("hi (" + std::to_string(opt.hi) + ") must be greater than lo (" +
                           std::to_string(opt.lo) + ")");
    }
    h_.lo = opt.lo;
    h_.hi = opt.hi;
    h_.counts.assign(static_cast<std::size_t>(opt.bins), 0);
  }

  void process(cmpflow::Context& ctx) override {  // once per tick, in tick order
    const double x = ctx.in<double>("x");
    const auto bin = h_.bin_of(x);
    if (bin) {
      ++h_.counts[*bin];
    } else {
      ++outside_;
    }
  }

  void close(cmpflow::Context& ctx) override {  // an aggregator sets its values here
    ctx.log(std::to_string(h_.total()) + " numbers in " + std::to_string(h_.counts.size()) +
            " bins, " + std::to_string(outside_) + " outside");
    ctx.out<Histogram>("histogram", h_);
    ctx.out<std::int64_t>("outside", outside_);
  }

 private:
  Histogram h_;
  std::int64_t outside_ = 0;
};

}  // namespace histogram

CMPFLOW_PLUGIN("histogram", "1.0.0", registrar) {
  registrar.add_type<histogram::Histogram>("Histogram", "counts of numbers in equal-width bins",
                                           &histogram::save, &histogram::load);
  registrar.add_node<histogram::Count>();
}
