// eval.PairedOutcomes on made-up episode pairs (testkit::NodeRun): counts with known success rates,
// paired standard error and McNemar p-values (exact values; the large ones computed with Python's
// integer math.comb, see each test), and the error for streams that are not the same episodes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/session.hpp>
#include <cmpflow/testing.hpp>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cmpflow/report/table.hpp"
#include "cmpflow/types/outcome.hpp"

namespace cmpflow::eval {
namespace {

using common::Outcome;
using common::Table;
using common::Verdict;
using ::testing::HasSubstr;

Session& session() {
  static Session s;
  return s;
}

// How many episodes of each kind: both succeeded, a only, b only, neither.
struct Pairs {
  std::int64_t both = 0, a_only = 0, b_only = 0, neither = 0;
};

Outcome outcome(std::int64_t episode, const std::string& label, bool success) {
  Outcome o;
  o.episode = episode;
  o.label = label;
  o.target_class = static_cast<int>(episode % 7);
  // A failure is unfeasible or wrong: either counts as not succeeded.
  o.verdict = success ? Verdict::kSuccess : episode % 2 ? Verdict::kWrong : Verdict::kUnfeasible;
  return o;
}

// The episodes of `p`, interleaved (a only, b only, both, neither, ...) so that no kind comes in
// one block, as streams for 'a' (label "CMP − LN") and 'b' (label "CMP").
testkit::NodeRun paired(const Pairs& p) {
  std::vector<Outcome> a, b;
  std::int64_t left[4] = {p.a_only, p.b_only, p.both, p.neither};
  for (std::int64_t e = 0; left[0] + left[1] + left[2] + left[3] > 0;) {
    for (int kind = 0; kind < 4; ++kind) {
      if (left[kind] == 0) continue;
      --left[kind];
      a.push_back(outcome(e, "CMP − LN", kind == 0 || kind == 2));
      b.push_back(outcome(e, "CMP", kind == 1 || kind == 2));
      ++e;
    }
  }
  testkit::NodeRun run(session().registry(), "eval.PairedOutcomes", "paired");
  run.packets_of<Outcome>("a", std::move(a)).packets_of<Outcome>("b", std::move(b));
  return run;
}

double cell(const Table& t, const std::string& column) {
  return t.rows().at(0)[t.column(column)].number();
}
double se(const Table& t, const std::string& column) {
  return t.rows().at(0)[t.column(column)].stderr_.value();
}

// 20 episodes: a succeeds on 10 (2 alone), b on 16 (8 alone). d has eight +1, two −1, ten 0:
// mean 0.3, sample variance (10 − 20 · 0.09) / 19 = 8.2 / 19. McNemar: 2 of 10 discordant,
// 2 (1 + 10 + 45) / 1024 = 0.109375.
TEST(PairedOutcomes, KnownCountsGiveTheExactDifferenceErrorAndP) {
  const auto out = paired({.both = 8, .a_only = 2, .b_only = 8, .neither = 2}).run();
  const auto& t = out.value<Table>("table");
  ASSERT_EQ(t.rows().size(), 1u);
  EXPECT_EQ(t.rows()[0][t.column("model a")].str(), "CMP − LN");
  EXPECT_EQ(t.rows()[0][t.column("model b")].str(), "CMP");
  EXPECT_DOUBLE_EQ(cell(t, "episodes"), 20);
  EXPECT_DOUBLE_EQ(cell(t, "success % a"), 50);
  EXPECT_DOUBLE_EQ(cell(t, "success % b"), 80);
  EXPECT_NEAR(se(t, "success % a"), 100 * std::sqrt(0.5 * 0.5 / 20), 1e-12);
  EXPECT_NEAR(se(t, "success % b"), 100 * std::sqrt(0.8 * 0.2 / 20), 1e-12);
  EXPECT_NEAR(cell(t, "b − a (points)"), 30, 1e-12);
  EXPECT_NEAR(se(t, "b − a (points)"), 100 * std::sqrt(8.2 / 19 / 20), 1e-12);
  EXPECT_DOUBLE_EQ(cell(t, "a only"), 2);
  EXPECT_DOUBLE_EQ(cell(t, "b only"), 8);
  EXPECT_DOUBLE_EQ(cell(t, "McNemar p"), 0.109375);
}

// The test is two-sided and the difference signed: swapping the models flips the difference and
// keeps p.
TEST(PairedOutcomes, SwappedModelsFlipTheSignAndKeepP) {
  const auto out = paired({.both = 8, .a_only = 8, .b_only = 2, .neither = 2}).run();
  const auto& t = out.value<Table>("table");
  EXPECT_NEAR(cell(t, "b − a (points)"), -30, 1e-12);
  EXPECT_NEAR(se(t, "b − a (points)"), 100 * std::sqrt(8.2 / 19 / 20), 1e-12);
  EXPECT_DOUBLE_EQ(cell(t, "McNemar p"), 0.109375);
}

// Models that succeed and fail on the same episodes: no discordant pair, p = 1, difference 0 ± 0.
TEST(PairedOutcomes, NoDiscordantPairsGiveP1) {
  const auto out = paired({.both = 7, .neither = 5}).run();
  const auto& t = out.value<Table>("table");
  EXPECT_DOUBLE_EQ(cell(t, "McNemar p"), 1.0);
  EXPECT_DOUBLE_EQ(cell(t, "b − a (points)"), 0);
  EXPECT_DOUBLE_EQ(se(t, "b − a (points)"), 0);
  EXPECT_DOUBLE_EQ(cell(t, "a only") + cell(t, "b only"), 0);
}

// A tie among the discordant pairs: 2 P(X <= 5) > 1 for Bin(10, 1/2), clamped to 1.
TEST(PairedOutcomes, TiedDiscordantPairsGiveP1) {
  const auto out = paired({.both = 1, .a_only = 5, .b_only = 5}).run();
  EXPECT_DOUBLE_EQ(cell(out.value<Table>("table"), "McNemar p"), 1.0);
}

// The exact tail in integers (up to 60 discordant pairs) and in log space (beyond) on either side
// of the switch, and large counts where C(m, k) and 2^m overflow a double. The reference values are
// float(min(1, Fraction(2 * sum(comb(m, i) for i in range(k + 1)), 2 ** m))) in Python.
TEST(PairedOutcomes, LargeCountsMatchTheExactBinomialTail) {
  auto p = [](std::int64_t a_only, std::int64_t b_only) {
    return cell(paired({.both = 3, .a_only = a_only, .b_only = b_only, .neither = 2})
                    .run()
                    .value<Table>("table"),
                "McNemar p");
  };
  EXPECT_DOUBLE_EQ(p(1, 4), 0.375);
  EXPECT_DOUBLE_EQ(p(25, 35), 0.2450608330229457);                           // m = 60: integers
  EXPECT_NEAR(p(25, 36), 0.20003136851310316, 1e-12 * 0.20003136851310316);  // m = 61: logs
  EXPECT_NEAR(p(400, 600), 2.7284641560660184e-10, 1e-10 * 2.7284641560660184e-10);
  // m = 100000: lgamma(100001) ~ 1e6 carries an absolute error ~1e-10, the p-value as much
  // relative.
  constexpr double kLargeP = 0.05819735311019374;
  const auto large = paired({.a_only = 49700, .b_only = 50300}).run();
  const auto& t = large.value<Table>("table");
  EXPECT_DOUBLE_EQ(cell(t, "episodes"), 100000);
  EXPECT_NEAR(cell(t, "McNemar p"), kLargeP, 1e-9 * kLargeP);
  // d: 50300 × +1, 49700 × −1: mean 0.006, variance (100000 − 100000 · 0.006²) / 99999.
  EXPECT_NEAR(cell(t, "b − a (points)"), 0.6, 1e-9);
  EXPECT_NEAR(se(t, "b − a (points)"),
              100 * std::sqrt((100000 - 100000 * 0.006 * 0.006) / 99999 / 100000), 1e-12);
}

// label_a / label_b name the rows; the title and the table files follow the node's params.
TEST(PairedOutcomes, ParamsNameTheModelsAndTheFilesAreWritten) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("cmpflow-paired-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  const auto out = paired({.both = 3, .a_only = 1, .b_only = 2, .neither = 4})
                       .param("label_a", "A")
                       .param("label_b", "B")
                       .param("title", "T")
                       .artifacts_dir(dir)
                       .run();
  const auto& t = out.value<Table>("table");
  EXPECT_EQ(t.title(), "T");
  EXPECT_EQ(t.rows()[0][0].str(), "A");
  EXPECT_EQ(t.rows()[0][1].str(), "B");
  std::ifstream csv(dir / "paired.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), {});
  EXPECT_THAT(text, HasSubstr("model a,model b,episodes,success % a,success % a stderr,"));
  EXPECT_THAT(text, HasSubstr("\nA,B,10,"));
  EXPECT_TRUE(std::filesystem::exists(dir / "paired.md"));
  std::filesystem::remove_all(dir);
}

// Streams that are not the same episodes: the error names both episodes and targets and the fix;
// the harness (as the executor) prefixes the node and the tick.
TEST(PairedOutcomes, RefusesStreamsOfOtherEpisodes) {
  auto mismatched = [](std::int64_t episode_b, int target_b) {
    std::vector<Outcome> a = {outcome(0, "NN", true), outcome(1, "NN", false)};
    std::vector<Outcome> b = {outcome(0, "CMP", true), outcome(episode_b, "CMP", true)};
    b[1].target_class = target_b;
    testkit::NodeRun run(session().registry(), "eval.PairedOutcomes", "paired");
    run.packets_of<Outcome>("a", a).packets_of<Outcome>("b", b);
    return run;
  };
  EXPECT_EQ(mismatched(2, 1).error(),
            "input 'a' has episode 1 (target class 1, 'NN') but input 'b' has episode 2 (target "
            "class 1, 'CMP'): a paired comparison needs the same episodes in the same order; feed "
            "both execute nodes from the same scene and task streams");
  EXPECT_THAT(mismatched(1, 4).error(),
              HasSubstr("input 'a' has episode 1 (target class 1, 'NN') but input 'b' has episode "
                        "1 (target class 4, 'CMP')"));
  try {
    mismatched(2, 1).run();
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("node 'paired' (eval.PairedOutcomes) failed: on tick 1: "
                                    "input 'a' has episode 1"));
  }
}

TEST(PairedOutcomes, RefusesNoEpisodes) {
  testkit::NodeRun run(session().registry(), "eval.PairedOutcomes", "paired");
  run.packets_of<Outcome>("a", {}).packets_of<Outcome>("b", {});
  EXPECT_EQ(run.error(), "no episodes on 'a' and 'b': nothing to compare");
}

}  // namespace
}  // namespace cmpflow::eval
