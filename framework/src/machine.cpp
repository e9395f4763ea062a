#include "machine.hpp"

#include <sys/utsname.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace cmpflow::detail {
namespace {

struct Cpu {
  std::string model;
  std::set<std::string> flags;
};

Cpu read_cpuinfo() {
  Cpu cpu;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : std::string();
    if (key == "model name" && cpu.model.empty()) cpu.model = value;
    if (key == "flags" && cpu.flags.empty()) {
      std::istringstream words(value);
      for (std::string w; words >> w;) cpu.flags.insert(w);
    }
  }
  return cpu;
}

const Cpu& cpu() {
  static const Cpu c = read_cpuinfo();
  return c;
}

bool has_all(const std::set<std::string>& flags, std::initializer_list<const char*> wanted) {
  return std::all_of(wanted.begin(), wanted.end(), [&](const char* f) { return flags.count(f); });
}

std::string describe() {
  const auto& f = cpu().flags;
  if (f.empty()) {
    utsname u{};
    uname(&u);
    return u.machine;
  }
  // The x86-64 micro-architecture levels (psABI), by the flags that define them.
  std::string level = "x86-64";
  if (has_all(f, {"cx16", "lahf_lm", "popcnt", "sse4_1", "sse4_2", "ssse3"})) {
    level = "x86-64-v2";
    if (has_all(f, {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"})) {
      level = "x86-64-v3";
      if (has_all(f, {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"})) {
        level = "x86-64-v4";
      }
    }
  }
  std::string s = level;
  for (const char* ext : {"avx2", "fma", "avx512f", "avx512bw", "avx512_vnni", "avx512_bf16",
                          "amx_tile"}) {
    if (f.count(ext)) s += std::string(" ") + ext;
  }
  return s;
}

}  // namespace

const std::string& cpu_model() { return cpu().model; }

const std::string& instruction_set() {
  static const std::string s = describe();
  return s;
}

std::vector<PluginEnvironment> probe_environment(const Registry& registry) {
  std::vector<PluginEnvironment> out;
  for (const auto& [plugin, probe] : registry.environment_probes()) {
    if (out.empty() || out.back().plugin != plugin->name) out.push_back({plugin->name, {}});
    try {
      for (auto& f : probe()) out.back().facts.push_back(std::move(f));
    } catch (const std::exception& e) {
      out.back().facts.push_back({"probe_error", e.what(), ""});
    }
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> made_on(
    const std::vector<PluginEnvironment>& environment) {
  std::vector<std::pair<std::string, std::string>> out{{"instruction_set", instruction_set()}};
  for (const auto& e : environment) {
    for (const auto& f : e.facts) out.emplace_back(e.plugin + "." + f.key, f.value);
  }
  return out;
}

}  // namespace cmpflow::detail
