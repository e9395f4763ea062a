#include "cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>

#include "cmpflow/archive.hpp"
#include "cmpflow/atomic_file.hpp"
#include "cmpflow/executor.hpp"
#include "cmpflow/hash.hpp"
#include "cmpflow/node.hpp"

namespace cmpflow::cache {
namespace fs = std::filesystem;

namespace {
// 2: meta.yaml records the SHA-256 of every file of the entry, verified on restore.
constexpr int kEntryFormat = 2;

fs::path files_dir(const fs::path& entry, std::size_t i, std::int64_t tick) {
  fs::path d = entry / ("out_" + std::to_string(i) + ".files");
  return tick < 0 ? d : d / std::to_string(tick);
}

// Files of an entry that its digests leave out: meta.yaml (which holds them) and the last-use
// record, which restores rewrite (with its atomic writer's temporaries).
bool undigested(const fs::path& dir, const fs::path& file) {
  if (file.parent_path() != dir) return false;
  const fs::path name = file.filename();
  return name == "meta.yaml" || name == "last_use" || is_atomic_temp(name);
}

// "<size> <SHA-256>" of every regular file under `dir` but the undigested ones, by path relative
// to it, sorted.
std::vector<std::pair<std::string, std::string>> file_digests(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> v;
  for (const auto& f : fs::recursive_directory_iterator(dir)) {
    if (!f.is_regular_file() || undigested(dir, f.path())) continue;
    v.emplace_back(fs::relative(f.path(), dir).generic_string(),
                   std::to_string(f.file_size()) + " " + sha256_file(f.path()));
  }
  std::sort(v.begin(), v.end());
  return v;
}

void save_value(const Value& v, const TypeInfo& t, std::ostream& out, const fs::path& dir) {
  OutArchive a(out, dir);
  t.save(v.raw(), a);
}
}  // namespace

fs::path entry_dir(const fs::path& cache_dir, const std::string& key) {
  return cache_dir / key.substr(0, 2) / key;
}

bool has_entry(const fs::path& cache_dir, const std::string& key) {
  std::error_code ec;
  return fs::exists(entry_dir(cache_dir, key) / "meta.yaml", ec);
}

void write_entry(const fs::path& cache_dir, const std::string& key, const std::string& node_id,
                 const Contract& contract, std::int64_t ticks, const std::vector<Output>& outputs,
                 bool replace,
                 const std::vector<std::pair<std::string, std::string>>& made_on) {
  const fs::path tmp = temp_path(cache_dir, key);
  fs::create_directories(tmp);
  try {
    YAML::Emitter meta;
    meta << YAML::BeginMap << YAML::Key << "format" << YAML::Value << kEntryFormat;
    meta << YAML::Key << "node" << YAML::Value << node_id;
    meta << YAML::Key << "type" << YAML::Value << contract.type();
    meta << YAML::Key << "version" << YAML::Value << contract.node_version();
    meta << YAML::Key << "ticks" << YAML::Value << ticks;
    const std::string now = format_time(Clock::now());
    meta << YAML::Key << "created" << YAML::Value << now;
    if (!made_on.empty()) {
      meta << YAML::Key << "made_on" << YAML::Value << YAML::BeginMap;
      for (const auto& [k, v] : made_on) meta << YAML::Key << k << YAML::Value << v;
      meta << YAML::EndMap;
    }
    meta << YAML::Key << "outputs" << YAML::Value << YAML::BeginSeq;
    for (std::size_t i = 0; i < outputs.size(); ++i) {
      const Output& o = outputs[i];
      meta << YAML::Flow << YAML::BeginSeq << o.port->name << o.port->type << YAML::EndSeq;
      std::ofstream out(tmp / ("out_" + std::to_string(i) + ".bin"), std::ios::binary);
      if (o.port->kind == Port::kValue) {
        save_value(o.value, *o.value.type(), out, files_dir(tmp, i, -1));
      } else {
        const std::uint64_t n = o.packets.size();
        out.write(reinterpret_cast<const char*>(&n), sizeof n);
        for (std::size_t t = 0; t < o.packets.size(); ++t) {
          save_value(o.packets[t], *o.packets[t].type(), out,
                     files_dir(tmp, i, static_cast<std::int64_t>(t)));
        }
      }
      out.close();
      if (!out) throw Error("cannot write cache entry for node '" + node_id + "' (disk full?)");
    }
    meta << YAML::EndSeq;
    // The content of every file, so that a restore notices a file edited or cut short.
    meta << YAML::Key << "files" << YAML::Value << YAML::BeginMap;
    for (const auto& [rel, digest] : file_digests(tmp)) {
      meta << YAML::Key << rel << YAML::Value << digest;
    }
    meta << YAML::EndMap << YAML::EndMap;
    write_file_atomic(tmp / "meta.yaml", std::string(meta.c_str()) + "\n");
    write_file_atomic(tmp / "last_use", now + "\n");
    // Durable before visible: every file and the directory reach the disk, then the rename.
    for (const auto& f : fs::recursive_directory_iterator(tmp)) {
      if (f.is_regular_file()) sync_path(f.path());
    }
    sync_path(tmp);
    const fs::path dest = entry_dir(cache_dir, key);
    fs::create_directories(dest.parent_path());
    std::error_code ec;
    if (replace && fs::exists(dest, ec)) {  // --rerun: the old entry goes (it may be corrupt)
      const fs::path old = temp_path(cache_dir, "old-" + key);
      fs::rename(dest, old, ec);
      fs::remove_all(old, ec);
    }
    fs::rename(tmp, dest, ec);  // the commit point
    if (!ec) sync_path(dest.parent_path());
    if (ec) fs::remove_all(tmp);  // another run stored the same key first: keep theirs
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
}

namespace {

// meta.yaml of an entry, checked: its format, a tick count of -1 or more, and every file's digest.
std::int64_t check_entry(const fs::path& dir, const std::string& node_id) {
  const std::string what = "cache entry " + dir.string() + " of node '" + node_id + "'";
  const std::string fix = "; rebuild it with --rerun " + node_id;
  const fs::path meta_file = dir / "meta.yaml";
  YAML::Node meta;
  std::int64_t ticks = 0;
  try {
    meta = YAML::LoadFile(meta_file.string());
    if (!meta.IsMap() || !meta["format"] || meta["format"].as<int>() != kEntryFormat) {
      throw Error(what + " has another format (written by another cmpflow)" + fix);
    }
    ticks = meta["ticks"].as<std::int64_t>();
  } catch (const YAML::Exception& e) {
    throw Error(what + ": " + meta_file.string() + " is unreadable (" + e.msg + ")" + fix);
  }
  if (ticks < -1) {
    throw Error(what + ": " + meta_file.string() + " says " + std::to_string(ticks) +
                " ticks" + fix);
  }
  std::vector<std::pair<std::string, std::string>> recorded;
  try {
    for (const auto& f : meta["files"]) {
      recorded.emplace_back(f.first.as<std::string>(), f.second.as<std::string>());
    }
  } catch (const YAML::Exception& e) {
    throw Error(what + ": its list of files is unreadable (" + e.msg + ")" + fix);
  }
  std::sort(recorded.begin(), recorded.end());
  const auto actual = file_digests(dir);
  if (actual != recorded) {
    std::string first;  // the first file that differs, for the message
    for (const auto& [rel, digest] : recorded) {
      const std::string& name = rel;  // clang 14 cannot capture a structured binding
      const auto it = std::find_if(actual.begin(), actual.end(),
                                   [&](const auto& a) { return a.first == name; });
      const auto size_of = [](const std::string& d) { return std::strtoull(d.c_str(), nullptr, 10); };
      if (it == actual.end()) {
        first = rel + " is missing";
      } else if (size_of(it->second) < size_of(digest)) {
        first = rel + " is truncated (" + std::to_string(size_of(it->second)) + " of " +
                std::to_string(size_of(digest)) + " bytes)";
      } else if (it->second != digest) {
        first = rel + " changed since it was written";
      }
      if (!first.empty()) break;
    }
    if (first.empty()) first = "it holds files it did not record";
    throw Error(what + " is corrupt (" + first + ")" + fix);
  }
  return ticks;
}

// The restore's time, for prune's LRU order. Best effort: a restore does not fail for it.
void record_use(const fs::path& dir) {
  try {
    write_file_atomic(dir / "last_use", format_time(Clock::now()) + "\n");
  } catch (const std::exception&) {
  }
}

}  // namespace

std::int64_t read_entry(const fs::path& cache_dir, const std::string& key, const Registry& registry,
                        const std::string& node_id, std::vector<Output>& outputs) {
  const fs::path dir = entry_dir(cache_dir, key);
  const std::string what = dir.string();
  const std::int64_t ticks = check_entry(dir, node_id);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    Output& o = outputs[i];
    const TypeInfo& t = registry.type(o.port->type);
    if (!t.serializable()) throw Error("type " + t.name + " cannot be restored from the cache");
    std::ifstream in(dir / ("out_" + std::to_string(i) + ".bin"), std::ios::binary);
    if (!in) throw Error("cache entry " + what + " lacks output " + o.port->name);
    if (o.port->kind == Port::kValue) {
      InArchive a(in, files_dir(dir, i, -1), what);
      o.value = Value::from_shared(t.load(a), t);
    } else {
      std::uint64_t n = 0;
      in.read(reinterpret_cast<char*>(&n), sizeof n);
      if (!in || n != static_cast<std::uint64_t>(std::max<std::int64_t>(ticks, 0))) {
        throw Error("cache entry " + what + " is truncated; delete it or use --rerun");
      }
      o.packets.clear();
      for (std::uint64_t k = 0; k < n; ++k) {
        InArchive a(in, files_dir(dir, i, static_cast<std::int64_t>(k)), what);
        o.packets.push_back(Value::from_shared(t.load(a), t));
      }
    }
  }
  record_use(dir);
  return ticks;
}

Lease& Lease::operator=(Lease&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);  // (kUnguarded holds nothing)
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

Lease::~Lease() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the lock
}

