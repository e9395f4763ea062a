// The commit a graph's checkout is at, for the run's manifest (internal): read from the
// repository's files (HEAD, its loose ref or packed-refs; a worktree's `.git` file and its
// `commondir`), not by running git, so no path is handed to a shell and no process is started.
#pragma once

#include <filesystem>
#include <string>

namespace cmpflow::detail {

// The commit (40 or 64 hex digits) of the repository that holds `dir` (searched upwards), or "" when there is
// none or it cannot be read (an unborn branch, a malformed file, an unsupported ref storage).
std::string git_revision_of(const std::filesystem::path& dir);

}  // namespace cmpflow::detail
