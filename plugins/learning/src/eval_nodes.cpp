// The evaluation nodes, which output report Tables: CLL (Table 1's metric) and the localization
// error. The numbers come from nodes.cpp (run_cll, run_localization).
#include <cmpflow/atomic_file.hpp>
#include <cmpflow/error.hpp>
#include <cmpflow/report/table.hpp>
#include <filesystem>
#include <sstream>

#include "node_support.hpp"

namespace cmpflow::learning {
namespace {

using common::Cell;

std::string model_label(const CllSummary& s) {
  if (s.kind == "nn") return std::string("NN") + (s.spatial_softmax ? "" : " - SAS");
  const std::string minus_sas = s.spatial_softmax ? "" : " - SAS";
  return s.learned_prior ? "CMP" + minus_sas + " (learned prior)"
                         : "CMP" + minus_sas + " (z ~ N(0, I))";
}

class EvaluateCLL : public Node {
 public:
  static Contract contract() {
    return Contract("learning.EvaluateCLL",
                    "CLL log p(w | c, t) of a split's demonstrations in w-space: importance "
                    "sampling for CMP, the fitted Gaussian for NN; mean and standard error")
        .input("model", "Model", Port::kValue, "a cmp or nn model")
        .input("dataset", "Dataset", Port::kValue, "the demonstrations to score")
        .output("table", "Table", Port::kValue,
                "one row: model, dataset, split, n, W, samples, CLL per dim, CLL per "
                "demonstration")
        .param("split", &CllOptions::split, "the split scored")
        .param("samples", &CllOptions::samples, 1, 100000,
               "S, importance samples per demonstration (cmp)")
        .param("label", &CllOptions::label,
               "row label (empty: from the model, e.g. 'CMP (learned prior)')")
        .own_thread()
        .depends_on_threads()
        .version(1);
  }

  void process(Context& ctx) override {
    const auto opt = ctx.options<CllOptions>();
    const CllSummary s = run_cll(ctx, opt);
    std::string label = opt.label;
    if (label.empty()) label = model_label(s);
    common::Table t(
        "CLL log p(w | c, t), w-space (" + s.space + " weights)",
        {"model", "dataset", "split", "n", "W", "samples", "CLL per dim", "CLL per demonstration"});
    t.add_row({Cell::text(label), Cell::text(s.dataset), Cell::text(s.split),
               Cell::num(static_cast<double>(s.per_demo.size())), Cell::num(s.dims),
               Cell::num(s.samples), Cell::num(s.mean_per_dim, s.stderr_per_dim),
               Cell::num(s.mean, s.stderr_)});
    t.set_note("nats; mean ± standard error over the split; w in the dataset's units (" + s.space +
               " weights), the normalisation's log-Jacobian included");
    const auto dir = ctx.artifacts_dir();
    std::filesystem::create_directories(dir);
    t.write_markdown(dir / "cll.md");
    t.write_csv(dir / "cll.csv");
    std::ostringstream per;
    per.precision(9);
    per << "index,task,cll\n";
    for (std::size_t i = 0; i < s.per_demo.size(); ++i)
      per << i << "," << s.tasks[i] << "," << s.per_demo[i] << "\n";
    write_file_atomic(dir / "cll_per_demo.csv", per.str());
    ctx.out<common::Table>("table", std::move(t));
  }
};

class EvaluateLocalization : public Node {
 public:
  static Contract contract() {
    return Contract("learning.EvaluateLocalization",
                    "Goal error of a localization network on a split: pixels, and cm in the base "
                    "frame against the ground-truth grasp points")
        .input("model", "Model", Port::kValue, "an ln model")
        .input("dataset", "Dataset", Port::kValue, "the demonstrations")
        .output("table", "Table", Port::kValue,
                "rows: LN (every example), then one per target class if by_class; columns: "
                "model, dataset, split, n, error cm, median cm, p90 cm, over 2 cm %, error px")
        .param("split", &LocalizationOptions::split, "the split evaluated")
        .param("by_class", &LocalizationOptions::by_class,
               "add a row per target class (object name)")
        .own_thread()
        .depends_on_threads()
        .version(2);
  }

  void process(Context& ctx) override {
    const LocalizationSummary s = run_localization(ctx, ctx.options<LocalizationOptions>());
    common::Table t("Localization error of the goal",
                    {"model", "dataset", "split", "n", "error cm", "median cm", "p90 cm",
                     "over 2 cm %", "error px"});
    auto row = [&](const std::string& label, const LocalizationStats& r) {
      t.add_row({Cell::text(label), Cell::text(s.dataset), Cell::text(s.split),
                 Cell::num(static_cast<double>(r.n)), Cell::num(r.mean_cm, r.stderr_cm),
                 Cell::num(r.median_cm), Cell::num(r.p90_cm), Cell::num(100.0 * r.over_2cm),
                 Cell::num(r.mean_px)});
    };
    row("LN", s.all);
    for (const auto& [name, r] : s.classes) row("LN: " + name, r);
    t.set_note(
        "distance from the lifted soft-argmax pixel to the ground-truth grasp point; "
        "2 cm is the grasp's tolerance (baxter verdicts)");
    ctx.out<common::Table>("table", std::move(t));
  }
};

// The training curves a Train* node drew beside its checkpoint (curves.png: training loss and
// validation score per epoch), as a figure for eval.Report.
class TrainingCurves : public Node {
 public:
  static Contract contract() {
    return Contract("learning.TrainingCurves",
                    "The training curves of a model (loss and validation score per epoch), as a "
                    "PNG for a report")
        .input("model", "Model", Port::kValue, "a model of learning.TrainCMP, TrainNN or TrainLN")
        .output("png", "String", Port::kValue, "path of its curves.png")
        .version(1);
  }
  void process(Context& ctx) override {
    const auto& m = ctx.in<common::Model>("model");
    const std::filesystem::path png = m.path.parent_path() / "curves.png";
    if (!std::filesystem::exists(png)) {
      throw Error("the model " + m.path.string() +
                  " has no curves.png beside it (written by learning.TrainCMP, TrainNN, TrainLN; "
                  "a model cached by an older build has none: rerun its training node with "
                  "--rerun <id>)");
    }
    ctx.out<std::string>("png", png.string());
  }
};

}  // namespace

void register_evaluation_nodes(Registrar& r) {
  r.add_node<EvaluateCLL>();
  r.add_node<EvaluateLocalization>();
  r.add_node<TrainingCurves>();
}

}  // namespace cmpflow::learning
