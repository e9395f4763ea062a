#include "cmpflow/cache_admin.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>

#include "cache.hpp"
#include "cmpflow/error.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

namespace {

std::uint64_t tree_bytes(const fs::path& dir, std::error_code& ec) {
  std::uint64_t n = 0;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    std::error_code fec;
    if (it->is_regular_file(fec)) n += it->file_size(fec);
  }
  return n;
}

bool is_key_prefix(const std::string& name) {
  return name.size() == 2 && std::isxdigit(static_cast<unsigned char>(name[0])) &&
         std::isxdigit(static_cast<unsigned char>(name[1]));
}

CacheEntryInfo read_info(const fs::path& dir) {
  CacheEntryInfo e;
  e.key = dir.filename().string();
  e.dir = dir;
  e.node = e.type = "?";
  try {
    const YAML::Node meta = YAML::LoadFile((dir / "meta.yaml").string());
    if (meta.IsMap() && meta["node"]) e.node = meta["node"].as<std::string>();
    if (meta.IsMap() && meta["type"]) e.type = meta["type"].as<std::string>();
  } catch (const YAML::Exception&) {
  }
  std::error_code ec;
  e.bytes = tree_bytes(dir, ec);
  e.created = cache::created_time(dir);
  e.last_use = cache::last_use_time(dir);
  return e;
}

}  // namespace

std::uint64_t CacheListing::bytes() const {
  std::uint64_t n = 0;
  for (const auto& e : entries) n += e.bytes;
  return n;
}

CacheListing list_cache(const fs::path& cache_dir) {
  CacheListing out;
  std::error_code ec;
  if (!fs::exists(cache_dir, ec)) return out;
  if (!fs::is_directory(cache_dir, ec)) {
    throw Error("cache " + cache_dir.string() + " is a file, not a directory");
  }
  for (const auto& prefix : fs::directory_iterator(cache_dir, ec)) {
    const std::string name = prefix.path().filename().string();
    std::error_code dec;
    if (name == "tmp") {
      for (const auto& t : fs::directory_iterator(prefix.path(), dec)) {
        std::error_code tec;
        ++out.temps;
        out.temp_bytes += t.is_directory(tec) ? tree_bytes(t.path(), tec) : t.file_size(tec);
      }
      continue;
    }
    if (!is_key_prefix(name) || !prefix.is_directory(dec)) continue;
    for (const auto& entry : fs::directory_iterator(prefix.path(), dec)) {
      std::error_code eec;
      if (!entry.is_directory(eec) || !fs::exists(entry.path() / "meta.yaml", eec)) continue;
      out.entries.push_back(read_info(entry.path()));
    }
  }
  std::sort(out.entries.begin(), out.entries.end(), [](const auto& a, const auto& b) {
    return a.last_use != b.last_use ? a.last_use < b.last_use : a.key < b.key;
  });
  return out;
}

std::set<std::string> run_cache_keys(const fs::path& run_dir) {
  const fs::path manifest = run_dir / "manifest.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) {
    throw Error(run_dir.string() + " is not a run directory (it has no manifest.yaml)");
  }
  std::set<std::string> keys;
  try {
    const YAML::Node m = YAML::LoadFile(manifest.string());
    if (!m.IsMap()) throw Error(manifest.string() + " is not a run manifest (not a map)");
    if (const YAML::Node nodes = m["nodes"]; nodes && nodes.IsMap()) {
      for (const auto& n : nodes) {
        if (n.second.IsMap() && n.second["key"]) keys.insert(n.second["key"].as<std::string>());
      }
    }
  } catch (const YAML::Exception& e) {
    throw Error(manifest.string() + " is unreadable (" + e.msg + ")");
  }
  return keys;
}

PruneReport prune_cache(const fs::path& cache_dir, const PruneOptions& o) {
  if (!o.dry_run) cache::clean_stale_temps(cache_dir);
  CacheListing listing = list_cache(cache_dir);
  std::uint64_t total = listing.bytes();
  PruneReport r;
  for (const CacheEntryInfo& e : listing.entries) {  // least recently used first
    if (o.keep.count(e.key)) continue;
    const bool unused = o.older_than && e.last_use < o.now - *o.older_than;
    const bool over = o.max_bytes && total > *o.max_bytes;
    if (!unused && !over) continue;
    switch (cache::remove_entry(cache_dir, e.dir, o.dry_run)) {
      case cache::Removal::kRemoved:
        r.removed.push_back(e);
        total -= e.bytes;
        break;
      case cache::Removal::kInUse:
        r.in_use.push_back(e);
        break;
      case cache::Removal::kGone:  // another prune removed it meanwhile
        total -= e.bytes;
        break;
    }
  }
  r.bytes_left = total;
  r.entries_left = listing.entries.size() - r.removed.size();
  return r;
}

std::optional<std::chrono::seconds> parse_duration(std::string_view text) {
  if (text.empty()) return std::nullopt;
  std::int64_t total = 0;
  std::size_t i = 0;
  while (i < text.size()) {
    std::int64_t n = 0;
    const std::size_t start = i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      if (n > std::numeric_limits<std::int64_t>::max() / 10 / 604800) return std::nullopt;
      n = n * 10 + (text[i++] - '0');
    }
    if (i == start || i == text.size()) return std::nullopt;  // a number, then its unit
    std::int64_t unit = 0;
    switch (text[i++]) {
      case 's':
        unit = 1;
        break;
      case 'm':
        unit = 60;
        break;
      case 'h':
        unit = 3600;
        break;
      case 'd':
        unit = 86400;
        break;
      case 'w':
        unit = 604800;
        break;
      default:
        return std::nullopt;
    }
    if (total > std::numeric_limits<std::int64_t>::max() - n * unit) return std::nullopt;
    total += n * unit;
  }
  return std::chrono::seconds(total);
}

std::optional<std::uint64_t> parse_size(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.')) {
    ++i;
  }
  const std::string number(text.substr(0, i));
  if (number.empty() || number.front() == '.' || number.back() == '.' ||
      std::count(number.begin(), number.end(), '.') > 1) {
    return std::nullopt;
  }
  std::string unit(text.substr(i));
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1;
  if (!unit.empty() && unit != "B") {
    const std::string letters = "KMGT";
    const auto p = letters.find(unit[0]);
    const std::string rest = unit.substr(1);
    if (p == std::string::npos || !(rest.empty() || rest == "B" || rest == "IB")) {
      return std::nullopt;
    }
    scale = std::pow(1024.0, static_cast<double>(p + 1));
  }
  const double bytes = std::stod(number) * scale;
  if (!std::isfinite(bytes) || bytes >= 18446744073709551615.0) return std::nullopt;
  return static_cast<std::uint64_t>(bytes);
}

std::string format_size(std::uint64_t bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  const char* units[] = {"KiB", "MiB", "GiB", "TiB", "PiB"};
  double x = static_cast<double>(bytes) / 1024;
  int u = 0;
  while (x >= 1024 && u < 4) {
    x /= 1024;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %s", x, units[u]);
  return buf;
}

std::string format_utc(std::chrono::system_clock::time_point t) {
  const std::time_t secs = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%SZ", &tm);
  return buf;
}

}  // namespace cmpflow
