// The report node: one Markdown page with the run's tables and figures, written next to copies of
// the figures so that the folder can be moved or published as it is.
#include <fstream>
#include <sstream>

#include "eval.hpp"

namespace cmpflow::eval {
namespace {

namespace fs = std::filesystem;

class Report : public Node {
 public:
  static Contract contract() {
    Contract c("eval.Report", "Writes a Markdown report of tables and figures (with CSV of every table)");
    for (int i = 1; i <= 4; ++i) {
      c.optional_input("table_" + std::to_string(i), "Table", Port::kValue, "a table to include");
    }
    for (int i = 1; i <= 6; ++i) {
      c.optional_input("figure_" + std::to_string(i), "String", Port::kValue, "path of a PNG to include");
    }
    return c.output("path", "String", Port::kValue, "path of report.md")
        .param_string("title", "cmpflow report", "the page's heading")
        .param_string("intro", "", "a paragraph under the heading")
        .param_string("captions", "", "';'-separated captions of figure_1, figure_2, ...")
        .param_int("precision", 3, 0, 10, "decimals in the tables")
        .uncacheable();  // it writes into this run's directory
  }
  void process(Context& ctx) override {
    const fs::path dir = ctx.artifacts_dir();
    std::ostringstream md;
    md << "# " << ctx.params().get_string("title") << "\n\n";
    if (!ctx.params().get_string("intro").empty()) md << ctx.params().get_string("intro") << "\n\n";
    for (int i = 1; i <= 4; ++i) {
      const std::string port = "table_" + std::to_string(i);
      if (!ctx.has_input(port)) continue;
      const auto& t = ctx.in<common::Table>(port);
      md << t.to_markdown(static_cast<int>(ctx.params().get_int("precision"))) << "\n";
      write_table_files(t, dir, port);
      md << "([CSV](" << port << ".csv))\n\n";
    }
    std::vector<std::string> captions;
    {
      std::stringstream s(ctx.params().get_string("captions"));
      for (std::string item; std::getline(s, item, ';');) captions.push_back(item);
    }
    int last_figure = 0;
    for (int i = 1; i <= 6; ++i) {
      if (ctx.has_input("figure_" + std::to_string(i))) last_figure = i;
    }
    if (!captions.empty() && static_cast<int>(captions.size()) != last_figure) {
      throw Error("eval.Report: param 'captions' has " + std::to_string(captions.size()) +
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
      fs::copy_file(src, dir / name, fs::copy_options::overwrite_existing);
      const std::string caption = i - 1 < static_cast<int>(captions.size()) ? captions[i - 1] : src.filename().string();
      md << "![" << caption << "](" << name << ")\n\n*" << caption << "*\n\n";
    }
    const fs::path path = dir / "report.md";
    {
      std::ofstream out(path.string() + ".tmp");
      out << md.str();
    }
    fs::rename(path.string() + ".tmp", path);
    ctx.log("report: " + path.string());
    ctx.out<std::string>("path", path.string());
  }
};

}  // namespace

void register_report(Registrar& r) { r.add_node<Report>(); }

}  // namespace cmpflow::eval
