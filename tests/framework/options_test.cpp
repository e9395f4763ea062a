// Params bound to an options struct (contract.hpp) and the node testing helper (testing.hpp).
#include <cmpflow/describe.hpp>
#include <cmpflow/session.hpp>
#include <cmpflow/plugin.hpp>
#include <cmpflow/testing.hpp>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

enum class Mode { kFast, kCareful };

struct Grasp {
  double depth = 0.02;
};

struct Options {
  std::int64_t count = 3;
  int small = 7;
  double gain = 0.5;
  bool loud = false;
  std::string label = "x";
  std::string style = "plain";
  Mode mode = Mode::kCareful;
  std::array<double, 3> start{0.1, 0.2, 0.3};
  std::vector<double> extra{};
  Grasp grasp;
  std::string path;
};

// A stream source whose every setting comes from one struct; it emits `count` packets.
class Bound : public Node {
 public:
  static Contract contract() {
    return Contract("opt.Bound", "a node whose params are bound to Options")
        .optional_input("offset", "Int", Port::kValue, "added to every packet")
        .output("y", "Int", Port::kStream, "tick * small + offset")
        .output("sum", "Float", Port::kValue, "gain + start + extra + depth")
        .param("count", &Options::count, 0, 100, "ticks")
        .param("small", &Options::small, -5, 1e12, "an int field (the range is clamped to int)")
        .param("gain", &Options::gain, 0.0, 10.0, "a float")
        .param("loud", &Options::loud, "a bool")
        .param("label", &Options::label, "a string")
        .param("style", &Options::style, {"plain", "fancy"}, "a string choice")
        .param("mode", &Options::mode, {{"fast", Mode::kFast}, {"careful", Mode::kCareful}},
               "an enum choice")
        .param("start", &Options::start, -1.0, 1.0, "exactly three numbers")
        .param("extra", &Options::extra, "any number of numbers")
        .param("depth", field(&Options::grasp, &Grasp::depth), 0.0, 0.1, "a nested field")
        .param("path", &Options::path, "a required string")
        .required();
  }
  void open(Context& ctx) override {
    opt_ = ctx.options<Options>();
    offset_ = ctx.has_input("offset") ? ctx.in<std::int64_t>("offset") : 0;
    ctx.set_ticks(opt_.count);
  }
  void process(Context& ctx) override {
    if (opt_.mode == Mode::kFast && ctx.tick() == 1) throw Error("too fast");
    ctx.out<std::int64_t>("y", ctx.tick() * opt_.small + offset_);
  }
  void close(Context& ctx) override {
    double s = opt_.gain + opt_.grasp.depth;
    for (double x : opt_.start) s += x;
    for (double x : opt_.extra) s += x;
    ctx.log(opt_.label + " " + opt_.style + (opt_.loud ? " loud" : ""));
    ctx.out<double>("sum", s);
  }

 private:
  Options opt_;
  std::int64_t offset_ = 0;
};

// Reads a struct its contract does not bind.
class Mismatched : public Node {
 public:
  static Contract contract() {
    return Contract("opt.Mismatched", "reads the wrong struct")
        .output("y", "Int", Port::kValue, "never set")
        .param("count", &Options::count, 0, 10, "ticks");
  }
  void process(Context& ctx) override { (void)ctx.options<Grasp>(); }
};

Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();
    reg->register_in_process("opt", [](Registrar& g) {
      g.add_node<Bound>();
      g.add_node<Mismatched>();
    });
    return reg;
  }();
  return *r;
}

const Param& param(const std::string& name) {
  return *registry().find_node("opt.Bound")->contract.find_param(name);
}

TEST(Options, TheStructsDefaultsAreTheContractsDefaults) {
  EXPECT_EQ(std::get<std::int64_t>(*param("count").default_value), 3);
  EXPECT_EQ(std::get<double>(*param("gain").default_value), 0.5);
  EXPECT_EQ(std::get<std::string>(*param("style").default_value), "plain");
  EXPECT_EQ(std::get<std::string>(*param("mode").default_value), "careful");
  EXPECT_EQ(std::get<std::vector<double>>(*param("start").default_value),
            (std::vector<double>{0.1, 0.2, 0.3}));
  EXPECT_EQ(std::get<double>(*param("depth").default_value), 0.02);
  EXPECT_FALSE(param("path").default_value.has_value());
  EXPECT_EQ(param("start").length, std::size_t{3});
  EXPECT_FALSE(param("extra").length.has_value());
  EXPECT_EQ(param("mode").kind, Param::kChoice);
  EXPECT_EQ(param("mode").choices, (std::vector<std::string>{"fast", "careful"}));
  EXPECT_EQ(*param("small").max, static_cast<double>(std::numeric_limits<int>::max()));
}

TEST(Options, InspectAndSchemaShowTheListLength) {
  EXPECT_THAT(describe_node_type(*registry().find_node("opt.Bound")), testing::HasSubstr("start  (float list of 3, default [0.10000000000000001"));
  EXPECT_THAT(describe_node_type(*registry().find_node("opt.Bound")), testing::HasSubstr("path  (string, required)"));
}

