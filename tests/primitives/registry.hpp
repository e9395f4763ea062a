// The registry the primitives tests run nodes and value types through: the framework's real one,
// with the common types and the primitives plugin loaded from the build tree (CMPFLOW_PLUGIN_DIR).
#pragma once

#include <cmpflow/registry.hpp>
#include <filesystem>

namespace cmpflow::primitives::testing {

inline Registry& registry() {
  static Registry* r = [] {
    auto* reg = new Registry();  // lives as long as the plugins' values may
    const std::filesystem::path dir = CMPFLOW_PLUGIN_DIR;
    load_plugin_file(*reg, dir / "libcmpflow_common_types.so");
    load_plugin_file(*reg, dir / "libcmpflow_primitives.so");
    return reg;
  }();
  return *r;
}

}  // namespace cmpflow::primitives::testing
