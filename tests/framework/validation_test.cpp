// Every validation error a user can cause, fed and its message checked (text and line:column).
#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;

TEST(Validation, ValidGraphPasses) {
  const auto g = graph(R"(cmpflow: 1
name: ok
nodes:
  c: {type: test.Const, params: {value: 3}}
  a: {type: test.Add, inputs: {a: c.out, b: c.out}}
outputs: {sum: a.sum}
)");
  ASSERT_EQ(g.nodes.size(), 2u);
  EXPECT_EQ(g.nodes[0].id, "c");  // topological order
  EXPECT_EQ(g.nodes[1].inputs.size(), 2u);
}

TEST(Validation, MalformedYamlHasLineAndColumn) {
  const auto e = errors("cmpflow: 1\nname: x\nnodes:\n  a: {type: test.Const\n");
  EXPECT_THAT(e, HasSubstr("t.yaml:"));
  EXPECT_THAT(e, HasSubstr("malformed YAML"));
}

TEST(Validation, UnknownTopLevelKeySuggests) {
  const auto e = errors("cmpflow: 1\nname: x\nnodez:\n  a: {type: test.Const}\n");
  EXPECT_THAT(e, HasSubstr("t.yaml:3:1: error: unknown key 'nodez' in the graph (did you mean 'nodes'?)"));
}

TEST(Validation, MissingVersionAndName) {
  EXPECT_THAT(errors("name: x\nnodes: {a: {type: test.Const}}\n"),
              HasSubstr("missing required key 'cmpflow'"));
  EXPECT_THAT(errors("cmpflow: 1\nnodes: {a: {type: test.Const}}\n"),
              HasSubstr("missing required key 'name'"));
}

TEST(Validation, UnsupportedVersion) {
  EXPECT_THAT(errors("cmpflow: 2\nname: x\nnodes: {a: {type: test.Const}}\n"),
              HasSubstr("t.yaml:1:10: error: unsupported graph format version '2': this cmpflow reads version 1"));
}

TEST(Validation, UnknownNodeTypeSuggests) {
  const auto e = errors("cmpflow: 1\nname: x\nnodes:\n  c: {type: test.Cnst}\n");
  EXPECT_THAT(e, HasSubstr("t.yaml:4:13: error: node 'c': unknown node type 'test.Cnst' (did you mean 'test.Const'?)"));
}

TEST(Validation, UnknownNodeKeySuggests) {
  const auto e = errors("cmpflow: 1\nname: x\nnodes:\n  c:\n    type: test.Const\n    parms: {value: 1}\n");
  EXPECT_THAT(e, HasSubstr("t.yaml:6:5: error: unknown key 'parms' in node 'c' (did you mean 'params'?)"));
}

TEST(Validation, UnknownParamSuggests) {
  const auto e = errors("cmpflow: 1\nname: x\nnodes:\n  c: {type: test.Const, params: {valu: 1}}\n");
  EXPECT_THAT(e, HasSubstr("t.yaml:4:40: error: node 'c' (test.Const) has no param 'valu' (did you mean 'value'?)"));
}

TEST(Validation, ParamsOfTheWrongKind) {
  const std::string head = "cmpflow: 1\nname: x\nnodes:\n  c:\n    type: test.Const\n    params:\n";
  EXPECT_THAT(errors(head + "      value: abc\n"), HasSubstr("t.yaml:7:14: error: param 'value' of node 'c' (test.Const) must be an integer, found 'abc'"));
  EXPECT_THAT(errors(head + "      flag: maybe\n"), HasSubstr("must be a bool (true or false), found 'maybe'"));
  EXPECT_THAT(errors(head + "      scale: x\n"), HasSubstr("must be a number, found 'x'"));
  EXPECT_THAT(errors(head + "      mode: fsat\n"), HasSubstr("must be one of fast, slow, found 'fsat' (did you mean 'fast'?)"));
  EXPECT_THAT(errors(head + "      list: 3\n"), HasSubstr("must be a list of numbers"));
  EXPECT_THAT(errors(head + "      list: [1, a]\n"), HasSubstr("element 1 must be a number, found 'a'"));
  EXPECT_THAT(errors(head + "      value: [1]\n"), HasSubstr("must be a single int, found a list"));
}

TEST(Validation, ParamsOutOfRange) {
  const std::string head = "cmpflow: 1\nname: x\nnodes:\n  c:\n    type: test.Const\n    params:\n";
  EXPECT_THAT(errors(head + "      value: 2000000\n"),
              HasSubstr("t.yaml:7:14: error: param 'value' of node 'c' (test.Const) = 2000000 is out of range [-1000000, 1000000]"));
  EXPECT_THAT(errors(head + "      scale: -0.5\n"), HasSubstr("= -0.5 is out of range [0.0, 10.0]"));
}

TEST(Validation, UnknownInputPortSuggests) {
  const auto e = errors(R"(cmpflow: 1
name: x
nodes:
  c: {type: test.Const}
  a: {type: test.Add, inputs: {aa: c.out, a: c.out}}
)");
  EXPECT_THAT(e, HasSubstr("t.yaml:5:36: error: node 'a' (test.Add) has no input port 'aa' (did you mean 'a'?)"));
}

