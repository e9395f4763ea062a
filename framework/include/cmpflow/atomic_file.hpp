// Files the project writes go through one atomic writer: the content goes to a temporary file
// beside the target (same directory, same extension, so format-by-extension writers such as
// cv::imwrite still work), which is renamed over the target. A reader sees the old file or the
// new one, never a part; a writer that fails or is killed leaves no target and, once
// clean_atomic_temps() has run, no temporary either.
//
//   cmpflow::write_file_atomic(dir / "table.csv", text);
//   cmpflow::write_atomic(dir / "model.pt", [&](const fs::path& tmp) { torch::save(m, tmp); });
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace cmpflow {

enum class Durability {
  kRename,  // temp + rename: atomic against readers and crashes of this process
  kSync,    // also fsync the file and its directory: survives a power loss (cache, manifest)
};

// Writes `content` to `path` atomically. Throws cmpflow::Error naming the file on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view content,
                       Durability durability = Durability::kRename);

// For writers that produce the file themselves (HDF5, torch::save, cv::imwrite): `write` gets
// the temporary path to write; when it returns, the file is renamed onto `path`. When `write`
// throws, the temporary is removed and the exception goes on.
void write_atomic(const std::filesystem::path& path,
                  const std::function<void(const std::filesystem::path& tmp)>& write,
                  Durability durability = Durability::kRename);

// Why a write into `dir` may have failed, for error messages: "the disk holding DIR is full",
// "a file reached this process's file-size limit of N bytes (ulimit -f)", or "" when neither
// holds (then the caller's own words stand). Reads the file system and the process's limits;
// errno is not trusted (libraries that failed may have overwritten it).
std::string write_failure_cause(const std::filesystem::path& dir);

// fsync of one file or directory (for writers of whole directories, such as cache entries).
void sync_path(const std::filesystem::path& path);

// The temporary name write_atomic uses for `path` (".<stem>.tmp-<pid>-<n><ext>" beside it).
std::filesystem::path atomic_temp_path(const std::filesystem::path& path);
// True for names of that form.
bool is_atomic_temp(const std::filesystem::path& path);

}  // namespace cmpflow
