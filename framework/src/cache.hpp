// The content-addressed output cache (internal to the framework). An entry is a directory
// <cache>/<key[0:2]>/<key>/ holding meta.yaml and one archive per output; it is written under
// <cache>/tmp/ and renamed into place, so an entry either exists whole or not at all.
//
// Concurrency: a run takes a shared lock (flock) on the meta.yaml of every entry it will restore,
// from its plan to its end; prune takes the exclusive lock without waiting, renames the entry
// out of place, then deletes it. So an entry a run decided to restore cannot vanish under it, and
// an entry being removed is a cache miss. Each restore records its time in the entry's
// `last_use` file (written atomically, outside the digests meta.yaml records): prune's LRU order.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/contract.hpp"
#include "cmpflow/registry.hpp"
#include "cmpflow/value.hpp"

namespace cmpflow::cache {

struct Output {
  const Port* port = nullptr;
  Value value;                 // value port
  std::vector<Value> packets;  // stream port
};

std::filesystem::path entry_dir(const std::filesystem::path& cache_dir, const std::string& key);
bool has_entry(const std::filesystem::path& cache_dir, const std::string& key);

// Writes an entry atomically and durably, with the SHA-256 of each of its files. An entry of the
// same key that exists already is kept (another run wrote the same outputs), unless `replace`
// (--rerun: it may be corrupt). `made_on` (the instruction set, the plugins' library versions)
// goes into meta.yaml. Throws Error when a value cannot be written.
void write_entry(const std::filesystem::path& cache_dir, const std::string& key,
                 const std::string& node_id, const Contract& contract, std::int64_t ticks,
                 const std::vector<Output>& outputs, bool replace,
                 const std::vector<std::pair<std::string, std::string>>& made_on = {});

// The instruction set an entry was made on ("" when it does not say: an older entry).
std::string made_on_instruction_set(const std::filesystem::path& entry);

// Reads an entry back, after checking its meta.yaml and every file's digest (a mismatch is an
// Error naming the entry, the node and `--rerun`); `outputs[i].port` must be set from the
// contract. Returns the tick count.
std::int64_t read_entry(const std::filesystem::path& cache_dir, const std::string& key,
                        const Registry& registry, const std::string& node_id,
                        std::vector<Output>& outputs);

// A shared lock on an entry's meta.yaml: while a run holds it, prune leaves the entry alone.
// An unguarded lease says the entry exists but no descriptor was left to lock it with (EMFILE):
// it is restored as it would be without locks rather than run again.
class Lease {
 public:
  Lease() = default;
  explicit Lease(int fd) : fd_(fd) {}
  static Lease unguarded() { return Lease(kUnguarded); }
  Lease(Lease&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Lease& operator=(Lease&& o) noexcept;
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  ~Lease();
  explicit operator bool() const { return fd_ != -1; }

 private:
  static constexpr int kUnguarded = -2;
  int fd_ = -1;
};

// The lease on the entry of `key`; an empty one when there is no such entry or it is being
// removed (both a cache miss).
Lease lease_entry(const std::filesystem::path& cache_dir, const std::string& key);

enum class Removal { kRemoved, kInUse, kGone };
// Removes the entry in directory `entry` unless a run holds a lease on it: exclusive lock,
// rename into <cache>/tmp/ (the entry is gone for everyone at once), then delete. With
// `dry_run`, only says what it would do.
Removal remove_entry(const std::filesystem::path& cache_dir, const std::filesystem::path& entry,
                     bool dry_run = false);

using Clock = std::chrono::system_clock;
// When the entry was written (meta.yaml's `created`; else meta.yaml's mtime) and last restored
// (its `last_use` file; else when it was written).
Clock::time_point created_time(const std::filesystem::path& entry);
Clock::time_point last_use_time(const std::filesystem::path& entry);
// UTC, ISO 8601 with microseconds: "2025-01-31T12:00:00.000000Z" (the format of `last_use`).
std::string format_time(Clock::time_point t);
std::optional<Clock::time_point> parse_time(const std::string& text);

// A fresh path <cache>/tmp/<label>.<machine>.<pid>.<n> for this process; `label` has no dots.
std::filesystem::path temp_path(const std::filesystem::path& cache_dir, const std::string& label);
// This machine as temp names spell it: the host name (letters, digits, '-') and the PID
// namespace, so a pid is only judged where it means something.
const std::string& machine_tag();

// Removes what killed writers left in <cache>/tmp/: at once when the writer was a process of
// this machine that is no longer alive, after an hour for other machines' (or unnamed) temps.
void clean_stale_temps(const std::filesystem::path& cache_dir);

}  // namespace cmpflow::cache
