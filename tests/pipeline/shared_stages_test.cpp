// The paper's experiments are several graph files that must share their expensive stages through
// the cache: deploy.yaml builds datasets.yaml's cubes_5000 dataset, Table 1 and Table 2 train the
// same cubes_5000 LN (at one input size), each ablation overlay and table2-ablation.yaml run the
// same branch. A stage is shared exactly when its cache key (type, version, params, seed,
// producers' keys) is the same in both graphs, so these tests compare keys; nothing runs.
#include <gtest/gtest.h>

#include <cmpflow/executor.hpp>
#include <cmpflow/session.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

fs::path graphs_dir() {
  const char* s = std::getenv("CMPFLOW_SOURCE_DIR");  // set by CTest (cmpflow_add_test)
  return (s != nullptr ? fs::path(s) : fs::current_path()) / "graphs";
}

cmpflow::Session& session() {
  static cmpflow::Session* s = new cmpflow::Session;  // lives for the whole test program
  return *s;
}

// The cache key of node `id` in graph `file` (relative to graphs/), with `sets` overriding args.
std::string key(const std::string& file, const std::string& id,
                const std::vector<cmpflow::Override>& sets = {}) {
  const auto g = session().check_file(graphs_dir() / file, sets);
  const auto keys = cmpflow::cache_keys(g);
  return keys.at(g.index_of(id));
}

void expect_shared(const std::string& a, const std::string& b, const std::string& id) {
  const std::string ka = key(a, id);
  EXPECT_FALSE(ka.empty()) << id << " in " << a << " is not cacheable";
  EXPECT_EQ(ka, key(b, id)) << "node '" << id << "' differs between " << a << " and " << b;
}

TEST(SharedStages, DeployBuildsTheDatasetOfDatasetsYaml) {
  expect_shared("datasets.yaml", "deploy.yaml", "cubes_5000");
}

TEST(SharedStages, TableOneAndTableTwoTrainTheSameModels) {
  // The dataset always. The LN (whose trunk every weight model takes) when the networks' input
  // size is the same: Table 2 trains at deploy.yaml's net_image_size (96 px, for the LN's goal
  // precision), Table 1 at 64 px, so by default they are separate stages and at 64 px the same
  // one. The weight models are not shared: Table 1 trains them longer with a learning-rate drop
  // (table1-cll.yaml), and Table 2's position-space CVAEs use the hybrid objective under their
  // own ids (cubes_5000_cmp_gsnn).
  expect_shared("table1-cll.yaml", "table2-ablation.yaml", "cubes_5000");
  const std::vector<cmpflow::Override> at64 = {cmpflow::parse_override("net_image_size=64")};
  EXPECT_NE(key("table1-cll.yaml", "cubes_5000_ln"), key("table2-ablation.yaml", "cubes_5000_ln"));
  EXPECT_EQ(key("table1-cll.yaml", "cubes_5000_ln"),
            key("table2-ablation.yaml", "cubes_5000_ln", at64));
  EXPECT_NE(key("table1-cll.yaml", "cubes_5000_nn"),
            key("table2-ablation.yaml", "cubes_5000_nn", at64));
  expect_shared("table1-cll.yaml", "table1-cll-d1000.yaml", "ycb_1000_cmp_n01");
}

TEST(SharedStages, EachAblationRunsTheBranchOfTableTwo) {
  expect_shared("ablation/nn.yaml", "table2-ablation.yaml", "nn_outcomes");
  expect_shared("ablation/cmp-minus-ln.yaml", "table2-ablation.yaml", "noln_outcomes");
  expect_shared("ablation/cmp-minus-sas-minus-ln.yaml", "table2-ablation.yaml", "nosas_outcomes");
  // The CMP branch executes a closed-loop policy (never cached): its models are what is shared.
  expect_shared("ablation/cmp.yaml", "table2-ablation.yaml", "cubes_5000_cmp_force");
  expect_shared("ablation/cmp.yaml", "table2-ablation.yaml", "cubes_5000_ln");
  expect_shared("deploy.yaml", "table2-ablation.yaml", "render");
}

TEST(SharedStages, AChangedParamIsNotShared) {
  const auto g = session().check_file(graphs_dir() / "deploy.yaml", {{"epochs", "31"}});
  const auto k = cmpflow::cache_keys(g).at(g.index_of("cubes_5000_cmp_force"));
  EXPECT_NE(k, key("deploy.yaml", "cubes_5000_cmp_force"));
  EXPECT_EQ(cmpflow::cache_keys(g).at(g.index_of("cubes_5000")), key("deploy.yaml", "cubes_5000"));
}

}  // namespace
