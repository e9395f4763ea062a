// Models Python reads: a checkpoint exported as <dir>/model.pt, a pickled dict of the module's
// named parameters and buffers (torch::pickle_save; Python: torch.load), and <dir>/model.json, the
// network's shape, the checkpoint's whole config map (basis, space, grasp heights, ...) and the
// tensors' shapes. Made on demand from an existing checkpoint (learning.ExportModel, `cmpflow
// export model`): training and its cache keys are untouched. python/cmpflow/models.py reads it.
#pragma once

#include <filesystem>

namespace cmpflow::learning {

inline constexpr const char* kModelExportFormat = "cmpflow-model-export";
inline constexpr int kModelExportVersion = 1;

struct ModelExport {
  std::filesystem::path tensors, config;
};

// The checkpoint a source names: a checkpoint file, a folder holding model.pt (a run directory's
// RUN_DIR/NODE), or a cache entry (its out_<i>.files/model.pt). Throws Error saying what it found.
std::filesystem::path find_checkpoint(const std::filesystem::path& source);

// Loads and checks the checkpoint (load_checkpoint's errors) and writes the two files into
// out_dir (created; each written atomically). Throws Error naming what failed.
ModelExport export_model(const std::filesystem::path& checkpoint,
                         const std::filesystem::path& out_dir);

}  // namespace cmpflow::learning
