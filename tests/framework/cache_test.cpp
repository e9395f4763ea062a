// The cache: hit, miss, invalidation by params and upstream changes, --rerun, --no-cache,
// uncacheable nodes and types, and no partial entries after a failed or interrupted run.
#include <cmpflow/archive.hpp>
#include <sstream>
#include <thread>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

namespace fs = std::filesystem;

class CacheTest : public ::testing::Test {
 protected:
  void SetUp() override { ::setenv("CMPFLOW_TEST_LOG", (dir_.path() / "ran.log").c_str(), 1); }
  void TearDown() override { ::unsetenv("CMPFLOW_TEST_LOG"); }

  // Node ids that ran since the last call.
  std::vector<std::string> ran() {
    std::vector<std::string> ids;
    std::ifstream in(dir_.path() / "ran.log");
    for (std::string line; std::getline(in, line);) ids.push_back(line);
    fs::remove(dir_.path() / "ran.log");
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
  }

  RunResult run(const std::string& yaml, RunOptions o = {}) {
    o.cache_dir = dir_.path() / "cache";
    return session().run(graph(yaml), o);
  }

  std::size_t entries() {
    std::size_t n = 0;
    if (!fs::exists(dir_.path() / "cache")) return 0;
    for (const auto& e : fs::recursive_directory_iterator(dir_.path() / "cache")) {
      if (e.path().filename() == "meta.yaml") ++n;
    }
    return n;
  }

  TempDir dir_;
};

std::string chain(int value, int count) {
  return "cmpflow: 1\nname: chain\nnodes:\n  c: {type: test.Const, params: {value: " +
         std::to_string(value) +
         "}}\n  src: {type: test.Source, params: {count: " + std::to_string(count) +
         "}}\n  sum: {type: test.Sum, inputs: {x: src.out}}\n  a: {type: test.Add, inputs: {a: c.out, b: sum.sum}}\noutputs: {a: a.sum}\n";
}

TEST_F(CacheTest, SecondRunRestores) {
  auto r1 = run(chain(1, 10));
  ASSERT_TRUE(r1.ok) << r1.error;
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "c", "src", "sum"}));
  EXPECT_EQ(entries(), 4u);
  auto r2 = run(chain(1, 10));
  ASSERT_TRUE(r2.ok) << r2.error;
  EXPECT_TRUE(ran().empty());
  EXPECT_EQ(int_output(r2, "a"), int_output(r1, "a"));
  EXPECT_EQ(r2.report("a")->status, NodeReport::kRestored);
  EXPECT_EQ(r2.report("sum")->status, NodeReport::kSkipped);  // not needed: `a` is restored
  EXPECT_THAT(r2.report("a")->reason, ::testing::HasSubstr("restored from the cache"));
}

TEST_F(CacheTest, ParamChangeInvalidatesTheNodeAndItsConsumersOnly) {
  ASSERT_TRUE(run(chain(1, 10)).ok);
  ran();
  auto r = run(chain(2, 10));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(r.report("sum")->status, NodeReport::kRestored);  // feeds `a`, which runs
  EXPECT_EQ(int_output(r, "a"), 2 + 45);
}

TEST_F(CacheTest, UpstreamChangeInvalidatesDownstream) {
  ASSERT_TRUE(run(chain(1, 10)).ok);
  ran();
  auto r = run(chain(1, 11));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "src", "sum"}));
  EXPECT_EQ(int_output(r, "a"), 1 + 55);
}

TEST_F(CacheTest, RerunAndNoCache) {
  ASSERT_TRUE(run(chain(1, 10)).ok);
  ran();
  RunOptions o;
  o.rerun = {"sum"};
  ASSERT_TRUE(run(chain(1, 10), o).ok);
  EXPECT_EQ(ran(), (std::vector<std::string>{"sum"}));
  RunOptions n;
  n.use_cache = false;
  ASSERT_TRUE(run(chain(1, 10), n).ok);
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "c", "src", "sum"}));
  RunOptions bad;
  bad.rerun = {"summ"};
  EXPECT_THAT(run(chain(1, 10), bad).error, ::testing::HasSubstr("did you mean 'sum'"));
}

TEST_F(CacheTest, UncacheableNodesAndTypesAlwaysRunWithTheirConsumers) {
  const std::string g = R"(cmpflow: 1
name: unc
nodes:
  clock: {type: test.Clock}
  c: {type: test.Const}
  a: {type: test.Add, inputs: {a: clock.out, b: c.out}}
  blob: {type: test.MakeBlob}
  read: {type: test.ReadBlob, inputs: {in: blob.out}}
)";
  ASSERT_TRUE(run(g).ok);
  ran();
  const auto r = run(g);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "blob", "clock", "read"}));
  EXPECT_EQ(r.report("a")->status, NodeReport::kRan);
  EXPECT_EQ(r.report("c")->status, NodeReport::kRestored);
  EXPECT_TRUE(r.report("read")->key.empty());
}

