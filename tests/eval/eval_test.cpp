// The eval plugin's nodes, fed by small in-process nodes that make outcomes and tables.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cmpflow/session.hpp>
#include <cmpflow/testing.hpp>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "cmpflow/report/table.hpp"
#include "cmpflow/types/image.hpp"
#include "cmpflow/types/model.hpp"
#include "cmpflow/types/outcome.hpp"
#include "cmpflow/types/trajectory.hpp"

namespace cmpflow::eval {
namespace {

using common::Cell;
using common::Table;
using ::testing::HasSubstr;

// Emits `count` outcomes: verdict = success, success, success, unfeasible, wrong, repeating.
class FakeOutcomes : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Outcomes", "outcomes for tests")
        .output("outcome", "Outcome", Port::kStream, "episodes")
        .param_int("count", 10, 0, 1000, "episodes")
        .param_string("label", "CMP", "label");
  }
  void open(Context& ctx) override { ctx.set_ticks(ctx.params().get_int("count")); }
  void process(Context& ctx) override {
    common::Outcome o;
    o.episode = ctx.tick();
    o.label = ctx.params().get_string("label");
    const int k = static_cast<int>(ctx.tick() % 5);
    o.verdict = k < 3    ? common::Verdict::kSuccess
                : k == 3 ? common::Verdict::kUnfeasible
                         : common::Verdict::kWrong;
    ctx.out<common::Outcome>("outcome", o);
  }
};

// A picture per tick (a grey square whose shade is the tick) at even ticks, "" at odd ones; or
// none at all with draw: false.
class FakePictures : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Pictures", "episode pictures for tests")
        .output("picture", "String", Port::kStream, "paths")
        .param_int("count", 10, 0, 1000, "episodes")
        .param_bool("draw", true, "draw any");
  }
  void open(Context& ctx) override { ctx.set_ticks(ctx.params().get_int("count")); }
  void process(Context& ctx) override {
    if (!ctx.params().get_bool("draw") || ctx.tick() % 2 == 1) {
      ctx.out<std::string>("picture", "");
      return;
    }
    const auto path = ctx.artifacts_dir() / ("p" + std::to_string(ctx.tick()) + ".png");
    const double shade = 20.0 * static_cast<double>(ctx.tick());
    cv::imwrite(path.string(), cv::Mat(50, 80, CV_8UC3, cv::Scalar(shade, shade, shade)));
    ctx.out<std::string>("picture", path.string());
  }
};

class FakeTable : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Table", "a table for tests")
        .output("table", "Table", Port::kValue, "a table")
        .param_string("column", "success %", "the numeric column's name");
  }
  void process(Context& ctx) override {
    Table t("t", {"model", ctx.params().get_string("column")});
    t.add_row({Cell::text("CMP"), Cell::num(91.0)});
    t.add_row({Cell::text("NN"), Cell::num(40.0)});
    ctx.out<Table>("table", t);
  }
};

// Table 2's shape with standard errors: CMP 50 ± 10 % and NN 40 % without one.
class FakeErrors : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Errors", "a table with standard errors")
        .output("table", "Table", Port::kValue, "a table");
  }
  void process(Context& ctx) override {
    Table t("t", {"model", "success %"});
    t.add_row({Cell::text("CMP"), Cell::num(50.0, 10.0)});
    t.add_row({Cell::text("NN"), Cell::num(40.0)});
    ctx.out<Table>("table", t);
  }
};

// A model whose training wrote curves.csv beside it: epochs 1..10, training loss 1.0, 0.9, ..
// 0.1 and a validation CLL of 0.5 e; with bad: true a cell that is not a number on line 3.
class FakeModel : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Model", "a model with its training curves")
        .output("model", "Model", Port::kValue, "a model")
        .param_bool("bad", false, "a broken curves.csv");
  }
  void process(Context& ctx) override {
    std::string csv = "epoch,train_loss,train_kl,val_cll_per_dim,seconds\n";
    for (int e = 1; e <= 10; ++e) {
      csv += std::to_string(e) + "," + std::to_string(1.0 - 0.1 * (e - 1)) + ",0," +
             (ctx.params().get_bool("bad") && e == 2 ? "x" : std::to_string(0.5 * e)) + ",1\n";
    }
    std::ofstream(ctx.artifacts_dir() / "curves.csv") << csv;
    common::Model m;
    m.kind = "cmp";
    m.path = ctx.artifacts_dir() / "model.pt";
    ctx.out<common::Model>("model", m);
  }
};

