// graphs/tiny-e2e.yaml end to end, in-process: a few dozen cube demonstrations, every model
// trained for one epoch, three held-out episodes per model on the simulated Baxter. Checks that
// the run produces Table 2 (the paper's rows and columns, ours beside the paper's), the CLL rows
// of Table 1, the report with its figures, and the CSV of every table; and that a second run
// restores its stages from the cache.
#include <gtest/gtest.h>

#include <cmath>
#include <cmpflow/report/table.hpp>
#include <cmpflow/session.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using cmpflow::common::Table;

namespace {

fs::path source_dir() {
  const char* s = std::getenv("CMPFLOW_SOURCE_DIR");  // set by CTest (cmpflow_add_test)
  return s != nullptr ? fs::path(s) : fs::current_path();
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

std::vector<std::string> first_column(const Table& t) {
  std::vector<std::string> v;
  for (const auto& r : t.rows()) v.push_back(r.at(0).str());
  return v;
}

class TinyEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = fs::temp_directory_path() /
           ("cmpflow-pipeline-test-" + std::to_string(std::random_device{}()));
    fs::create_directories(tmp_);
  }
  static void TearDownTestSuite() { fs::remove_all(tmp_); }

  static cmpflow::RunResult run(const std::string& name) {
    static cmpflow::Session* session = new cmpflow::Session;  // lives for the whole program
    const auto graph = session->check_file(source_dir() / "graphs" / "tiny-e2e.yaml");
    cmpflow::RunOptions o;
    o.threads = 2;
    o.run_dir = tmp_ / name;
    o.cache_dir = tmp_ / "cache";
    return session->run(graph, o);
  }

  static fs::path tmp_;
};
fs::path TinyEndToEnd::tmp_;

TEST_F(TinyEndToEnd, ProducesTablesReportAndFiguresThenRestoresFromTheCache) {
  const cmpflow::RunResult r = run("first");
  ASSERT_TRUE(r.ok) << r.error;

  // Table 2: the paper's rows, in its order, then ours beyond the paper (no paper number), and
  // our columns beside the paper's.
  const Table& t2 = r.outputs.at("table2").value.get<Table>();
  EXPECT_EQ(first_column(t2), (std::vector<std::string>{"NN", "CMP − SAS − LN", "CMP − LN", "CMP",
                                                        "CMP, best of S"}));
  EXPECT_EQ(t2.columns(), (std::vector<std::string>{
                              "model", "episodes", "success %", "success % (paper)", "unfeasible %",
                              "unfeasible % (paper)", "wrong %", "wrong % (paper)"}));
  for (const auto& row : t2.rows()) {
    EXPECT_DOUBLE_EQ(row[t2.column("episodes")].number(), 3.0) << row[0].str();
    const double sum = row[t2.column("success %")].number() +
                       row[t2.column("unfeasible %")].number() + row[t2.column("wrong %")].number();
    EXPECT_NEAR(sum, 100.0, 1e-9) << row[0].str();
    EXPECT_EQ(row[t2.column("success % (paper)")].is_number(), row[0].str() != "CMP, best of S")
        << row[0].str();
  }
  EXPECT_DOUBLE_EQ(t2.row("CMP")[t2.column("success % (paper)")].number(), 75.7);

  // Table 1's rows for this dataset: one per model, a finite CLL for each.
  const Table& t1 = r.outputs.at("cll").value.get<Table>();
  EXPECT_EQ(t1.columns(),
            (std::vector<std::string>{"model", "dataset", "split", "n", "W", "samples",
                                      "CLL per dim", "CLL per demonstration"}));
  EXPECT_EQ(first_column(t1),
            (std::vector<std::string>{"NN", "CMP, z ~ N(0, I)", "CMP, learned prior"}));
  for (const auto& row : t1.rows()) {
    EXPECT_TRUE(std::isfinite(row[t1.column("CLL per dim")].number())) << row[0].str();
    EXPECT_GT(row[t1.column("n")].number(), 0.0);
  }

  // The report: both tables, its figures copied beside it, a CSV of every table.
  const fs::path report = r.outputs.at("report").value.get<std::string>();
  ASSERT_TRUE(fs::exists(report)) << report;
  const std::string md = read(report);
  EXPECT_NE(md.find("| NN |"), std::string::npos) << md;
  EXPECT_NE(md.find("success % (paper)"), std::string::npos) << md;
  EXPECT_NE(md.find("CMP, learned prior"), std::string::npos) << md;
  const fs::path dir = report.parent_path();
  // Figures: the outcome bars, the trajectories (tiny-e2e.yaml's own figure_2), CMP's and the
  // LN's training curves, NN's and CMP − LN's verdict galleries (table2-ablation.yaml's report).
  for (const char* f : {"figure_1.png", "figure_2.png", "figure_3.png", "figure_4.png",
                        "figure_5.png", "figure_6.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_GT(fs::file_size(dir / f), 1000u) << f;
  }
  EXPECT_EQ(first_line(dir / "table_1.csv").rfind("model,episodes,success %", 0), 0u)
      << first_line(dir / "table_1.csv");
  EXPECT_EQ(first_line(dir / "table_2.csv").rfind("model,dataset,split", 0), 0u)
      << first_line(dir / "table_2.csv");
  EXPECT_TRUE(fs::exists(r.run_dir / "manifest.yaml"));

  // Second run: every training stage restored, same numbers.
  const cmpflow::RunResult again = run("second");
  ASSERT_TRUE(again.ok) << again.error;
  for (const auto& n : again.nodes) {
    if (n.type.rfind("learning.Train", 0) == 0 || n.type == "scene.BuildDataset") {
      EXPECT_NE(n.status, cmpflow::NodeReport::kRan) << n.id << " ran again: " << n.reason;
    }
  }
  const Table& t2b = again.outputs.at("table2").value.get<Table>();
  ASSERT_EQ(t2b.rows().size(), t2.rows().size());
  for (std::size_t i = 0; i < t2.rows().size(); ++i) {
    EXPECT_EQ(t2b.rows()[i][t2.column("success %")].number(),
              t2.rows()[i][t2.column("success %")].number());
  }
}

}  // namespace
