// Managing the output cache from outside a run (`cmpflow cache ls | du | prune`): what it holds,
// how big it is, and removing entries least recently used first. The last use is the time the
// cache itself records on every restore (an entry's `last_use` file), not the file system's atime.
// Safe while other runs restore or write: an entry a run restores is never removed under it.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace cmpflow {

struct CacheEntryInfo {
  std::string key, node, type;  // node id and type of the run that wrote it ("?" if unreadable)
  std::uint64_t bytes = 0;
  std::chrono::system_clock::time_point created, last_use;
  std::filesystem::path dir;
};

struct CacheListing {
  std::vector<CacheEntryInfo> entries;  // least recently used first: the order prune removes
  std::size_t temps = 0;                // in <cache>/tmp/: writes under way or left by kills
  std::uint64_t temp_bytes = 0;
  std::uint64_t bytes() const;
};

// Every entry of the cache at `cache_dir` (none when it does not exist). Throws Error when
// `cache_dir` is not a directory.
CacheListing list_cache(const std::filesystem::path& cache_dir);

// The cache keys a run used (restored, produced, or found cached), from its manifest.yaml.
// Throws Error naming the directory when it holds no readable manifest.
std::set<std::string> run_cache_keys(const std::filesystem::path& run_dir);

struct PruneOptions {
  std::optional<std::chrono::seconds> older_than;  // remove entries not used for this long
  std::optional<std::uint64_t> max_bytes;          // then remove LRU until the total fits
  std::set<std::string> keep;                      // keys never removed (--keep-run)
  bool dry_run = false;
  std::chrono::system_clock::time_point now = std::chrono::system_clock::now();
};

struct PruneReport {
  std::vector<CacheEntryInfo> removed;  // (or that would be, with dry_run)
  std::vector<CacheEntryInfo> in_use;   // chosen, but a running restore holds it: left
  std::size_t entries_left = 0;
  std::uint64_t bytes_left = 0;
};

// Removes the entries `options` select; also the temporaries of dead writers.
PruneReport prune_cache(const std::filesystem::path& cache_dir, const PruneOptions& options);

// "7d", "12h", "30m", "45s", "2w", or sums such as "1d12h"; nullopt when it does not parse.
std::optional<std::chrono::seconds> parse_duration(std::string_view text);
// "500M", "2G", "1.5G", "800K", "123" (bytes); K, M, G, T are powers of 1024 and may be
// followed by "B" or "iB"; nullopt when it does not parse.
std::optional<std::uint64_t> parse_size(std::string_view text);
// "1.2 GiB", "312 B".
std::string format_size(std::uint64_t bytes);
// "2025-01-31 12:00:00Z".
std::string format_utc(std::chrono::system_clock::time_point t);

}  // namespace cmpflow