// A video file and an empty path (no episode of that verdict), as baxter.EpisodeVideos gives.
class FakeVideos : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Videos", "video paths for tests")
        .output("a", "String", Port::kValue, "an MP4's path")
        .output("none", "String", Port::kValue, "empty");
  }
  void process(Context& ctx) override {
    const auto path = ctx.artifacts_dir() / "wrong.mp4";
    std::ofstream(path) << "not really a video";
    ctx.out<std::string>("a", path.string());
    ctx.out<std::string>("none", "");
  }
};

class FakeScene : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Scene", "an image and a trajectory per tick")
        .output("image", "Image", Port::kStream, "a blue image")
        .output("trajectory", "Trajectory", Port::kStream, "a line across the table");
  }
  void open(Context& ctx) override { ctx.set_ticks(3); }
  void process(Context& ctx) override {
    common::Image im;
    im.camera.width = im.camera.height = 64;
    im.rgb = cv::Mat(64, 64, CV_8UC3, cv::Scalar(30, 60, 200));
    ctx.out<common::Image>("image", im);
    common::Trajectory t;
    t.phase = Eigen::VectorXd::LinSpaced(20, 0, 1);
    t.positions.resize(20, 3);
    for (int i = 0; i < 20; ++i) t.positions.row(i) << 0.5 + 0.01 * i, 0.2, -0.1;
    ctx.out<common::Trajectory>("trajectory", t);
  }
};

Session& session() {
  static Session s;
  static const bool registered = [] {
    s.registry().register_in_process("fake", [](Registrar& r) {
      r.add_node<FakeOutcomes>();
      r.add_node<FakePictures>();
      r.add_node<FakeTable>();
      r.add_node<FakeScene>();
      r.add_node<FakeErrors>();
      r.add_node<FakeModel>();
      r.add_node<FakeVideos>();
    });
    return true;
  }();
  (void)registered;
  return s;
}

RunResult run(const std::string& yaml) {
  RunOptions o;
  o.run_dir =
      std::filesystem::temp_directory_path() / ("cmpflow-eval-" + std::to_string(::getpid()));
  auto r = session().run(session().check_text(yaml), o);
  EXPECT_TRUE(r.ok) << r.error;
  return r;
}

TEST(Eval, OutcomeTableCountsVerdictsWithBinomialErrors) {
  auto r = run(R"(cmpflow: 1
name: outcomes
nodes:
  o: {type: fake.Outcomes, params: {count: 10}}
  t: {type: eval.OutcomeTable, inputs: {outcome: o.outcome}}
outputs: {table: t.table}
)");
  const auto& t = r.outputs.at("table").value.get<Table>();
  const auto& row = t.row("CMP");
  EXPECT_DOUBLE_EQ(row[t.column("episodes")].number(), 10);
  EXPECT_DOUBLE_EQ(row[t.column("success %")].number(), 60);
  EXPECT_DOUBLE_EQ(row[t.column("unfeasible %")].number(), 20);
  EXPECT_DOUBLE_EQ(row[t.column("wrong %")].number(), 20);
  EXPECT_NEAR(*row[t.column("success %")].stderr_, 100 * std::sqrt(0.6 * 0.4 / 10), 1e-9);
  // Markdown: the count column prints whole numbers, the percentages keep their digits.
  EXPECT_THAT(t.to_markdown(), HasSubstr("| CMP | 10 | 60.000 ± 15.492 |"));
}

