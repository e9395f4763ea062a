// The Model value: its small methods and its registration (name, doc, versioned serializer that
// attaches the checkpoint file to the cache entry and restores its path).
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <filesystem>

#include "cmpflow/common/model.hpp"
#include "cmpflow/common/types.hpp"

namespace cmpflow::common {

const std::string& Model::get(const std::string& key) const {
  const auto it = config.find(key);
  if (it != config.end()) return it->second;
  std::vector<std::string> keys;
  for (const auto& [k, v] : config) keys.push_back(k);
  std::string present;
  for (const auto& k : keys) present += (present.empty() ? "" : ", ") + k;
  throw Error("model '" + kind + "' (" + path.string() + ") has no config entry '" + key + "'" +
              did_you_mean(key, keys) + "; it has: " + present);
}

std::string Model::summary() const {
  std::string s = kind + " (";
  bool first = true;
  for (const auto& [k, v] : config) {
    s += (first ? "" : ", ") + k + "=" + v;
    first = false;
  }
  return s + ") at " + path.string();
}

namespace {

constexpr std::int32_t kModelVersion = 1;

void save_model(const Model& m, OutArchive& a) {
  a.write(kModelVersion);
  a.write_string(m.kind);
  a.write<std::int32_t>(m.format_version);
  a.write<std::uint64_t>(m.config.size());
  for (const auto& [k, v] : m.config) {
    a.write_string(k);
    a.write_string(v);
  }
  a.attach_file(m.path, "model.pt");
}

Model load_model(InArchive& a) {
  const auto v = a.read<std::int32_t>();
  if (v != kModelVersion) {
    throw Error("cached Model has layout version " + std::to_string(v) + ", this build reads " +
                std::to_string(kModelVersion) + "; rerun the node (--rerun) or clear the cache");
  }
  Model m;
  m.kind = a.read_string();
  m.format_version = a.read<std::int32_t>();
  const auto n = a.read<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string k = a.read_string();
    m.config[k] = a.read_string();
  }
  m.path = a.file("model.pt");
  return m;
}

void register_model(Registrar& r) {
  r.add_type<Model>("Model", "handle to a saved torch checkpoint with its kind and config",
                    save_model, load_model);
}

}  // namespace

CMPFLOW_COMMON_TYPES(register_model);

}  // namespace cmpflow::common
