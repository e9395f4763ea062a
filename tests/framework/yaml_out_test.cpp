// The run directory's YAML writer (framework/src/yaml_out.hpp) quotes as yaml-cpp's emitter does,
// and everything it writes reads back as the same strings.
#include <yaml-cpp/yaml.h>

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

}  // namespace
}  // namespace cmpflow::test
