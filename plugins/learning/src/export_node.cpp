// learning.ExportModel: a trained model as files Python reads (model_export.hpp), made on demand
// from an existing checkpoint; `cmpflow export model` runs it.
#include <cmpflow/plugin.hpp>
#include <cmpflow/types/model.hpp>

#include "model_export.hpp"
#include "node_support.hpp"

namespace cmpflow::learning {
namespace {

struct ExportOptions {
  std::string source;
};

class ExportModel : public Node {
 public:
  static Contract contract() {
    return Contract("learning.ExportModel",
                    "A model as files Python reads: model.pt (torch.load: a dict of the named "
                    "parameters and buffers) and model.json (the network's shape, the "
                    "checkpoint's config, the tensors' shapes), in the node's artifacts")
        .optional_input("model", "Model", Port::kValue, "the model (else the source param)")
        .output("directory", "String", Port::kValue, "the folder holding the two files")
        .param("source", &ExportOptions::source,
               "without the model input: a model.pt, a run directory's NODE folder or a cache "
               "entry")
        .uncacheable()
        .version(1);
  }

  void process(Context& ctx) override {
    const auto opt = ctx.options<ExportOptions>();
    std::filesystem::path checkpoint;
    if (ctx.has_input("model")) {
      checkpoint = ctx.in<common::Model>("model").path;
    } else if (!opt.source.empty()) {
      checkpoint = find_checkpoint(opt.source);
    } else {
      throw Error("learning.ExportModel needs its model input or the source param");
    }
    const auto dir = ctx.artifacts_dir();
    export_model(checkpoint, dir);
    ctx.out<std::string>("directory", dir.string());
  }
};

}  // namespace

void register_export_nodes(Registrar& r) { r.add_node<ExportModel>(); }

}  // namespace cmpflow::learning