TEST_F(CacheTest, FailedRunLeavesNoEntryForTheFailedNode) {
  const std::string g = R"(cmpflow: 1
name: partial
nodes:
  src: {type: test.Source, params: {count: 10}}
  map: {type: test.Map, inputs: {x: src.out}, params: {fail_at: 7}}
)";
  ASSERT_FALSE(run(g).ok);
  const auto keys = cache_keys(graph(g));
  EXPECT_FALSE(fs::exists(dir_.path() / "cache" / keys[1].substr(0, 2) / keys[1]));  // map
  EXPECT_LE(entries(), 1u);  // at most src, when it finished before map failed
  const auto tmp = dir_.path() / "cache" / "tmp";
  EXPECT_TRUE(!fs::exists(tmp) || fs::is_empty(tmp));
}

TEST_F(CacheTest, InterruptedRunLeavesNoPartialEntry) {
  const std::string g = "cmpflow: 1\nname: int\nnodes:\n  c: {type: test.Const}\n  stall: {type: test.Stall}\n";
  std::atomic<bool> flag{false};
  RunOptions o;
  o.interrupt = &flag;
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    flag = true;
  });
  const auto r = run(g, o);
  t.join();
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(entries(), 1u);  // only the finished Const
  // The next run restores what finished and runs what did not.
  ran();
  flag = false;
  std::thread t2([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    flag = true;
  });
  const auto r2 = run(g, o);
  t2.join();
  EXPECT_EQ(r2.report("c")->status, NodeReport::kSkipped);
}

// A node's fingerprint (here: a data file's content) is part of its key and of everything
// downstream: editing the file re-runs them; the same content restores them.
TEST_F(CacheTest, DataFileEditInvalidatesThroughTheFingerprint) {
  const auto file = dir_.path() / "data.txt";
  std::ofstream(file) << "abc";
  const std::string g = "cmpflow: 1\nname: fp\nnodes:\n  size: {type: test.FileSize, params: {file: '" +
                        file.string() + "'}}\n  a: {type: test.Add, inputs: {a: size.out}}\noutputs: {a: a.sum}\n";
  auto r1 = run(g);
  ASSERT_TRUE(r1.ok) << r1.error;
  EXPECT_EQ(int_output(r1, "a"), 3);
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "size"}));
  ASSERT_TRUE(run(g).ok);
  EXPECT_TRUE(ran().empty());
  std::ofstream(file) << "abcdef";
  auto r3 = run(g);
  ASSERT_TRUE(r3.ok) << r3.error;
  EXPECT_EQ(int_output(r3, "a"), 6);  // not the stale 3
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "size"}));
}

// A fingerprint that cannot be computed (the file is gone) is an error naming the node, before
// anything runs; nothing already in the cache is touched.
TEST_F(CacheTest, MissingFingerprintFileIsAClearError) {
  ASSERT_TRUE(run(chain(1, 3)).ok);
  const auto before = entries();
  const auto missing = dir_.path() / "no-such-file.txt";
  const std::string g = "cmpflow: 1\nname: fp\nnodes:\n  size: {type: test.FileSize, params: {file: '" +
                        missing.string() + "'}}\n";
  const auto r = run(g);
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, ::testing::HasSubstr("node 'size' (test.FileSize): cannot compute its cache key"));
  EXPECT_THAT(r.error, ::testing::HasSubstr("no-such-file.txt"));
  EXPECT_EQ(entries(), before);
}

TEST_F(CacheTest, CorruptEntryIsAClearError) {
  ASSERT_TRUE(run(chain(1, 3)).ok);
  for (const auto& e : fs::recursive_directory_iterator(dir_.path() / "cache")) {
    if (e.path().filename() == "out_0.bin") fs::resize_file(e.path(), 3);
  }
  const auto r = run(chain(1, 3));
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, ::testing::HasSubstr("is truncated"));
}

}  // namespace
}  // namespace cmpflow::test

namespace cmpflow::test {
namespace {

// A rebuilt plugin (other bytes) gives its nodes other keys: cached outputs of old code are not
// restored as if the new code had made them.
TEST(CacheKeys, ChangeWithThePluginFile) {
  TempDir dir;
  const auto original = std::filesystem::path(CMPFLOW_TEST_PLUGIN_ROOT) / "good" / "libcmpflow_test.so";
  std::filesystem::create_directories(dir.path() / "rebuilt");
  const auto copy = dir.path() / "rebuilt" / "libcmpflow_test.so";
  std::filesystem::copy_file(original, copy);
  std::ofstream(copy, std::ios::app) << "another build";
  Session rebuilt({dir.path() / "rebuilt"}, false);
  const std::string yaml = chain(1, 3);
  const auto a = cache_keys(session().check_text(yaml));
  const auto b = cache_keys(rebuilt.check_text(yaml));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NE(a[i], b[i]) << i;
  EXPECT_EQ(a, cache_keys(session().check_text(yaml)));  // and stable for the same file
}

// Found by tests/fuzz/archive_fuzz: a cached Bool was read as a bool from any byte (undefined
// behaviour for a byte other than 0 or 1, as in a corrupt entry).
TEST(CachedValues, ABoolByteOtherThanZeroOrOneIsRefused) {
  Registry registry;
  const auto load = [&](char byte) {
    std::istringstream in(std::string(1, byte));
    InArchive a(in, {}, "test");
    return *static_cast<const bool*>(registry.type("Bool").load(a).get());
  };
  EXPECT_TRUE(load(1));
  EXPECT_FALSE(load(0));
  try {
    load(3);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("cached Bool is corrupt: byte 3, expected 0 or 1"));
  }
}

}  // namespace
}  // namespace cmpflow::test
