// The common_types plugin, loaded from the build tree: it registers the types of all four
// libraries of plugins/common, and Policy is the one that is never cached.
#include <gtest/gtest.h>

#include <cmpflow/registry.hpp>
#include <filesystem>

namespace {

TEST(CommonTypesPlugin, RegistersEveryLibrarysTypes) {
  cmpflow::Registry registry;
  cmpflow::load_plugin_file(
      registry, std::filesystem::path(CMPFLOW_PLUGIN_DIR) / "libcmpflow_common_types.so");
  for (const char* name :
       {"Camera", "Image", "Scene", "Task", "Trajectory", "Weights", "WeightDistribution", "Goal",
        "Model", "Outcome", "ReachMap", "Dataset", "Table", "Policy"}) {
    ASSERT_NE(registry.find_type(name), nullptr) << name;
    EXPECT_EQ(registry.type(name).serializable(), std::string(name) != "Policy") << name;
  }
}

}  // namespace
