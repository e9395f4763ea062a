// The report node: one Markdown page with the run's tables and figures, written next to copies of
// the figures so that the folder can be moved or published as it is.
#include <sstream>

#include "cmpflow/atomic_file.hpp"
#include "eval.hpp"

namespace cmpflow::eval {
namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string title = "cmpflow report";
  std::string intro;
  std::string captions;
  std::string video_captions;
  int precision = 3;
};

// The ';'-separated items of `text`.
std::vector<std::string> split_captions(const std::string& text) {
  std::vector<std::string> captions;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ';');) captions.push_back(item);
  return captions;
}

constexpr int kVideos = 6;

class Report : public Node {
 public:
  static Contract contract() {
    Contract c("eval.Report",
               "Writes a Markdown report of tables and figures (with CSV of every table)");
    for (int i = 1; i <= 4; ++i) {
      c.optional_input("table_" + std::to_string(i), "Table", Port::kValue, "a table to include");
    }
    for (int i = 1; i <= 6; ++i) {
      c.optional_input("figure_" + std::to_string(i), "String", Port::kValue,
                       "path of a PNG to include");
    }
    for (int i = 1; i <= kVideos; ++i) {
      c.optional_input("video_" + std::to_string(i), "String", Port::kValue,
                       "path of an MP4 to link (empty: none, e.g. no episode of that verdict)");
    }
    return c.output("path", "String", Port::kValue, "path of report.md")
        .param("title", &ReportOptions::title, "the page's heading")
        .param("intro", &ReportOptions::intro, "a paragraph under the heading")
        .param("captions", &ReportOptions::captions,
               "';'-separated captions of figure_1, figure_2, ...")
        .param("video_captions", &ReportOptions::video_captions,
               "';'-separated captions of video_1, video_2, ...")
        .param("precision", &ReportOptions::precision, 0, 10, "decimals in the tables")
        .uncacheable();  // it writes into this run's directory
  }
  void process(Context& ctx) override {
    const auto opt = ctx.options<ReportOptions>();
    const fs::path dir = ctx.artifacts_dir();
    std::ostringstream md;
    md << "# " << opt.title << "\n\n";
    if (!opt.intro.empty()) md << opt.intro << "\n\n";
    for (int i = 1; i <= 4; ++i) {
      const std::string port = "table_" + std::to_string(i);
      if (!ctx.has_input(port)) continue;
      const auto& t = ctx.in<common::Table>(port);
      md << t.to_markdown(opt.precision) << "\n";
      write_table_files(t, dir, port);
      md << "([CSV](" << port << ".csv))\n\n";
    }
    const std::vector<std::string> captions = split_captions(opt.captions);
    int last_figure = 0;
    for (int i = 1; i <= 6; ++i) {
      if (ctx.has_input("figure_" + std::to_string(i))) last_figure = i;
    }
    if (!captions.empty() && static_cast<int>(captions.size()) != last_figure) {
      throw Error("param 'captions' has " + std::to_string(captions.size()) +
                  " ';'-separated entries but the figures run to figure_" +
                  std::to_string(last_figure) +
                  "; give one caption per figure (no ';' inside a caption)");
    }
    for (int i = 1; i <= 6; ++i) {
      const std::string port = "figure_" + std::to_string(i);
      if (!ctx.has_input(port)) continue;
      const fs::path src = ctx.in<std::string>(port);
      if (!fs::exists(src)) throw Error("figure on '" + port + "' does not exist: " + src.string());
      const std::string name = port + src.extension().string();
      write_atomic(dir / name, [&](const fs::path& tmp) {
        fs::copy_file(src, tmp, fs::copy_options::overwrite_existing);
      });
      const std::string caption =
          i - 1 < static_cast<int>(captions.size()) ? captions[i - 1] : src.filename().string();
      md << "![" << caption << "](" << name << ")\n\n*" << caption << "*\n\n";
    }
    write_videos(ctx, opt, md);
    const fs::path path = dir / "report.md";
    write_file_atomic(path, md.str());
    ctx.log("report: " + path.string());
    ctx.out<std::string>("path", path.string());
  }

 private:
  // The videos as links (a Markdown page cannot show an MP4), copied beside the report.
  static void write_videos(Context& ctx, const ReportOptions& opt, std::ostringstream& md) {
    const std::vector<std::string> captions = split_captions(opt.video_captions);
    int last = 0;
    for (int i = 1; i <= kVideos; ++i)
      if (ctx.has_input("video_" + std::to_string(i))) last = i;
    if (last == 0) return;
    if (!captions.empty() && static_cast<int>(captions.size()) != last) {
      throw Error("param 'video_captions' has " + std::to_string(captions.size()) +
                  " ';'-separated entries but the videos run to video_" + std::to_string(last) +
                  "; give one caption per video (no ';' inside a caption)");
    }
    md << "Videos (MP4, from the scene camera):\n\n";
    for (int i = 1; i <= kVideos; ++i) {
      const std::string port = "video_" + std::to_string(i);
      if (!ctx.has_input(port)) continue;
      const fs::path src = ctx.in<std::string>(port);
      const std::string caption =
          i - 1 < static_cast<int>(captions.size()) ? captions[i - 1] : port;
      if (src.empty()) {
        md << "- " << caption << ": no such episode\n";
        continue;
      }
      if (!fs::exists(src)) throw Error("video on '" + port + "' does not exist: " + src.string());
      const std::string name = port + src.extension().string();
      write_atomic(ctx.artifacts_dir() / name, [&](const fs::path& tmp) {
        fs::copy_file(src, tmp, fs::copy_options::overwrite_existing);
      });
      md << "- [" << caption << "](" << name << ")\n";
    }
    md << "\n";
  }
};

}  // namespace

void register_report(Registrar& r) { r.add_node<Report>(); }

}  // namespace cmpflow::eval
