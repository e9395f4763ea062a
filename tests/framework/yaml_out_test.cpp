// The run directory's YAML writer (framework/src/yaml_out.hpp) quotes as yaml-cpp's emitter does,
// and everything it writes reads back as the same strings.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>

#include "helpers.hpp"
#include "yaml_out.hpp"

namespace cmpflow::test {
namespace {

const std::vector<std::string> kStrings = {
    "plain", "with space", "a.b", "node.port", "0.029999999999999999", "-0.155", "-", "- x",
    "1e-5", "true", "false", "yes", "null", "~", "Null", "", " lead", "trail ", "a: b", "a:b",
    "ends:", "#hash", "a #b", "a#b", "[x]", "{x}", "x,y", "*ref", "&anchor", "!tag", "|pipe",
    ">fold", "'single'", "\"double\"", "%pct", "@at", "`tick", "?q", "?", ":c", "multi\nline",
    "tab\there", "back\\slash", "CMP − LN", "ünïcode", "${arg}", "a, b", "x\x01y", "min_jerk"};

TEST(YamlOut, ScalarsAreQuotedAsYamlCppQuotesThem) {
  for (const auto& s : kStrings) {
    YAML::Emitter e;
    e << s;
    EXPECT_EQ(detail::yaml_scalar(s), std::string(e.c_str())) << "for '" << s << "'";
  }
}

TEST(YamlOut, EverythingReadsBackAsTheSameString) {
  for (const auto& s : kStrings) {
    detail::YamlLines y;
    y.pair(0, s.empty() ? "k" : s, s).pair_raw(0, "q", detail::yaml_quoted(s));
    const YAML::Node n = YAML::Load(y.str());
    EXPECT_EQ(n[s.empty() ? "k" : s].as<std::string>(), s) << y.str();
    EXPECT_EQ(n["q"].as<std::string>(), s) << y.str();
  }
}

TEST(YamlOut, NestedMapsAndSequencesIndentByTwo) {
  detail::YamlLines y;
  y.key(0, "nodes").key(1, "a").pair(2, "type", "t.T").key(0, "files").item_raw(1, "x.yaml");
  EXPECT_EQ(y.str(), "nodes:\n  a:\n    type: t.T\nfiles:\n  - x.yaml\n");
  const YAML::Node n = YAML::Load(y.str());
  EXPECT_EQ(n["nodes"]["a"]["type"].as<std::string>(), "t.T");
  EXPECT_EQ(n["files"][0].as<std::string>(), "x.yaml");
}

// What the framework wrote for a double before format_g: an ostream of the given precision.
std::string ostream_g(double x, int precision) {
  std::ostringstream s;
  s.precision(precision);
  s << x;
  return s.str();
}

TEST(YamlOut, NumbersAreWrittenAsAnOstreamOfThatPrecisionWritesThem) {
  std::vector<double> xs = {0.0,
                            -0.0,
                            1.0,
                            -1.0,
                            0.1,
                            0.03,
                            1e-5,
                            123456789.0,
                            1e17,
                            1e21,
                            2.5e-300,
                            5e-324,
                            std::numeric_limits<double>::max(),
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN(),
                            0.000123456789012345678,
                            3.14159265358979,
                            100.0,
                            1e16,
                            12345678901234567.0};
  std::mt19937_64 rng(16);
  for (int i = 0; i < 20000; ++i) {  // every magnitude: random bit patterns, then timings
    const std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    if (!std::isnan(x)) xs.push_back(x);
    xs.push_back(std::uniform_real_distribution<double>(0, 100)(rng));
  }
  for (double x : xs) {
    for (int precision : {6, 17}) {
      ASSERT_EQ(detail::format_g(x, precision), ostream_g(x, precision))
          << "precision " << precision;
    }
  }
}

TEST(YamlOut, FloatParamsReadAsBeforeInGraphsAndCacheKeys) {
  EXPECT_EQ(to_string(ParamValue(0.1)), "0.10000000000000001");
  EXPECT_EQ(to_string(ParamValue(2.0)), "2.0");
  EXPECT_EQ(to_string(ParamValue(-0.0)), "-0.0");
  EXPECT_EQ(to_string(ParamValue(1e21)), "1e+21");
  EXPECT_EQ(to_string(ParamValue(std::vector<double>{0.5, 3.0})), "[0.5, 3.0]");
  EXPECT_EQ(to_string(ParamValue(std::numeric_limits<double>::infinity())), "inf");
}

}  // namespace
}  // namespace cmpflow::test
