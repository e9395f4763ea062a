// The Model value: its small methods and its registration (name, doc, versioned serializer that
// attaches the checkpoint file to the cache entry and restores its path).
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "cmpflow/types/model.hpp"
#include "registrations.hpp"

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

// 2: the training curves beside the checkpoint (curves.csv, curves.png) travel with it, so that a
// model restored from the cache still has them (learning.TrainingCurves reads curves.png). 1 is
// still read (a model without them).
constexpr std::int32_t kModelVersion = 2;
constexpr const char* kCompanions[] = {"curves.csv", "curves.png"};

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
  std::vector<std::string> present;
  for (const char* name : kCompanions) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(m.path.parent_path() / name, ec)) present.push_back(name);
  }
  a.write<std::uint64_t>(present.size());
  for (const auto& name : present) {
    a.write_string(name);
    a.attach_file(m.path.parent_path() / name, name);
  }
}

Model load_model(InArchive& a) {
  const auto v = a.read<std::int32_t>();
  if (v != kModelVersion && v != 1) {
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
  if (v >= 2) {
    const auto companions = a.read<std::uint64_t>();
    for (std::uint64_t i = 0; i < companions; ++i) (void)a.file(a.read_string());  // must be there
  }
  return m;
}

}  // namespace

void register_model_type(Registrar& r) {
  r.add_type<Model>("Model", "handle to a saved torch checkpoint with its kind and config",
                    save_model, load_model);
}

}  // namespace cmpflow::common