// episodes.csv is RFC 4180: a label or reason holding a comma or a quote is one quoted field (the
// row "CMP, best of S" once split into seven fields, and Python's reader refused the file).
TEST(Eval, OutcomeTableQuotesLabelsWithCommas) {
  auto r = run(R"(cmpflow: 1
name: outcomes-comma
nodes:
  o: {type: fake.Outcomes, params: {count: 2, label: "CMP, best of \"S\""}}
  t: {type: eval.OutcomeTable, inputs: {outcome: o.outcome}}
outputs: {table: t.table}
)");
  ASSERT_TRUE(r.ok) << r.error;
  std::ifstream in(r.run_dir / "t" / "episodes.csv");
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  EXPECT_EQ(header, "episode,model,target,verdict,approach_error_m,reason");
  EXPECT_EQ(line, "0,\"CMP, best of \"\"S\"\"\",-1,success,0.000000,");
  EXPECT_EQ(common::csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(common::csv_field("plain"), "plain");
}

TEST(Eval, OnlyColumnsOfWholeNumbersPrintWhole) {
  Table t("t", {"model", "episodes", "paper %"});
  t.add_row({common::Cell::text("a"), common::Cell::num(300), common::Cell::num(56.0)});
  t.add_row({common::Cell::text("b"), common::Cell::num(300), common::Cell::num(39.7)});
  const std::string md = t.to_markdown(1);
  EXPECT_THAT(md, HasSubstr("| a | 300 | 56.0 |"));
  EXPECT_THAT(md, HasSubstr("| b | 300 | 39.7 |"));
}

TEST(Eval, PaperNumbersStandBesideOurs) {
  auto r = run(R"(cmpflow: 1
name: paper
nodes:
  o: {type: fake.Outcomes}
  t: {type: eval.OutcomeTable, inputs: {outcome: o.outcome}}
  p: {type: eval.PaperComparison, inputs: {table: t.table}, params: {paper: table2}}
outputs: {table: p.table}
)");
  const auto& t = r.outputs.at("table").value.get<Table>();
  EXPECT_EQ(t.columns()[2], "success %");
  EXPECT_EQ(t.columns()[3], "success % (paper)");
  EXPECT_DOUBLE_EQ(t.row("CMP")[t.column("success % (paper)")].number(), 75.7);
  EXPECT_FALSE(t.row("CMP")[t.column("episodes")].stderr_.has_value());
}

TEST(Eval, MergeRefusesTablesWithOtherColumns) {
  auto r = session().run(session().check_text(R"(cmpflow: 1
name: merge
nodes:
  a: {type: fake.Table}
  b: {type: fake.Table, params: {column: other}}
  m: {type: eval.MergeTables, inputs: {a: a.table, b: b.table}}
)"));
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error,
              HasSubstr("table on input 'b' ('t') has other columns than the table on 'a'"));
}

TEST(Eval, FiguresAndReport) {
  auto r = run(R"(cmpflow: 1
name: report
nodes:
  a: {type: fake.Table}
  bars: {type: eval.BarChart, inputs: {table: a.table}}
  scene: {type: fake.Scene}
  fig: {type: eval.TrajectoryFigure, inputs: {image: scene.image, a: scene.trajectory}, params: {labels: CMP}}
  report: {type: eval.Report, inputs: {table_1: a.table, figure_1: bars.png, figure_2: fig.png},
           params: {title: Test report, captions: "bars;trajectories"}}
outputs: {report: report.path, bars: bars.png}
)");
  const std::string path = r.outputs.at("report").value.get<std::string>();
  std::ifstream in(path);
  const std::string md((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(md, HasSubstr("# Test report"));
  EXPECT_THAT(md, HasSubstr("| CMP | 91 |"));  // a column of whole numbers prints them whole
  EXPECT_THAT(md, HasSubstr("![bars](figure_1.png)"));
  const cv::Mat bars = cv::imread(r.outputs.at("bars").value.get<std::string>());
  ASSERT_FALSE(bars.empty());
  EXPECT_GT(bars.cols, 100);
  const cv::Mat fig =
      cv::imread((std::filesystem::path(path).parent_path() / "figure_2.png").string());
  ASSERT_FALSE(fig.empty());
}

// The bars' error bars, at max: 100 (the plot from y = 340, value 0, up to y = 60, value 100;
// group g's first bar at x = 90 + 100 g, 32 px wide): CMP's bar ends at y = 200 (50 %), its
// whisker runs from y = 172 (60 %) to 228 (40 %) at x = 106 with caps 12 px wide; NN's bar, with no
// standard error, has nothing above its label (baseline 222) where a whisker would be.
TEST(Eval, BarChartDrawsEachBarsStandardError) {
  auto r = run(R"(cmpflow: 1
name: errorbars
nodes:
  a: {type: fake.Errors}
  bars: {type: eval.BarChart, inputs: {table: a.table}, params: {max: 100}}
outputs: {bars: bars.png}
)");
  const cv::Mat img = cv::imread(r.outputs.at("bars").value.get<std::string>());
  ASSERT_FALSE(img.empty());
  auto dark = [&](int x, int y) {
    const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
    return p[0] < 80 && p[1] < 80 && p[2] < 80;
  };
  auto white = [&](int x, int y) { return img.at<cv::Vec3b>(y, x) == cv::Vec3b(255, 255, 255); };
  for (int y = 172; y <= 228; ++y) EXPECT_TRUE(dark(106, y)) << "whisker at y = " << y;
  for (const int y : {172, 228}) {  // the caps
    EXPECT_TRUE(dark(100, y)) << "cap at y = " << y;
    EXPECT_TRUE(dark(112, y)) << "cap at y = " << y;
  }
  EXPECT_TRUE(white(106, 169));  // above the cap, below the label
  EXPECT_TRUE(white(96, 190));   // beside the whisker, above the bar
  const cv::Vec3b bar = img.at<cv::Vec3b>(215, 95);
  EXPECT_EQ(bar, cv::Vec3b(180, 119, 31));  // the bar itself beside its whisker
  for (int y = 201; y <= 208; ++y) EXPECT_TRUE(white(206, y)) << "NN at y = " << y;  // 200: grid
  EXPECT_EQ(img.at<cv::Vec3b>(230, 206), cv::Vec3b(180, 119, 31));  // NN's bar, 40 %: y >= 228
}

// The training curves' axes (plot.hpp's layout: each plot 440 x 320, its box from x = 78 to 424
// and y = 34 to 268): the loss's ticks 0, 0.2, .., 1.0 at y = 268 - 234 v and the epochs' 0, 2, ..,
// 10 at x = 78 + 34.6 e each carry a number beside them and none lies halfway between two; both
// axes carry their label, the y axis's upright.
TEST(Eval, TrainingCurvesHaveLabelledAxesWithNumberedTicks) {
  auto r = run(R"(cmpflow: 1
name: curves
nodes:
  m: {type: fake.Model}
  curves: {type: eval.TrainingCurves, inputs: {model: m.model}}
outputs: {png: curves.png}
)");
  const cv::Mat img = cv::imread(r.outputs.at("png").value.get<std::string>());
  ASSERT_FALSE(img.empty());
  ASSERT_EQ(img.cols, 880);
  ASSERT_EQ(img.rows, 320);
  // Dark pixels in the box [x0, x1] x [y0, y1].
  auto ink = [&](int x0, int x1, int y0, int y1) {
    int n = 0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        n += p[0] < 160 && p[1] < 160 && p[2] < 160;
      }
    return n;
  };
  for (int k = 0; k <= 5; ++k) {
    const int y = static_cast<int>(std::lround(268 - 234 * 0.2 * k));
    EXPECT_GT(ink(40, 69, y - 3, y + 3), 0) << "no number at the y tick " << 0.2 * k;
    EXPECT_GT(ink(73, 77, y, y), 0) << "no tick mark at " << 0.2 * k;
    if (k < 5) {
      const int mid = static_cast<int>(std::lround(268 - 234 * (0.2 * k + 0.1)));
      EXPECT_EQ(ink(40, 69, mid - 2, mid + 2), 0) << "a number between the ticks at " << mid;
    }
  }
  for (int e = 0; e <= 10; e += 2) {
    const int x = static_cast<int>(std::lround(78 + 34.6 * e));
    EXPECT_GT(ink(x - 3, x + 3, 276, 288), 0) << "no number at the epoch tick " << e;
    if (e < 10) {
      EXPECT_EQ(ink(x + 15, x + 19, 276, 288), 0) << "a number beside epoch " << e;
    }
  }
  EXPECT_GT(ink(200, 300, 298, 312), 0);  // "epoch" under the axis
  // The y axis's label runs upright along it: its ink is taller than wide.
  int y_top = 320, y_bottom = 0, x_left = 40, x_right = 0;
  for (int y = 34; y <= 268; ++y)
    for (int x = 0; x < 30; ++x)
      if (ink(x, x, y, y)) {
        y_top = std::min(y_top, y), y_bottom = std::max(y_bottom, y);
        x_left = std::min(x_left, x), x_right = std::max(x_right, x);
      }
  EXPECT_GT(y_bottom - y_top, 100);
  EXPECT_LT(x_right - x_left, 20);
  EXPECT_GT(ink(440 + 40, 440 + 69, 30, 270), 0);  // the validation plot's numbers
}

TEST(Eval, TrainingCurvesNameTheBadLine) {
  RunOptions o;
  o.run_dir =
      std::filesystem::temp_directory_path() / ("cmpflow-eval-bad-" + std::to_string(::getpid()));
  auto r = session().run(session().check_text(R"(cmpflow: 1
name: badcurves
nodes:
  m: {type: fake.Model, params: {bad: true}}
  curves: {type: eval.TrainingCurves, inputs: {model: m.model}}
outputs: {png: curves.png}
)"),
                         o);
  EXPECT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("curves.csv:3: 'x' is not a number"));
}

// Videos are linked (copied beside the report), an empty one says so, and the captions count.
TEST(Eval, ReportLinksTheVideos) {
  auto r = run(R"(cmpflow: 1
name: videos
nodes:
  v: {type: fake.Videos}
  report: {type: eval.Report, inputs: {video_1: v.none, video_2: v.a},
           params: {video_captions: "first success;first wrong"}}
outputs: {report: report.path}
)");
  const std::filesystem::path path = r.outputs.at("report").value.get<std::string>();
  std::ifstream in(path);
  const std::string md((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(md, HasSubstr("- first success: no such episode\n"));
  EXPECT_THAT(md, HasSubstr("- [first wrong](video_2.mp4)\n"));
  EXPECT_TRUE(std::filesystem::exists(path.parent_path() / "video_2.mp4"));
  RunOptions o;
  o.run_dir =
      std::filesystem::temp_directory_path() / ("cmpflow-eval-vc-" + std::to_string(::getpid()));
  auto bad = session().run(session().check_text(R"(cmpflow: 1
name: videocaptions
nodes:
  v: {type: fake.Videos}
  report: {type: eval.Report, inputs: {video_1: v.a}, params: {video_captions: "a;b"}}
outputs: {report: report.path}
)"),
                           o);
  EXPECT_FALSE(bad.ok);
  EXPECT_THAT(bad.error, HasSubstr("'video_captions' has 2 ';'-separated entries but the videos "
                                   "run to video_1"));
}

// One panel per verdict, the first drawn episode of each: ticks 0 (success; drawn), 3
// (unfeasible; not drawn) then 8 (unfeasible; drawn), 4 (wrong; drawn). Without pictures: an
// error that says what to set.
TEST(Eval, VerdictGalleryShowsTheFirstDrawnEpisodeOfEachVerdict) {
  auto r = run(R"(cmpflow: 1
name: gallery
nodes:
  o: {type: fake.Outcomes, params: {count: 10}}
  p: {type: fake.Pictures, params: {count: 10}}
  g: {type: eval.VerdictGallery, inputs: {outcome: o.outcome, picture: p.picture},
      params: {height: 100}}
outputs: {png: g.png}
)");
  const cv::Mat img = cv::imread(r.outputs.at("png").value.get<std::string>());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 3 * 160);  // three 80 x 50 pictures at 100 px high
  EXPECT_EQ(img.rows, 100 + 36);
  // The panels in verdict order: success (tick 0), unfeasible (tick 8), wrong (tick 4).
  EXPECT_EQ(img.at<cv::Vec3b>(100, 80)[0], 0);
  EXPECT_EQ(img.at<cv::Vec3b>(100, 160 + 80)[0], 160);
  EXPECT_EQ(img.at<cv::Vec3b>(100, 320 + 80)[0], 80);

  RunOptions o;
  o.run_dir =
      std::filesystem::temp_directory_path() / ("cmpflow-eval-g-" + std::to_string(::getpid()));
  const auto bad = session().run(session().check_text(R"(cmpflow: 1
name: gallery
nodes:
  o: {type: fake.Outcomes, params: {count: 4}}
  p: {type: fake.Pictures, params: {count: 4, draw: false}}
  g: {type: eval.VerdictGallery, inputs: {outcome: o.outcome, picture: p.picture}}
outputs: {png: g.png}
)"),
                                 o);
  EXPECT_FALSE(bad.ok);
  EXPECT_THAT(bad.error, HasSubstr("none of the 4 episodes came with a picture; set render: true"));
}

// Captions are matched to figures by position: a count that does not match is an error that
// says both counts (a ';' inside a caption shifted every later one).
TEST(Eval, ReportRefusesCaptionsThatDoNotMatchTheFigures) {
  RunOptions o;
  o.run_dir =
      std::filesystem::temp_directory_path() / ("cmpflow-eval-c-" + std::to_string(::getpid()));
  const auto r = session().run(session().check_text(R"(cmpflow: 1
name: captions
nodes:
  a: {type: fake.Table}
  bars: {type: eval.BarChart, inputs: {table: a.table}}
  report: {type: eval.Report, inputs: {figure_1: bars.png, figure_2: bars.png},
           params: {captions: "bars (left; right);more bars"}}
outputs: {report: report.path}
)"),
                               o);
  EXPECT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("'captions' has 3 ';'-separated entries but the figures run to "
                                 "figure_2"));
}

class FakeLong : public Node {
 public:
  static Contract contract() {
    return Contract("fake.Long", "a long CLL table").output("table", "Table", Port::kValue, "rows");
  }
  void process(Context& ctx) override {
    Table t("cll", {"model", "dataset", "CLL per dim"});
    t.add_row({Cell::text("NN"), Cell::text("cubes-1000"), Cell::num(-0.2, 0.05)});
    t.add_row({Cell::text("NN"), Cell::text("ycb-1000"), Cell::num(-0.3)});
    t.add_row({Cell::text("CMP, learned prior"), Cell::text("cubes-1000"), Cell::num(0.5)});
    ctx.out<Table>("table", t);
  }
};

TEST(Eval, PivotMakesThePapersLayoutAndThePaperStandsBeside) {
  static const bool once = [] {
    session().registry().register_in_process("fake_long",
                                             [](Registrar& r) { r.add_node<FakeLong>(); });
    return true;
  }();
  (void)once;
  auto r = run(R"(cmpflow: 1
name: pivot
nodes:
  long: {type: fake.Long}
  pivot: {type: eval.Pivot, inputs: {table: long.table},
          params: {rename: "cubes-1000=D=1000 sim;ycb-1000=D=1000 YCB"}}
  paper: {type: eval.PaperComparison, inputs: {table: pivot.table}, params: {paper: table1}}
outputs: {pivot: pivot.table, paper: paper.table}
)");
  const auto& p = r.outputs.at("pivot").value.get<Table>();
  EXPECT_EQ(p.columns(), (std::vector<std::string>{"model", "D=1000 sim", "D=1000 YCB"}));
  EXPECT_DOUBLE_EQ(p.row("NN")[1].number(), -0.2);
  EXPECT_DOUBLE_EQ(*p.row("NN")[1].stderr_, 0.05);
  EXPECT_FALSE(p.row("CMP, learned prior")[2].is_number());  // no such run: an empty cell
  const auto& t = r.outputs.at("paper").value.get<Table>();
  EXPECT_DOUBLE_EQ(t.row("CMP, learned prior")[t.column("D=1000 sim (paper)")].number(), 1.704);
}

// Pivot's params, bound to its options struct, on one node (testkit::NodeRun): the columns it
// pivots on, the renames and the title reach it; a malformed rename is the node's own error.
TEST(Eval, PivotParamsReachTheNode) {
  Table in("cll", {"variant", "data", "score"});
  in.add_row({Cell::text("NN"), Cell::text("cubes-1000"), Cell::num(-0.2)});
  in.add_row({Cell::text("CMP"), Cell::text("cubes-1000"), Cell::num(0.5)});
  auto pivot = [&] {
    return testkit::NodeRun(session().registry(), "eval.Pivot")
        .param("rows", "variant")
        .param("columns", "data")
        .param("value", "score")
        .input<Table>("table", in);
  };
  const auto out = pivot().param("rename", "cubes-1000=D=1000 sim").param("title", "T").run();
  const auto& t = out.value<Table>("table");
  EXPECT_EQ(t.title(), "T");
  EXPECT_EQ(t.columns(), (std::vector<std::string>{"variant", "D=1000 sim"}));
  EXPECT_DOUBLE_EQ(t.row("CMP")[1].number(), 0.5);
  EXPECT_EQ(pivot().param("rename", "cubes").error(), "param 'rename': 'cubes' is not old=new");
}

}  // namespace
}  // namespace cmpflow::eval
