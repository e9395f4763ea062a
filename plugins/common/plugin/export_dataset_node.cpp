// common.ExportDataset: a dataset file as NumPy .npz files (cmpflow/dataset/npz_export.hpp);
// `cmpflow export dataset FILE --format npz --out DIR` runs it.
#include <cmpflow/plugin.hpp>

#include "cmpflow/dataset/dataset.hpp"
#include "cmpflow/dataset/npz_export.hpp"
#include "export_dataset_node.hpp"

namespace cmpflow::common {
namespace {

struct ExportOptions {
  std::string source;
  std::string format = "npz";
};

class ExportDataset : public Node {
 public:
  static Contract contract() {
    return Contract("common.ExportDataset",
                    "A dataset file as NumPy arrays: <split>.npz per split (images once per "
                    "demonstration, tasks, trajectories, weights, goals, ...) and dataset.json, "
                    "in the node's artifacts")
        .optional_input("dataset", "Dataset", Port::kValue, "the dataset (else the source param)")
        .output("directory", "String", Port::kValue, "the folder holding the files")
        .param("source", &ExportOptions::source, "without the dataset input: a dataset .h5 file")
        .param("format", &ExportOptions::format, {"npz"}, "the output format")
        .uncacheable()
        .version(1);
  }

  void process(Context& ctx) override {
    const auto opt = ctx.options<ExportOptions>();
    std::filesystem::path file = opt.source;
    if (ctx.has_input("dataset")) {
      file = ctx.in<Dataset>("dataset").path;
    } else if (file.empty()) {
      throw Error("common.ExportDataset needs its dataset input or the source param");
    }
    export_npz(file, ctx.artifacts_dir());
    ctx.out<std::string>("directory", ctx.artifacts_dir().string());
  }
};

}  // namespace

void register_export_dataset_node(Registrar& r) { r.add_node<ExportDataset>(); }

}  // namespace cmpflow::common