TEST(Options, TheNodeReadsItsStructFromTheParams) {
  auto out = cmpflow::testkit::NodeRun(registry(), "opt.Bound")
                 .param("count", 4)
                 .param("small", 10)
                 .param("gain", 1)  // an int where a float is wanted
                 .param("loud", true)
                 .param("label", "hi")
                 .param("style", "fancy")
                 .param("start", std::vector<double>{0.5, 0.25, 0.125})
                 .param("extra", std::vector<double>{1, 2})
                 .param("depth", 0.05)
                 .param("path", "p")
                 .input<std::int64_t>("offset", 100)
                 .run();
  ASSERT_EQ(out.ticks(), 4);
  EXPECT_EQ(out.packet<std::int64_t>("y", 3), 130);
  EXPECT_DOUBLE_EQ(out.value<double>("sum"), 1 + 0.05 + 0.875 + 3);
  EXPECT_EQ(out.logs(), std::vector<std::string>{"hi fancy loud"});
}

TEST(Options, TheHelperChecksParamsAgainstTheContract) {
  cmpflow::testkit::NodeRun run(registry(), "opt.Bound");
  auto message = [&](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(message([&] { run.param("cuont", 1); }), testing::HasSubstr("did you mean 'count'"));
  EXPECT_THAT(message([&] { run.param("count", 101); }), testing::HasSubstr("out of range"));
  EXPECT_THAT(message([&] { run.param("start", std::vector<double>{1, 2}); }),
              testing::HasSubstr("needs exactly 3 numbers, found 2"));
  EXPECT_THAT(message([&] { run.param("style", "fanzy"); }),
              testing::HasSubstr("did you mean 'fancy'"));
  EXPECT_THAT(message([&] { run.param("loud", 1); }), testing::HasSubstr("was given 1"));
  EXPECT_THAT(run.error(), testing::HasSubstr("required param 'path' was not given"));
}

TEST(Options, RunPrefixesTheNodeAndTickAsAGraphRunDoes) {
  cmpflow::testkit::NodeRun run(registry(), "opt.Bound", "src");
  run.param("mode", "fast").param("path", "p");
  EXPECT_EQ(run.error(), "too fast");
  try {
    run.run();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "node 'src' (opt.Bound) failed: on tick 1: too fast");
  }
}

TEST(Options, ReadingAnotherStructIsAnError) {
  EXPECT_THAT(cmpflow::testkit::NodeRun(registry(), "opt.Mismatched").error(),
              testing::HasSubstr("binds them to"));
}

TEST(Options, TheHelperUsesTheGraphsSeeds) {
  // A node's seed in the helper is the one a graph with the same seed and id gives it.
  struct Seeds : Node {
    static Contract contract() {
      return Contract("seed.Seeds", "its seed").output("s", "Int", Port::kValue, "seed");
    }
    void process(Context& ctx) override {
      ctx.out<std::int64_t>("s", static_cast<std::int64_t>(ctx.seed()));
    }
  };
  static Registry reg;
  static bool once = [] {
    reg.register_in_process("seed", [](Registrar& g) { g.add_node<Seeds>(); });
    return true;
  }();
  (void)once;
  auto out = cmpflow::testkit::NodeRun(reg, "seed.Seeds", "abc").graph_seed(7).run();
  EXPECT_EQ(static_cast<std::uint64_t>(out.value<std::int64_t>("s")), node_seed(7, "abc"));
}

TEST(Options, AGraphWithAListOfTheWrongLengthFailsTheCheck) {
  Session s({}, false);
  s.registry().register_in_process("opt", [](Registrar& g) { g.add_node<Bound>(); });
  try {
    s.check_text(
        "cmpflow: 1\nname: t\nnodes:\n  b:\n    type: opt.Bound\n    params: {path: p, start: [0.5, "
        "0.25]}\n",
        {}, "t.yaml");
    FAIL() << "expected a GraphError";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("t.yaml:6:"));
    EXPECT_THAT(e.what(), testing::HasSubstr("needs exactly 3 numbers, found 2"));
  }
  const auto g = s.check_text(
      "cmpflow: 1\nname: t\nnodes:\n  b:\n    type: opt.Bound\n    params: {path: p, mode: fast, "
      "count: 1}\n",
      {}, "t.yaml");
  const auto r = s.run(g);
  EXPECT_TRUE(r.ok) << r.error;
}

TEST(Options, TheReadmesNodeTestOfTheHelloPlugin) {
  Registry registry;
  load_plugin_file(registry,
                   std::filesystem::path(CMPFLOW_TEST_PLUGIN_ROOT) / "hello" / "libcmpflow_hello.so");
  auto out = cmpflow::testkit::NodeRun(registry, "hello.Greet")
                 .param("times", 2)
                 .param("style", "loud")
                 .input<std::string>("name", "robot")
                 .run();
  EXPECT_EQ(out.value<std::string>("greeting"), "HELLO ROBOT! HELLO ROBOT! ");
}

}  // namespace
}  // namespace cmpflow::test
