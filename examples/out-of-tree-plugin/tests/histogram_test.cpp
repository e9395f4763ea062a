// histogram.Count through cmpflow's node testing helper (cmpflow/testing.hpp): params checked as
// a graph's, packets in, outputs out; and the Histogram type through its serializer.
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/registry.hpp>
#include <cmpflow/testing.hpp>
#include <limits>
#include <sstream>

#include "../src/histogram.hpp"

namespace {

const cmpflow::Registry& registry() {
  static cmpflow::Registry r;
  static const bool loaded = (cmpflow::load_plugin_file(r, HISTOGRAM_PLUGIN), true);
  (void)loaded;
  return r;
}

TEST(HistogramCount, CountsPacketsIntoBins) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto out = cmpflow::testkit::NodeRun(registry(), "histogram.Count")
                 .param("bins", 4)
                 .param("lo", 0.0)
                 .param("hi", 2.0)
                 .packets_of<double>("x", {0.0, 0.49, 0.5, 1.2, 1.99, 2.0, -0.1, nan})
                 .run();
  const auto& h = out.value<histogram::Histogram>("histogram");
  EXPECT_EQ(h.counts, (std::vector<std::int64_t>{2, 1, 1, 1}));
  EXPECT_EQ(out.value<std::int64_t>("outside"), 3);  // 2.0 (hi is exclusive), -0.1, NaN
  EXPECT_EQ(out.logs().size(), 1u);
}

TEST(HistogramCount, RefusesAnEmptyRange) {
  const std::string e = cmpflow::testkit::NodeRun(registry(), "histogram.Count")
                            .param("lo", 1.0)
                            .param("hi", 1.0)
                            .packets_of<double>("x", {0.5})
                            .error();
  EXPECT_NE(e.find("hi (1.000000) must be greater than lo (1.000000)"), std::string::npos) << e;
}

TEST(HistogramCount, ParamsAreCheckedAgainstTheContract) {
  EXPECT_THROW(cmpflow::testkit::NodeRun(registry(), "histogram.Count").param("bins", 0),
               cmpflow::Error);
  EXPECT_THROW(cmpflow::testkit::NodeRun(registry(), "histogram.Count").param("bnis", 3),
               cmpflow::Error);
}

TEST(HistogramType, RoundTripsThroughTheCacheSerializer) {
  const cmpflow::TypeInfo& t = registry().type("Histogram");
  ASSERT_TRUE(t.serializable());
  const histogram::Histogram h{-1.0, 3.0, {5, 0, 7}};
  std::stringstream bytes;
  cmpflow::OutArchive out(bytes, {});
  t.save(&h, out);
  cmpflow::InArchive in(bytes, {}, "test");
  const auto back = std::static_pointer_cast<const histogram::Histogram>(t.load(in));
  EXPECT_EQ(back->lo, -1.0);
  EXPECT_EQ(back->hi, 3.0);
  EXPECT_EQ(back->counts, h.counts);
}

TEST(HistogramType, RefusesATruncatedEntry) {
  const cmpflow::TypeInfo& t = registry().type("Histogram");
  std::stringstream bytes;
  cmpflow::OutArchive out(bytes, {});
  out.write(0.0);  // lo, then nothing
  cmpflow::InArchive in(bytes, {}, "test");
  EXPECT_THROW(t.load(in), cmpflow::Error);
}

}  // namespace
