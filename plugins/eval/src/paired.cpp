// eval.PairedOutcomes: two models compared on the same episodes. Each episode is a pair (did a
// succeed, did b succeed), so the difference of the success rates has a paired standard error and
// McNemar's exact test, both far tighter than two independent binomial errors when the models
// succeed and fail on the same scenes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "cmpflow/types/outcome.hpp"
#include "eval.hpp"

namespace cmpflow::eval {
namespace {

using common::Cell;
using common::Table;

// McNemar's exact two-sided p-value for `a_only` and `b_only` discordant pairs: the binomial
// (sign) test of min(a_only, b_only) among m = a_only + b_only with p = 1/2,
//   p = min(1, 2 P(X <= k)),  X ~ Bin(m, 1/2),  k = min(a_only, b_only)
// (McNemar 1947, Psychometrika 12(2); Fagerland, Lydersen, Laake 2013, BMC Med. Res. Methodol.
// 13:91, "exact conditional" test). Up to 60 pairs the tail is summed in integers (C(m, i) and
// their sum stay below 2^60; one rounding to double); beyond, in log space from its largest term
// t_k = C(m, k) / 2^m down, t_{i-1} / t_i = i / (m - i + 1) <= 1, where C(m, k) and 2^m would
// overflow: at m = 10^5 the relative error is ~1e-10 (lgamma(m + 1) ~ 1e6 to double precision).
// 1 when there are no discordant pairs.
double mcnemar_exact_p(std::int64_t a_only, std::int64_t b_only) {
  const std::int64_t m = a_only + b_only;
  const std::int64_t k = std::min(a_only, b_only);
  if (m == 0) return 1.0;
  if (m <= 60) {
    std::uint64_t c = 1, tail = 1;  // C(m, i) and the sum of C(m, 0..i)
    for (std::int64_t i = 0; i < k; ++i) {
      c = c * static_cast<std::uint64_t>(m - i) / static_cast<std::uint64_t>(i + 1);
      tail += c;
    }
    return std::min(1.0, std::ldexp(static_cast<double>(tail), static_cast<int>(1 - m)));
  }
  const double md = static_cast<double>(m);
  const double log_tk = std::lgamma(md + 1) - std::lgamma(static_cast<double>(k) + 1) -
                        std::lgamma(static_cast<double>(m - k) + 1) - md * std::log(2.0);
  double sum = 1.0, term = 1.0;  // the tail divided by t_k
  for (std::int64_t i = k; i > 0; --i) {
    term *= static_cast<double>(i) / static_cast<double>(m - i + 1);
    sum += term;
    if (term < 1e-18 * sum) break;
  }
  return std::min(1.0, 2.0 * std::exp(log_tk + std::log(sum)));
}

struct PairedOutcomesOptions {
  std::string label_a;
  std::string label_b;
  std::string title = "Paired comparison on the same episodes";
};

// Two models on the same episodes: success of each, their difference with its paired standard
// error, the discordant pairs and McNemar's exact p-value.
class PairedOutcomes : public Node {
 public:
  static Contract contract() {
    return Contract("eval.PairedOutcomes",
                    "Compares two models on the same episodes: paired difference of success and "
                    "McNemar's exact test")
        .input("a", "Outcome", Port::kStream, "episodes executed by the first model")
        .input("b", "Outcome", Port::kStream,
               "the same episodes (same tick: same scene and target) executed by the second")
        .output("table", "Table", Port::kValue,
                "one row: model a, model b, episodes, success % a, success % b, b − a (points) ± "
                "paired SE, a only, b only, McNemar p")
        .param("label_a", &PairedOutcomesOptions::label_a,
               "name of model a; empty: its outcomes' own label")
        .param("label_b", &PairedOutcomesOptions::label_b,
               "name of model b; empty: its outcomes' own label")
        .param("title", &PairedOutcomesOptions::title, "the table's title")
        .version(1);
  }
  void open(Context& ctx) override { opt_ = ctx.options<PairedOutcomesOptions>(); }
  void process(Context& ctx) override {
    const auto& a = ctx.in<common::Outcome>("a");
    const auto& b = ctx.in<common::Outcome>("b");
    if (a.episode != b.episode || a.target_class != b.target_class) {
      throw Error("input 'a' has episode " + std::to_string(a.episode) + " (target class " +
                  std::to_string(a.target_class) + ", '" + a.label +
                  "') but input 'b' has episode " + std::to_string(b.episode) + " (target class " +
                  std::to_string(b.target_class) + ", '" + b.label +
                  "'): a paired comparison needs the same episodes in the same order; feed both "
                  "execute nodes from the same scene and task streams");
    }
    if (n_ == 0) {
      label_a_ = a.label;
      label_b_ = b.label;
    }
    const bool sa = a.verdict == common::Verdict::kSuccess;
    const bool sb = b.verdict == common::Verdict::kSuccess;
    ++n_;
    success_a_ += sa;
    success_b_ += sb;
    a_only_ += sa && !sb;
    b_only_ += sb && !sa;
  }
  void close(Context& ctx) override {
    if (n_ == 0) throw Error("no episodes on 'a' and 'b': nothing to compare");
    auto name = [](const std::string& param, const std::string& own) {
      if (!param.empty()) return param;
      return own.empty() ? std::string("model") : own;
    };
    const std::string label_a = name(opt_.label_a, label_a_);
    const std::string label_b = name(opt_.label_b, label_b_);
    const double n = static_cast<double>(n_);
    // The success rate in %, with its binomial standard error sqrt(p (1 - p) / n).
    auto pct = [&](std::int64_t k) {
      const double p = static_cast<double>(k) / n;
      return Cell::num(100.0 * p, 100.0 * std::sqrt(p * (1 - p) / n));
    };
    // d_i = s_b,i - s_a,i in {-1, 0, 1}: mean (b_only - a_only) / n, sum of squares the
    // discordant count; its standard error sqrt(var(d) / n) with the sample variance (n - 1).
    const double discordant = static_cast<double>(a_only_ + b_only_);
    const double mean_d = static_cast<double>(b_only_ - a_only_) / n;
    Cell diff = Cell::num(100.0 * mean_d);
    if (n_ > 1) {
      const double var_d = std::max(0.0, (discordant - n * mean_d * mean_d) / (n - 1));
      diff.stderr_ = 100.0 * std::sqrt(var_d / n);
    }
    Table t(opt_.title, {"model a", "model b", "episodes", "success % a", "success % b",
                         "b − a (points)", "a only", "b only", "McNemar p"});
    t.add_row({Cell::text(label_a), Cell::text(label_b), Cell::num(n), pct(success_a_),
               pct(success_b_), diff, Cell::num(static_cast<double>(a_only_)),
               Cell::num(static_cast<double>(b_only_)),
               Cell::num(mcnemar_exact_p(a_only_, b_only_))});
    t.set_note(
        "Success: ± binomial SE sqrt(p(1-p)/n). b − a: ± paired SE sqrt(var(d)/n) of the "
        "per-episode differences d = s_b − s_a. a only / b only: episodes only that model "
        "succeeded on. McNemar p: exact two-sided binomial test of the discordant episodes "
        "(full precision in the CSV).");
    write_table_files(t, ctx.artifacts_dir(), "paired");
    ctx.out<Table>("table", std::move(t));
  }

 private:
  PairedOutcomesOptions opt_;
  std::string label_a_, label_b_;  // the first outcomes' own labels
  std::int64_t n_ = 0, success_a_ = 0, success_b_ = 0, a_only_ = 0, b_only_ = 0;
};

}  // namespace

void register_paired(Registrar& r) { r.add_node<PairedOutcomes>(); }

}  // namespace cmpflow::eval
