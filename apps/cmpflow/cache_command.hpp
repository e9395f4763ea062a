// The output cache's administration commands (`cmpflow cache ls|du|prune`): listing, sizes and
// pruning, printed for a person. Each returns the command's exit code (0).
#pragma once

#include <filesystem>

#include "cmpflow/cache_admin.hpp"

namespace cmpflow::cli {

int cache_ls(const std::filesystem::path& dir);
int cache_du(const std::filesystem::path& dir);
// Removes (or, with o.dry_run, lists) what `o` selects, then prints what went and what is left.
int cache_prune(const std::filesystem::path& dir, const PruneOptions& o);

}  // namespace cmpflow::cli
