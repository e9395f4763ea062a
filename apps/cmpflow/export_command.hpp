// `cmpflow export KIND SOURCE --out DIR [--format F]`: runs the exporter a plugin provides for
// KIND — the node type named <plugin>.Export<Kind> (learning.ExportModel, common.ExportDataset),
// with its `source` param (and `format`, when given) — and moves the files it wrote into its
// artifacts to DIR. The CLI knows no model or dataset: it resolves RUN_DIR/NODE to the node's
// folder or its cache entry and leaves the rest to the plugin.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cmpflow/registry.hpp"

namespace cmpflow::cli {

struct ExportRequest {
  std::string kind;    // "model", "dataset"
  std::string source;  // a file, RUN_DIR/NODE or a cache entry
  std::string format;  // "" unless --format
  std::filesystem::path out;
  std::vector<std::filesystem::path> cache_dirs;  // where RUN_DIR/NODE's entry may be
};

// Throws cmpflow::Error (exit 1) naming what is wrong; a usage problem is reported as
// UsageProblem (exit 2).
struct UsageProblem : Error {
  using Error::Error;
};
int export_command(const ExportRequest& request, const Registry& registry);

}  // namespace cmpflow::cli
