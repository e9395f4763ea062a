// cmpflow cache ls | du | prune: what they print (main.cpp parses the options).
#include "cache_command.hpp"

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <utility>

namespace cmpflow::cli {
namespace fs = std::filesystem;

namespace {

std::string entry_line(const CacheEntryInfo& e) {
  char line[512];
  std::snprintf(line, sizeof line, "%-12s  %-20s %-28s %10s  %-20s  %s",
                e.key.substr(0, 12).c_str(), e.node.c_str(), e.type.c_str(),
                format_size(e.bytes).c_str(), format_utc(e.created).c_str(),
                format_utc(e.last_use).c_str());
  return line;
}

}  // namespace

int cache_ls(const fs::path& dir) {
  const CacheListing l = list_cache(dir);
  if (l.entries.empty()) {
    std::cout << "cache " << dir.string() << " is empty\n";
    return 0;
  }
  char line[512];
  std::snprintf(line, sizeof line, "%-12s  %-20s %-28s %10s  %-20s  %s", "KEY", "NODE", "TYPE",
                "SIZE", "CREATED", "LAST USED");
  std::cout << line << "\n";
  for (const auto& e : l.entries) std::cout << entry_line(e) << "\n";
  return 0;
}

int cache_du(const fs::path& dir) {
  const CacheListing l = list_cache(dir);
  std::cout << "cache " << dir.string() << ": " << l.entries.size()
            << (l.entries.size() == 1 ? " entry, " : " entries, ") << format_size(l.bytes())
            << "\n";
  std::map<std::string, std::pair<std::size_t, std::uint64_t>> by_type;
  for (const auto& e : l.entries) {
    ++by_type[e.type].first;
    by_type[e.type].second += e.bytes;
  }
  for (const auto& [type, n] : by_type) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-28s %6zu  %10s", type.c_str(), n.first,
                  format_size(n.second).c_str());
    std::cout << line << "\n";
  }
  if (l.temps > 0) {
    std::cout << "temporaries (writes under way, or left by killed runs): " << l.temps << ", "
              << format_size(l.temp_bytes) << "\n";
  }
  return 0;
}

int cache_prune(const fs::path& dir, const PruneOptions& o) {
  const PruneReport r = prune_cache(dir, o);
  std::uint64_t freed = 0;
  for (const auto& e : r.removed) {
    std::cout << (o.dry_run ? "would remove  " : "removed  ") << entry_line(e) << "\n";
    freed += e.bytes;
  }
  for (const auto& e : r.in_use) {
    std::cout << "in use, kept  " << entry_line(e) << "\n";
  }
  std::cout << (o.dry_run ? "would remove " : "removed ") << r.removed.size()
            << (r.removed.size() == 1 ? " entry (" : " entries (") << format_size(freed) << "); "
            << r.entries_left << (r.entries_left == 1 ? " entry (" : " entries (")
            << format_size(r.bytes_left) << ") " << (o.dry_run ? "would remain" : "remain") << "\n";
  return 0;
}

}  // namespace cmpflow::cli