namespace {

// meta.yaml of `entry` opened and locked (LOCK_SH or LOCK_EX, never waiting), and still the one
// at that path once locked (a prune may have moved the entry away between the open and the
// lock); -1 otherwise (with the open's errno in `open_error`, 0 when the open succeeded).
int lock_meta(const fs::path& entry, int operation, int* open_error = nullptr) {
  const fs::path meta = entry / "meta.yaml";
  const int fd = ::open(meta.c_str(), O_RDONLY | O_CLOEXEC);
  if (open_error) *open_error = fd < 0 ? errno : 0;
  if (fd < 0) return -1;
  struct stat held = {};
  struct stat now = {};
  if (::flock(fd, operation | LOCK_NB) != 0 || ::fstat(fd, &held) != 0 ||
      ::stat(meta.c_str(), &now) != 0 || held.st_dev != now.st_dev || held.st_ino != now.st_ino) {
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

Lease lease_entry(const fs::path& cache_dir, const std::string& key) {
  int open_error = 0;
  const int fd = lock_meta(entry_dir(cache_dir, key), LOCK_SH, &open_error);
  if (fd >= 0) return Lease(fd);
  if ((open_error == EMFILE || open_error == ENFILE) && has_entry(cache_dir, key)) {
    return Lease::unguarded();
  }
  return {};
}

Removal remove_entry(const fs::path& cache_dir, const fs::path& entry, bool dry_run) {
  std::error_code ec;
  if (!fs::exists(entry / "meta.yaml", ec)) {
    // Not an entry (a write interrupted before meta.yaml cannot be here: entries are renamed
    // into place whole); remove what is there, if anything.
    if (!fs::exists(entry, ec)) return Removal::kGone;
    if (dry_run) return Removal::kRemoved;
    const fs::path trash = temp_path(cache_dir, "pruned");
    fs::create_directories(trash.parent_path(), ec);
    if (fs::rename(entry, trash, ec); ec) return Removal::kGone;
    fs::remove_all(trash, ec);
    return Removal::kRemoved;
  }
  const int fd = lock_meta(entry, LOCK_EX);
  if (fd < 0) return fs::exists(entry / "meta.yaml", ec) ? Removal::kInUse : Removal::kGone;
  if (dry_run) {
    ::close(fd);
    return Removal::kRemoved;
  }
  const fs::path trash = temp_path(cache_dir, "pruned");
  fs::create_directories(trash.parent_path(), ec);
  fs::rename(entry, trash, ec);  // the commit point: the key is a miss from here on
  ::close(fd);
  if (ec) return Removal::kGone;
  fs::remove_all(trash, ec);  // a prune killed here leaves a temp of a dead process
  return Removal::kRemoved;
}

std::string format_time(Clock::time_point t) {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch());
  const std::time_t secs =
      static_cast<std::time_t>(std::chrono::floor<std::chrono::seconds>(us).count());
  const int micros = static_cast<int>(us.count() - std::int64_t{secs} * 1000000) % 1000000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, micros);
  return buf;
}

std::optional<Clock::time_point> parse_time(const std::string& text) {
  std::tm tm{};
  long micros = 0;
  int used = 0;
  if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%6ldZ%n", &tm.tm_year, &tm.tm_mon,
                  &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &micros, &used) != 7 ||
      used == 0) {
    return std::nullopt;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const std::time_t secs = timegm(&tm);
  if (secs == static_cast<std::time_t>(-1)) return std::nullopt;
  return Clock::time_point(std::chrono::duration_cast<Clock::duration>(
      std::chrono::seconds(secs) + std::chrono::microseconds(micros)));
}

