// The content-addressed output cache (internal to the framework). An entry is a directory
// <cache>/<key[0:2]>/<key>/ holding meta.yaml and one archive per output; it is written under
// <cache>/tmp/ and renamed into place, so an entry either exists whole or not at all.
#pragma once

#include <filesystem>
#include <string>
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
// (--rerun: it may be corrupt). Throws Error when a value cannot be written.
void write_entry(const std::filesystem::path& cache_dir, const std::string& key,
                 const std::string& node_id, const Contract& contract, std::int64_t ticks,
                 const std::vector<Output>& outputs, bool replace);

// Reads an entry back, after checking its meta.yaml and every file's digest (a mismatch is an
// Error naming the entry, the node and `--rerun`); `outputs[i].port` must be set from the
// contract. Returns the tick count.
std::int64_t read_entry(const std::filesystem::path& cache_dir, const std::string& key,
                        const Registry& registry, const std::string& node_id,
                        std::vector<Output>& outputs);

// Removes temp directories left by processes that were killed mid-write.
void clean_stale_temps(const std::filesystem::path& cache_dir);

}  // namespace cmpflow::cache