TEST(Validation, UnknownProducerNodeAndPortSuggest) {
  EXPECT_THAT(errors(R"(cmpflow: 1
name: x
nodes:
  const: {type: test.Const}
  a: {type: test.Add, inputs: {a: cnst.out}}
)"),
              HasSubstr("t.yaml:5:35: error: input 'a' of node 'a' reads from node 'cnst', which the graph does not have (did you mean 'const'?)"));
  EXPECT_THAT(errors(R"(cmpflow: 1
name: x
nodes:
  c: {type: test.Const}
  a: {type: test.Add, inputs: {a: c.ot}}
)"),
              HasSubstr("node 'c' (test.Const) has no output port 'ot' (did you mean 'out'?)"));
}

TEST(Validation, BadPortReference) {
  EXPECT_THAT(errors("cmpflow: 1\nname: x\nnodes:\n  c: {type: test.Const}\n  a: {type: test.Add, inputs: {a: c}}\n"),
              HasSubstr("input 'a' of node 'a' must be written 'node.port', found 'c'"));
}

TEST(Validation, TypeMismatchNamesBothEndsAndTypes) {
  const auto e = errors(R"(cmpflow: 1
name: x
nodes:
  c: {type: test.Const}
  u: {type: test.Upper, inputs: {text: c.out}}
)");
  EXPECT_THAT(e, HasSubstr("t.yaml:5:40: error: type mismatch: output 'out' of node 'c' (test.Const, value of Int) cannot feed input 'text' of node 'u' (test.Upper, value of String)"));
}

TEST(Validation, StreamIntoValueIsAKindMismatch) {
  const auto e = errors(R"(cmpflow: 1
name: x
nodes:
  s: {type: test.Source}
  a: {type: test.Add, inputs: {a: s.out}}
)");
  EXPECT_THAT(e, HasSubstr("kind mismatch: output 'out' of node 's' (test.Source, stream of Int) cannot feed input 'a' of node 'a' (test.Add, value of Int); a stream reaches a value input only through an aggregating node"));
}

TEST(Validation, ValueIntoStreamIsASideInput) {
  EXPECT_EQ(errors(R"(cmpflow: 1
name: x
nodes:
  s: {type: test.Source}
  c: {type: test.Const}
  m: {type: test.Map, inputs: {x: s.out, offset: c.out}}
)"),
            "");
}

TEST(Validation, MissingRequiredInput) {
  EXPECT_THAT(errors("cmpflow: 1\nname: x\nnodes:\n  a: {type: test.Add}\n"),
              HasSubstr("t.yaml:4:3: error: node 'a' (test.Add) needs input 'a' (value of Int: left)"));
}

TEST(Validation, InputWiredTwice) {
  const auto e = errors(R"(cmpflow: 1
name: x
nodes:
  c: {type: test.Const}
  a:
    type: test.Add
    inputs:
      a: c.out
      a: c.out
)");
  EXPECT_THAT(e, HasSubstr("t.yaml:9:7: error: 'a' appears twice in the inputs of node 'a'"));
}

TEST(Validation, DuplicateNodeId) {
  EXPECT_THAT(errors("cmpflow: 1\nname: x\nnodes:\n  c: {type: test.Const}\n  c: {type: test.Const}\n"),
              HasSubstr("t.yaml:5:3: error: 'c' appears twice in 'nodes'"));
}

TEST(Validation, CycleIsNamed) {
  const auto e = errors(R"(cmpflow: 1
name: x
nodes:
  a: {type: test.Add, inputs: {a: b.sum}}
  b: {type: test.Add, inputs: {a: c.sum}}
  c: {type: test.Add, inputs: {a: a.sum}}
)");
  EXPECT_THAT(e, HasSubstr("cycle: a -> c -> b -> a (each node feeds the next)"));
}

TEST(Validation, UnresolvedArgumentSuggests) {
  const auto e = errors(R"(cmpflow: 1
name: x
args: {size: 4}
nodes:
  c: {type: test.Const, params: {value: "${siz}"}}
)");
  EXPECT_THAT(e, HasSubstr("t.yaml:5:41: error: '${siz}' does not resolve: the graph has no argument 'siz' (did you mean 'size'?)"));
}

TEST(Validation, ArgumentsSubstitute) {
  const auto g = graph(R"(cmpflow: 1
name: x
args: {size: 4, word: ab}
nodes:
  c: {type: test.Const, params: {value: "${size}", list: ["${size}", 2]}}
  t: {type: test.Text, params: {text: "x-${word}-${size}"}}
)");
  EXPECT_EQ(g.nodes[g.index_of("c")].params.get_int("value"), 4);
  EXPECT_EQ(g.nodes[g.index_of("c")].params.get_floats("list"), (std::vector<double>{4, 2}));
  EXPECT_EQ(g.nodes[g.index_of("t")].params.get_string("text"), "x-ab-4");
}

TEST(Validation, SeveralProblemsAreAllReported) {
  const auto e = errors(R"(cmpflow: 1
name: x
nodes:
  c: {type: test.Const, params: {value: q}}
  d: {type: test.Nope}
)");
  EXPECT_THAT(e, HasSubstr("t.yaml:4:"));
  EXPECT_THAT(e, HasSubstr("t.yaml:5:"));
}

TEST(Validation, GraphOutputsAreChecked) {
  EXPECT_THAT(errors("cmpflow: 1\nname: x\nnodes:\n  c: {type: test.Const}\noutputs: {v: c.oot}\n"),
              HasSubstr("t.yaml:5:14: error: node 'c' (test.Const) has no output port 'oot' (did you mean 'out'?)"));
}

}  // namespace
}  // namespace cmpflow::test