namespace {

Clock::time_point mtime(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  if (ec) return {};
  return std::chrono::time_point_cast<Clock::duration>(std::chrono::file_clock::to_sys(t));
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

std::string made_on_instruction_set(const fs::path& entry) {
  try {
    const YAML::Node meta = YAML::LoadFile((entry / "meta.yaml").string());
    if (meta.IsMap() && meta["made_on"] && meta["made_on"]["instruction_set"]) {
      return meta["made_on"]["instruction_set"].as<std::string>();
    }
  } catch (const YAML::Exception&) {
  }
  return "";
}

Clock::time_point created_time(const fs::path& entry) {
  try {
    const YAML::Node meta = YAML::LoadFile((entry / "meta.yaml").string());
    if (meta.IsMap() && meta["created"]) {
      if (auto t = parse_time(meta["created"].as<std::string>())) return *t;
    }
  } catch (const YAML::Exception&) {
  }
  return mtime(entry / "meta.yaml");
}

Clock::time_point last_use_time(const fs::path& entry) {
  if (auto t = parse_time(first_line(entry / "last_use"))) return *t;
  return created_time(entry);
}

const std::string& machine_tag() {
  static const std::string tag = [] {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
    std::string t;
    for (const char* c = host; *c; ++c) {
      const bool plain = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                         (*c >= '0' && *c <= '9') || *c == '-';
      t += plain ? *c : '-';
    }
    if (t.empty()) t = "host";
    struct stat ns {};
    if (::stat("/proc/self/ns/pid", &ns) == 0) t += "-" + std::to_string(ns.st_ino);
    return t;
  }();
  return tag;
}

fs::path temp_path(const fs::path& cache_dir, const std::string& label) {
  static std::atomic<std::uint64_t> counter{0};
  return cache_dir / "tmp" /
         (label + "." + machine_tag() + "." + std::to_string(getpid()) + "." +
          std::to_string(counter++));
}

namespace {

// Whether the writer of a temp named <label>.<machine>.<pid>.<n> is known to be dead: it was
// a process of this machine and no process has its pid.
bool writer_is_dead(const std::string& name) {
  const auto d3 = name.rfind('.');
  if (d3 == std::string::npos || d3 == 0) return false;
  const auto d2 = name.rfind('.', d3 - 1);
  if (d2 == std::string::npos || d2 == 0) return false;
  const auto d1 = name.rfind('.', d2 - 1);
  if (d1 == std::string::npos || name.substr(d1 + 1, d2 - d1 - 1) != machine_tag()) return false;
  const std::string pid_text = name.substr(d2 + 1, d3 - d2 - 1);
  char* end = nullptr;
  const long pid = std::strtol(pid_text.c_str(), &end, 10);
  if (pid_text.empty() || *end != '\0' || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

void clean_stale_temps(const fs::path& cache_dir) {
  std::error_code ec;
  const fs::path tmp = cache_dir / "tmp";
  if (!fs::is_directory(tmp, ec)) return;
  const auto now = fs::file_time_type::clock::now();
  for (const auto& e : fs::directory_iterator(tmp, ec)) {
    const std::string name = e.path().filename().string();
    std::error_code age_ec;
    const auto age = now - e.last_write_time(age_ec);
    if (writer_is_dead(name) || (!age_ec && age > std::chrono::hours(1) &&
                                 name.find("." + machine_tag() + ".") == std::string::npos)) {
      fs::remove_all(e.path(), ec);
    }
  }
}

}  // namespace cmpflow::cache

namespace cmpflow {

std::vector<std::string> cache_keys(const ResolvedGraph& g, int threads, int ranks) {
  std::vector<std::string> keys(g.nodes.size());
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const ResolvedNode& n = g.nodes[i];
    const Contract& c = n.contract();
    bool cacheable = c.is_cacheable();
    for (const auto& in : n.inputs) cacheable = cacheable && !keys[in.producer].empty();
    if (!cacheable) continue;
    Sha256 h;
    h.field("cmpflow-node-key-1").field(c.type()).field(std::to_string(c.node_version()));
    h.field(n.type->plugin ? n.type->plugin->version : "");
    h.field(n.type->plugin ? n.type->plugin->build_hash : "");
    for (const auto& [k, v] : n.params.all()) h.field(k).field(to_string(v));
    h.field(std::to_string(n.seed));
    if (c.threads_matter()) h.field("threads").field(std::to_string(n.threads_in(threads)));
    if (ranks > 1 && c.runs_data_parallel(n.params)) h.field("ranks").field(std::to_string(ranks));
    if (const auto& fingerprint = c.fingerprint_fn()) {
      std::string extra;
      try {
        extra = fingerprint(n.params);
      } catch (const std::exception& e) {
        throw Error("node '" + n.id + "' (" + c.type() + "): cannot compute its cache key: " +
                    e.what());
      }
      h.field("fingerprint").field(extra);
    }
    for (const auto& in : n.inputs) {
      h.field(in.port->name).field(keys[in.producer]).field(in.out_port->name);
    }
    keys[i] = h.hex();
  }
  return keys;
}

}  // namespace cmpflow
