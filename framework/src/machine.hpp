// What this machine's CPU is (internal): recorded in the manifest and in every cache entry, so
// that a result restored on another instruction set is said to be valid but not bit-identical
// (floating-point kernels take other paths on AVX-512 than on AVX2).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "cmpflow/plugin.hpp"
#include "cmpflow/registry.hpp"

namespace cmpflow::detail {

// The CPU's model name as the kernel reports it ("" when unknown).
const std::string& cpu_model();

// The instruction set the CPU offers, as its x86-64 micro-architecture level and the vector
// extensions that decide numerical kernels, e.g. "x86-64-v4 avx512f avx512bw avx512vnni fma";
// on other CPUs the machine name (uname -m).
const std::string& instruction_set();

// What one plugin's environment probes said (see EnvironmentFact).
struct PluginEnvironment {
  std::string plugin;
  std::vector<EnvironmentFact> facts;
};
// Every plugin's facts, grouped by plugin; a probe that throws gives a `probe_error` fact.
std::vector<PluginEnvironment> probe_environment(const Registry& registry);

// What a cache entry records of where it was made: the instruction set, then each plugin fact
// as "<plugin>.<key>".
std::vector<std::pair<std::string, std::string>> made_on(
    const std::vector<PluginEnvironment>& environment);

}  // namespace cmpflow::detail
