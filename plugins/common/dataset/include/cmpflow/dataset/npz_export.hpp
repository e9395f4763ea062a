// A dataset file as NumPy arrays for tools that do not read HDF5 (`cmpflow export dataset FILE
// --format npz`, the common.ExportDataset node): DIR/<split>.npz per split with the split's
// arrays under their dataset names and dtypes (docs/datasets.md) -- images (once per
// demonstration), masks, tasks, phase, trajectories, goals, bboxes, weights_position and
// weights_force (when present), scenes_objects, scenes_object_start, scenes_seed,
// scenes_rejected -- the arrays of python -m cmpflow.export_dataset, stored (not compressed);
// and DIR/dataset.json (format, source, splits with counts, arrays and weight bases).
#pragma once

#include <filesystem>
#include <vector>

namespace cmpflow::common {

// Reads and checks the whole file first (open_dataset, read_dataset: a bad file is their Error),
// then writes each file atomically into out_dir (created); returns the paths, dataset.json last.
std::vector<std::filesystem::path> export_npz(const std::filesystem::path& dataset,
                                              const std::filesystem::path& out_dir);

}  // namespace cmpflow::common
