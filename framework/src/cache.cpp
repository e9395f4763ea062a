#include "cache.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <atomic>
#include <chrono>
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

// "<size> <SHA-256>" of every regular file under `dir` but meta.yaml, by path relative to it,
// sorted.
std::vector<std::pair<std::string, std::string>> file_digests(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> v;
  for (const auto& f : fs::recursive_directory_iterator(dir)) {
    if (!f.is_regular_file() || f.path().filename() == "meta.yaml") continue;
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
                 bool replace) {
  static std::atomic<std::uint64_t> counter{0};
  const fs::path tmp = cache_dir / "tmp" /
                       (key + "." + std::to_string(getpid()) + "." + std::to_string(counter++));
  fs::create_directories(tmp);
  try {
    YAML::Emitter meta;
    meta << YAML::BeginMap << YAML::Key << "format" << YAML::Value << kEntryFormat;
    meta << YAML::Key << "node" << YAML::Value << node_id;
    meta << YAML::Key << "type" << YAML::Value << contract.type();
    meta << YAML::Key << "version" << YAML::Value << contract.node_version();
    meta << YAML::Key << "ticks" << YAML::Value << ticks;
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
    // Durable before visible: every file and the directory reach the disk, then the rename.
    for (const auto& f : fs::recursive_directory_iterator(tmp)) {
      if (f.is_regular_file()) sync_path(f.path());
    }
    sync_path(tmp);
    const fs::path dest = entry_dir(cache_dir, key);
    fs::create_directories(dest.parent_path());
    std::error_code ec;
    if (replace && fs::exists(dest, ec)) {  // --rerun: the old entry goes (it may be corrupt)
      const fs::path old = tmp.string() + ".old";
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
  return ticks;
}

void clean_stale_temps(const fs::path& cache_dir) {
  std::error_code ec;
  const fs::path tmp = cache_dir / "tmp";
  if (!fs::is_directory(tmp, ec)) return;
  const auto now = fs::file_time_type::clock::now();
  for (const auto& e : fs::directory_iterator(tmp, ec)) {
    const auto age = now - e.last_write_time(ec);
    if (!ec && age > std::chrono::hours(1)) fs::remove_all(e.path(), ec);
  }
}

}  // namespace cmpflow::cache

namespace cmpflow {

std::vector<std::string> cache_keys(const ResolvedGraph& g, int threads) {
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
    if (c.threads_matter()) h.field("threads").field(std::to_string(threads));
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
