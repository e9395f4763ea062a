// Table nodes: outcomes counted into Table 2's columns, tables merged, the paper's numbers set
// beside ours.
#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/types/outcome.hpp"
#include "eval.hpp"

namespace cmpflow::eval {

using common::Cell;
using common::Table;

const std::map<std::pair<std::string, std::string>, double>& paper_table(const std::string& name) {
  static const std::map<std::pair<std::string, std::string>, double> kTable1 = [] {
    std::map<std::pair<std::string, std::string>, double> m;
    const std::vector<std::string> cols = {"D=1000 sim", "D=1000 YCB", "D=2000 sim",
                                           "D=2000 YCB", "D=5000 sim", "D=5000 YCB"};
    const std::vector<std::pair<std::string, std::vector<double>>> rows = {
        {"NN", {1.582, 4.487, 2.074, 4.468, 2.242, 5.634}},
        {"CMP, z ~ N(0, I)", {1.674, 4.460, 2.093, 4.634, 3.866, 5.527}},
        {"CMP, learned prior", {1.704, 4.490, 2.149, 4.581, 5.434, 5.634}}};
    for (const auto& [row, values] : rows)
      for (std::size_t i = 0; i < cols.size(); ++i) m[{row, cols[i]}] = values[i];
    return m;
  }();
  static const std::map<std::pair<std::string, std::string>, double> kTable2 = {
      {{"NN", "success %"}, 39.7},
      {{"NN", "unfeasible %"}, 14.0},
      {{"NN", "wrong %"}, 46.3},
      {{"CMP − SAS − LN", "success %"}, 24.3},
      {{"CMP − SAS − LN", "unfeasible %"}, 12.3},
      {{"CMP − SAS − LN", "wrong %"}, 63.4},
      {{"CMP − LN", "success %"}, 56.7},
      {{"CMP − LN", "unfeasible %"}, 2.3},
      {{"CMP − LN", "wrong %"}, 41.0},
      {{"CMP", "success %"}, 75.7},
      {{"CMP", "unfeasible %"}, 13.0},
      {{"CMP", "wrong %"}, 11.3}};
  if (name == "table1") return kTable1;
  if (name == "table2") return kTable2;
  throw Error("no paper table '" + name + "' (table1 or table2)");
}

void write_table_files(const Table& table, const std::filesystem::path& dir,
                       const std::string& stem) {
  table.write_markdown(dir / (stem + ".md"));
  table.write_csv(dir / (stem + ".csv"));
}

namespace {

struct OutcomeTableOptions {
  std::string label;
  std::string title = "Outcomes";
};

// Counts verdicts of a stream of episodes into one row per label: Table 2's columns.
class OutcomeTable : public Node {
 public:
  static Contract contract() {
    return Contract("eval.OutcomeTable",
                    "Counts episodes' verdicts: success / unfeasible / wrong in %, per model")
        .input("outcome", "Outcome", Port::kStream, "executed episodes")
        .output("table", "Table", Port::kValue, "model, episodes, success %, unfeasible %, wrong %")
        .param("label", &OutcomeTableOptions::label, "row name; empty: each outcome's own label")
        .param("title", &OutcomeTableOptions::title, "the table's title");
  }
  void open(Context& ctx) override { opt_ = ctx.options<OutcomeTableOptions>(); }
  void process(Context& ctx) override {
    const auto& o = ctx.in<common::Outcome>("outcome");
    std::string label = opt_.label;
    if (label.empty()) label = o.label.empty() ? "model" : o.label;
    auto it =
        std::find_if(rows_.begin(), rows_.end(), [&](const auto& r) { return r.first == label; });
    if (it == rows_.end()) {
      rows_.push_back({label, {0, 0, 0}});
      it = rows_.end() - 1;
    }
    ++it->second[static_cast<int>(o.verdict)];
    lines_.push_back(std::to_string(o.episode) + "," + common::csv_field(label) + "," +
                     std::to_string(o.target_class) + "," + common::to_string(o.verdict) + "," +
                     std::to_string(o.approach_error_m) + "," + common::csv_field(o.reason));
  }
  void close(Context& ctx) override {
    Table t(opt_.title, {"model", "episodes", "success %", "unfeasible %", "wrong %"});
    for (const auto& [label, n] : rows_) {
      const double total = n[0] + n[1] + n[2];
      // The standard error of a proportion, sqrt(p (1 - p) / n), in percent.
      auto pct = [&](double k) {
        const double p = k / total;
        return Cell::num(100.0 * p, 100.0 * std::sqrt(p * (1 - p) / total));
      };
      t.add_row({Cell::text(label), Cell::num(total), pct(n[0]), pct(n[1]), pct(n[2])});
    }
    t.set_note("Standard errors are binomial: sqrt(p(1-p)/n).");
    write_table_files(t, ctx.artifacts_dir(), "outcomes");
    std::string csv = "episode,model,target,verdict,approach_error_m,reason\n";
    for (const auto& l : lines_) csv += l + "\n";
    write_file_atomic(ctx.artifacts_dir() / "episodes.csv", csv);
    ctx.out<Table>("table", std::move(t));
  }

 private:
  OutcomeTableOptions opt_;
  std::vector<std::pair<std::string, std::array<double, 3>>> rows_;
  std::vector<std::string> lines_;
};

// The title of a table a node makes from others (empty: the input's).
struct TitleOptions {
  std::string title;
};

// Stacks the rows of up to six tables with the same columns (e.g. one per ablation variant).
class MergeTables : public Node {
 public:
  static Contract contract() {
    Contract c("eval.MergeTables", "Stacks the rows of tables that share their columns");
    c.input("a", "Table", Port::kValue, "first table");
    for (const char* p : {"b", "c", "d", "e", "f"})
      c.optional_input(p, "Table", Port::kValue, "more rows");
    return c.output("table", "Table", Port::kValue, "all rows, in input order")
        .param("title", &TitleOptions::title, "title (empty: the first table's)");
  }
  void process(Context& ctx) override {
    const auto& first = ctx.in<Table>("a");
    const std::string title = ctx.options<TitleOptions>().title;
    Table t(title.empty() ? first.title() : title, first.columns());
    for (const char* p : {"a", "b", "c", "d", "e", "f"}) {
      if (!ctx.has_input(p)) continue;
      const auto& x = ctx.in<Table>(p);
      if (x.columns() != first.columns()) {
        throw Error(std::string("table on input '") + p + "' ('" + x.title() +
                    "') has other columns than the table on 'a'");
      }
      for (const auto& r : x.rows()) t.add_row(r);
    }
    write_table_files(t, ctx.artifacts_dir(), "merged");
    ctx.out<Table>("table", std::move(t));
  }
};

struct PaperComparisonOptions {
  std::string paper = "table2";
  std::string title;
};

// Puts the paper's number beside each of ours: for every numeric column C of the input, the output
// has C and "C (paper)".
class PaperComparison : public Node {
 public:
  static Contract contract() {
    return Contract("eval.PaperComparison",
                    "Sets the paper's numbers beside ours, column by column")
        .input("table", "Table", Port::kValue,
               "our table: first column the model, as the paper names it")
        .output("table", "Table", Port::kValue, "ours and the paper's, interleaved")
        .param("paper", &PaperComparisonOptions::paper, {"table1", "table2"},
               "which of the paper's tables")
        .param("title", &PaperComparisonOptions::title, "title (empty: the input's)");
  }
  void process(Context& ctx) override {
    const auto opt = ctx.options<PaperComparisonOptions>();
    const auto& ours = ctx.in<Table>("table");
    const auto& paper = paper_table(opt.paper);
    std::vector<std::string> cols = {ours.columns()[0]};
    std::vector<bool> compared(ours.columns().size(), false);
    for (std::size_t i = 1; i < ours.columns().size(); ++i) {
      const std::string& c = ours.columns()[i];
      cols.push_back(c);
      compared[i] = std::any_of(paper.begin(), paper.end(),
                                [&](const auto& kv) { return kv.first.second == c; });
      if (compared[i]) cols.push_back(c + " (paper)");
    }
    Table t(opt.title.empty() ? ours.title() : opt.title, cols);
    for (const auto& r : ours.rows()) {
      std::vector<Cell> row = {r[0]};
      for (std::size_t i = 1; i < r.size(); ++i) {
        row.push_back(r[i]);
        if (!compared[i]) continue;
        auto it = paper.find({r[0].str(), ours.columns()[i]});
        row.push_back(it == paper.end() ? Cell::empty() : Cell::num(it->second));
      }
      t.add_row(std::move(row));
    }
    t.set_note(ours.note());
    write_table_files(t, ctx.artifacts_dir(), "comparison");
    ctx.out<Table>("table", std::move(t));
  }
};

struct PivotOptions {
  std::string rows = "model";
  std::string columns = "dataset";
  std::string value = "CLL per dim";
  std::string rename;
  std::string title;
};

// The ';'-separated old=new pairs of Pivot's rename param.
std::map<std::string, std::string> parse_renames(const std::string& text) {
  std::map<std::string, std::string> rename;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ';');) {
    // The new name may contain '=' itself ("D=1000 sim"): split at the first one.
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw Error("param 'rename': '" + item + "' is not old=new");
    rename[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return rename;
}

// Reshapes a long table (one row per model and dataset) into the paper's layout: one row per
// model, one column per dataset — what eval.PaperComparison (paper: table1) expects.
class Pivot : public Node {
 public:
  static Contract contract() {
    return Contract("eval.Pivot", "Reshapes rows (key, column, value) into a key × column grid")
        .input("table", "Table", Port::kValue,
               "a long table, e.g. merged learning.EvaluateCLL rows")
        .output("table", "Table", Port::kValue,
                "one row per key, one column per distinct column value")
        .param("rows", &PivotOptions::rows, "the column whose values become rows")
        .param("columns", &PivotOptions::columns, "the column whose values become columns")
        .param("value", &PivotOptions::value, "the column whose cells fill the grid")
        .param("rename", &PivotOptions::rename,
               "';'-separated old=new names for the new columns, e.g. "
               "'cubes-1000=D=1000 sim;ycb-1000=D=1000 YCB'")
        .param("title", &PivotOptions::title, "title (empty: the input's)");
  }
  void process(Context& ctx) override {
    const auto opt = ctx.options<PivotOptions>();
    const auto& in = ctx.in<Table>("table");
    const std::size_t rk = in.column(opt.rows);
    const std::size_t ck = in.column(opt.columns);
    const std::size_t vk = in.column(opt.value);
    std::map<std::string, std::string> rename = parse_renames(opt.rename);
    std::vector<std::string> keys, cols;
    std::map<std::pair<std::string, std::string>, Cell> cells;
    for (const auto& r : in.rows()) {
      const std::string key = r[rk].str(), raw = r[ck].str();
      const std::string col = rename.count(raw) ? rename[raw] : raw;
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
      if (std::find(cols.begin(), cols.end(), col) == cols.end()) cols.push_back(col);
      if (!cells.emplace(std::make_pair(key, col), r[vk]).second) {
        throw Error("two rows for (" + key + ", " + col + ")");
      }
    }
    std::vector<std::string> header = {in.columns()[rk]};
    header.insert(header.end(), cols.begin(), cols.end());
    Table t(opt.title.empty() ? in.title() : opt.title, header);
    for (const auto& key : keys) {
      std::vector<Cell> row = {Cell::text(key)};
      for (const auto& col : cols) {
        auto it = cells.find({key, col});
        row.push_back(it == cells.end() ? Cell::empty() : it->second);
      }
      t.add_row(std::move(row));
    }
    t.set_note(in.note());
    write_table_files(t, ctx.artifacts_dir(), "pivot");
    ctx.out<Table>("table", std::move(t));
  }
};

}  // namespace

void register_tables(Registrar& r) {
  r.add_node<OutcomeTable>();
  r.add_node<MergeTables>();
  r.add_node<PaperComparison>();
  r.add_node<Pivot>();
}

}  // namespace cmpflow::eval
