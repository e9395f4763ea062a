// Cache management (issue 17, item 8): last-use records, `cmpflow cache ls | du | prune` and
// their arguments, prune beside a run that restores and two runs that write the same key; and
// (item 7) the temporaries of killed writers, removed at the next start.
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "cache.hpp"
#include "cmpflow/cache_admin.hpp"
#include "helpers.hpp"
#include "support/scratch.hpp"

namespace cmpflow::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using Clock = std::chrono::system_clock;

std::string chain(int value) {
  return "cmpflow: 1\nname: chain\nnodes:\n  c: {type: test.Const, params: {value: " +
         std::to_string(value) +
         "}}\n  src: {type: test.Source, params: {count: 10}}\n"
         "  sum: {type: test.Sum, inputs: {x: src.out}}\n"
         "  a: {type: test.Add, inputs: {a: c.out, b: sum.sum}}\noutputs: {a: a.sum}\n";
}

class CacheAdminTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = test_support::scratch_dir("framework_cache_admin") / info->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    cache_ = dir_ / "cache";
    ::setenv("CMPFLOW_TEST_LOG", (dir_ / "ran.log").c_str(), 1);
  }
  void TearDown() override { ::unsetenv("CMPFLOW_TEST_LOG"); }

  // Node ids that ran since the last call, sorted.
  std::vector<std::string> ran() {
    std::vector<std::string> ids;
    std::ifstream in(dir_ / "ran.log");
    for (std::string line; std::getline(in, line);) ids.push_back(line);
    fs::remove(dir_ / "ran.log");
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    return ids;
  }

  RunResult run(const std::string& yaml, RunOptions o = {}) {
    o.cache_dir = cache_;
    if (o.run_dir.empty()) o.write_run_dir = false;
    return session().run(graph(yaml), o);
  }

  std::string key_of(const RunResult& r, const std::string& id) { return r.report(id)->key; }
  fs::path entry(const std::string& key) { return cache::entry_dir(cache_, key); }
  void set_last_use(const std::string& key, Clock::duration ago) {
    std::ofstream(entry(key) / "last_use") << cache::format_time(Clock::now() - ago) << "\n";
  }
  std::string cache_arg() const { return " --cache " + cache_.string(); }

  fs::path dir_, cache_;
};

TEST_F(CacheAdminTest, EveryRestoreRecordsItsTimeOutsideTheDigests) {
  const RunResult r1 = run(chain(1));
  ASSERT_TRUE(r1.ok) << r1.error;
  const std::string a = key_of(r1, "a"), c = key_of(r1, "c");
  set_last_use(a, std::chrono::hours(48));
  set_last_use(c, std::chrono::hours(48));
  const auto before = Clock::now();
  const RunResult r2 = run(chain(1));
  ASSERT_TRUE(r2.ok) << r2.error;
  EXPECT_EQ(r2.report("a")->status, NodeReport::kRestored);
  EXPECT_GE(cache::last_use_time(entry(a)), before - std::chrono::seconds(1));
  EXPECT_LT(cache::last_use_time(entry(c)), before - std::chrono::hours(47));  // skipped
  EXPECT_LT(cache::created_time(entry(a)), before);
  // The rewritten record is not part of what a restore verifies.
  const RunResult r3 = run(chain(1));
  ASSERT_TRUE(r3.ok) << r3.error;
  EXPECT_EQ(r3.report("a")->status, NodeReport::kRestored);
  EXPECT_TRUE(ran().size() == 4u);  // only the first run ran anything
}

TEST_F(CacheAdminTest, LsListsEntriesLeastRecentlyUsedFirst) {
  const RunResult r = run(chain(1));
  ASSERT_TRUE(r.ok) << r.error;
  set_last_use(key_of(r, "sum"), std::chrono::hours(30));
  set_last_use(key_of(r, "c"), std::chrono::hours(20));
  set_last_use(key_of(r, "a"), std::chrono::hours(10));
  set_last_use(key_of(r, "src"), std::chrono::hours(1));
  const CacheListing l = list_cache(cache_);
  ASSERT_EQ(l.entries.size(), 4u);
  std::vector<std::string> order;
  for (const auto& e : l.entries) order.push_back(e.node);
  EXPECT_EQ(order, (std::vector<std::string>{"sum", "c", "a", "src"}));
  EXPECT_EQ(l.entries[0].type, "test.Sum");
  EXPECT_EQ(l.entries[0].key, key_of(r, "sum"));
  EXPECT_GT(l.entries[0].bytes, 0u);

  const CliOut out = cli("cache ls" + cache_arg());
  ASSERT_EQ(out.code, 0) << out.text;
  EXPECT_THAT(out.text, HasSubstr("LAST USED"));
  const auto pos = [&](const std::string& s) { return out.text.find(s); };
  const std::string sum_line = key_of(r, "sum").substr(0, 12) + "  sum";
  ASSERT_NE(pos(sum_line), std::string::npos) << out.text;
  EXPECT_LT(pos(sum_line), pos(key_of(r, "c").substr(0, 12)));
  EXPECT_LT(pos(key_of(r, "a").substr(0, 12)), pos(key_of(r, "src").substr(0, 12)));
  EXPECT_THAT(out.text, HasSubstr("test.Source"));
}

TEST_F(CacheAdminTest, DuGivesTheTotalAndEachNodeType) {
  ASSERT_TRUE(run(chain(1)).ok);
  ASSERT_TRUE(run(chain(2)).ok);  // a second Const and Add; Source and Sum are shared
  std::uint64_t bytes = 0;
  for (const auto& f : fs::recursive_directory_iterator(cache_)) {
    // times/: the nodes' recorded times (for placing them over ranks), not entries
    if (f.is_regular_file() && f.path().parent_path().filename() != "times") bytes += f.file_size();
  }
  EXPECT_TRUE(fs::exists(cache_ / "times"));
  const CacheListing l = list_cache(cache_);
  EXPECT_EQ(l.entries.size(), 6u);
  EXPECT_EQ(l.bytes(), bytes);
  const CliOut out = cli("cache du" + cache_arg());
  ASSERT_EQ(out.code, 0) << out.text;
  EXPECT_THAT(out.text, HasSubstr(": 6 entries, " + format_size(bytes)));
  EXPECT_THAT(out.text, ::testing::ContainsRegex("test.Const +2 "));
  EXPECT_THAT(out.text, ::testing::ContainsRegex("test.Sum +1 "));
  const CliOut empty = cli("cache du --cache " + (dir_ / "none").string());
  EXPECT_EQ(empty.code, 0);
  EXPECT_THAT(empty.text, HasSubstr("0 entries, 0 B"));
}

TEST_F(CacheAdminTest, PruneOlderThanRemovesWhatWasNotUsedSince) {
  const RunResult r = run(chain(1));
  ASSERT_TRUE(r.ok) << r.error;
  set_last_use(key_of(r, "c"), std::chrono::hours(24 * 10));
  set_last_use(key_of(r, "sum"), std::chrono::hours(24 * 8));
  set_last_use(key_of(r, "src"), std::chrono::hours(24 * 6));
  const CliOut out = cli("cache prune --older-than 7d" + cache_arg());
  ASSERT_EQ(out.code, 0) << out.text;
  EXPECT_THAT(out.text, HasSubstr("removed 2 entries"));
  EXPECT_FALSE(fs::exists(entry(key_of(r, "c"))));
  EXPECT_FALSE(fs::exists(entry(key_of(r, "sum"))));
  EXPECT_TRUE(fs::exists(entry(key_of(r, "src"))));
  EXPECT_TRUE(fs::exists(entry(key_of(r, "a"))));
  EXPECT_TRUE(fs::is_empty(cache_ / "tmp"));  // renamed out of place, then deleted
  // What is left still restores; what went is a miss that runs.
  ran();
  const RunResult again = run(chain(1), [] {
    RunOptions o;
    o.rerun = {"a"};
    return o;
  }());
  ASSERT_TRUE(again.ok) << again.error;
  EXPECT_EQ(ran(), (std::vector<std::string>{"a", "c", "sum"}));
}

TEST_F(CacheAdminTest, PruneMaxSizeRemovesLeastRecentlyUsedUntilTheTotalFits) {
  const RunResult r = run(chain(1));
  ASSERT_TRUE(r.ok) << r.error;
  set_last_use(key_of(r, "src"), std::chrono::hours(4));
  set_last_use(key_of(r, "a"), std::chrono::hours(3));
  set_last_use(key_of(r, "sum"), std::chrono::hours(2));
  set_last_use(key_of(r, "c"), std::chrono::hours(1));
  const CacheListing l = list_cache(cache_);
  ASSERT_EQ(l.entries.size(), 4u);
  // Room for the two most recently used, one byte short of the three.
  const std::uint64_t limit = l.entries[2].bytes + l.entries[3].bytes + l.entries[1].bytes - 1;
  PruneOptions o;
  o.max_bytes = limit;
  const PruneReport p = prune_cache(cache_, o);
  ASSERT_EQ(p.removed.size(), 2u);
  EXPECT_EQ(p.removed[0].node, "src");
  EXPECT_EQ(p.removed[1].node, "a");
  EXPECT_EQ(p.entries_left, 2u);
  EXPECT_EQ(p.bytes_left, l.entries[2].bytes + l.entries[3].bytes);
  EXPECT_LE(list_cache(cache_).bytes(), limit);
  EXPECT_TRUE(fs::exists(entry(key_of(r, "c"))));

  const CliOut all = cli("cache prune --max-size=0" + cache_arg());
  ASSERT_EQ(all.code, 0) << all.text;
  EXPECT_THAT(all.text, HasSubstr("removed 2 entries"));
  EXPECT_TRUE(list_cache(cache_).entries.empty());
}

TEST_F(CacheAdminTest, PruneKeepsWhatAKeptRunRestoredOrProduced) {
  RunOptions o1;
  o1.run_dir = dir_ / "run1";
  const RunResult r1 = run(chain(1), o1);
  ASSERT_TRUE(r1.ok) << r1.error;
  const RunResult r2 = run(chain(2));
  ASSERT_TRUE(r2.ok) << r2.error;
  ASSERT_EQ(list_cache(cache_).entries.size(), 6u);
  for (const auto& e : list_cache(cache_).entries) set_last_use(e.key, std::chrono::hours(100));

  const CliOut dry = cli("cache prune --max-size 0 --dry-run --keep-run " +
                         (dir_ / "run1").string() + cache_arg());
  ASSERT_EQ(dry.code, 0) << dry.text;
  EXPECT_THAT(dry.text, HasSubstr("would remove 2 entries"));
  EXPECT_EQ(list_cache(cache_).entries.size(), 6u);  // a dry run removes nothing

  const CliOut out =
      cli("cache prune --max-size 0 --keep-run " + (dir_ / "run1").string() + cache_arg());
  ASSERT_EQ(out.code, 0) << out.text;
  EXPECT_THAT(out.text, HasSubstr("removed 2 entries"));
  EXPECT_FALSE(fs::exists(entry(key_of(r2, "c"))));
  EXPECT_FALSE(fs::exists(entry(key_of(r2, "a"))));
  for (const char* id : {"c", "src", "sum", "a"}) EXPECT_TRUE(fs::exists(entry(key_of(r1, id))));
  EXPECT_EQ(run_cache_keys(dir_ / "run1").size(), 4u);
}

TEST_F(CacheAdminTest, ArgumentsThatDoNotParseAreRefusedNamingTheOption) {
  const std::string c = cache_arg();
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"cache prune --older-than 7x" + c, "--older-than expects a duration"},
      {"cache prune --older-than 7" + c, "got '7'"},
      {"cache prune --older-than=-3d" + c, "--older-than expects a duration"},
      {"cache prune --max-size lots" + c, "--max-size expects a size such as 500M, 2G"},
      {"cache prune --max-size 2Q" + c, "got '2Q'"},
      {"cache prune --max-size 1.2.3G" + c, "--max-size expects a size"},
      {"cache prune" + c, "cache prune needs --older-than D and/or --max-size S"},
      {"cache prune --max-size 1G --keep-run " + (dir_ / "nope").string() + c,
       "--keep-run " + (dir_ / "nope").string() + ": " + (dir_ / "nope").string() +
           " is not a run directory"},
      {"cache ls --max-size 1G" + c, "option --max-size means nothing to `cmpflow cache ls`"},
      {"cache du --dry-run" + c, "option --dry-run means nothing to `cmpflow cache du`"},
      {"cache lss" + c, "did you mean 'ls'?"},
      {"cache" + c, "cache needs a subcommand: ls, du or prune"},
      {"run x.yaml --older-than 1d", "option --older-than means nothing to `cmpflow run`"},
  };
  for (const auto& k : cases) {
    const CliOut out = cli(k.args);
    EXPECT_EQ(out.code, 2) << k.args << "\n" << out.text;
    EXPECT_THAT(out.text, HasSubstr(k.message)) << k.args;
  }
  std::ofstream(dir_ / "file") << "x";
  const CliOut file = cli("cache ls --cache " + (dir_ / "file").string());
  EXPECT_EQ(file.code, 2);
  EXPECT_THAT(file.text, HasSubstr("is a file, not a directory"));
}

TEST(CacheAdmin, DurationsAndSizesParse) {
  using std::chrono::seconds;
  EXPECT_EQ(parse_duration("30m"), seconds(1800));
  EXPECT_EQ(parse_duration("12h"), seconds(12 * 3600));
  EXPECT_EQ(parse_duration("7d"), seconds(7 * 86400));
  EXPECT_EQ(parse_duration("1d12h"), seconds(36 * 3600));
  EXPECT_EQ(parse_duration("2w"), seconds(14 * 86400));
  for (const char* bad : {"", "7", "d", "7y", "1.5h", "-1d", "99999999999999999999d"}) {
    EXPECT_FALSE(parse_duration(bad).has_value()) << bad;
  }
  EXPECT_EQ(parse_size("123"), 123u);
  EXPECT_EQ(parse_size("500M"), 500ull << 20);
  EXPECT_EQ(parse_size("2G"), 2ull << 30);
  EXPECT_EQ(parse_size("2GiB"), 2ull << 30);
  EXPECT_EQ(parse_size("1.5k"), 1536u);
  EXPECT_EQ(parse_size("0"), 0u);
  for (const char* bad : {"", "M", "2Q", "1.2.3G", ".5G", "-1G", "1e3", "99999999T"}) {
    EXPECT_FALSE(parse_size(bad).has_value()) << bad;
  }
  EXPECT_EQ(format_size(312), "312 B");
  EXPECT_EQ(format_size(3ull << 29), "1.5 GiB");
  const auto t = Clock::now();
  const auto back = cache::parse_time(cache::format_time(t));
  ASSERT_TRUE(back.has_value());
  EXPECT_LT(std::chrono::abs(*back - t), std::chrono::microseconds(2));
}

// A run restores `c` (holding it) and then stalls; a prune meanwhile leaves `c` and says so.
TEST_F(CacheAdminTest, PruneDuringARestoreLeavesTheEntryToTheRun) {
  const std::string just_c =
      "cmpflow: 1\nname: c\nnodes:\n  c: {type: test.Const, params: "
      "{value: 7}}\noutputs: {c: c.out}\n";
  const RunResult first = run(just_c);
  ASSERT_TRUE(first.ok) << first.error;
  const std::string c = key_of(first, "c");
  set_last_use(c, std::chrono::hours(10));
  const auto old_use = cache::last_use_time(entry(c));

  std::atomic<bool> stop{false};
  RunResult stalled;
  std::thread t([&] {
    RunOptions o;
    o.interrupt = &stop;
    stalled =
        run("cmpflow: 1\nname: c\nnodes:\n  c: {type: test.Const, params: {value: 7}}\n"
            "  st: {type: test.Stall}\n  a: {type: test.Add, inputs: {a: c.out, b: "
            "st.out}}\n",
            o);
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (cache::last_use_time(entry(c)) == old_use && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  PruneOptions all;
  all.max_bytes = 0;
  const PruneReport during = prune_cache(cache_, all);
  stop = true;
  t.join();
  ASSERT_EQ(stalled.report("c")->status, NodeReport::kRestored) << stalled.error;
  EXPECT_TRUE(during.removed.empty());
  ASSERT_EQ(during.in_use.size(), 1u);
  EXPECT_EQ(during.in_use[0].key, c);
  EXPECT_TRUE(fs::exists(entry(c) / "meta.yaml"));
  const CliOut after = cli("cache prune --max-size 0" + cache_arg());  // the run has ended
  EXPECT_THAT(after.text, HasSubstr("removed 1 entry"));
  EXPECT_FALSE(fs::exists(entry(c)));
}

// A prune that holds an entry (it is renaming it away) makes it a miss: the node runs.
TEST_F(CacheAdminTest, AnEntryBeingRemovedIsACacheMissNotAnError) {
  const RunResult first = run(chain(1));
  ASSERT_TRUE(first.ok) << first.error;
  ran();
  const std::string a = key_of(first, "a");
  const int fd = ::open((entry(a) / "meta.yaml").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);  // what prune holds while it renames the entry away
  const RunResult r = run(chain(1));
  ::close(fd);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.report("a")->status, NodeReport::kRan);
  EXPECT_THAT(r.report("a")->reason, HasSubstr("not in the cache"));
  EXPECT_EQ(r.report("sum")->status, NodeReport::kRestored);
  EXPECT_EQ(ran(), (std::vector<std::string>{"a"}));

  EXPECT_EQ(cache::remove_entry(cache_, entry(a)), cache::Removal::kRemoved);
  EXPECT_FALSE(cache::lease_entry(cache_, a));  // gone: a miss from now on
  EXPECT_EQ(cache::remove_entry(cache_, entry(a)), cache::Removal::kGone);
}

// Out of descriptors (a graph restoring more entries than the fd limit): the entry is restored
// unguarded, not run again.
TEST_F(CacheAdminTest, NoDescriptorLeftForALeaseStillRestores) {
  const RunResult first = run(chain(1));
  ASSERT_TRUE(first.ok) << first.error;
  const std::string a = key_of(first, "a");
  const pid_t child = fork();
  if (child == 0) {
    struct rlimit few = {64, 64};
    setrlimit(RLIMIT_NOFILE, &few);
    while (::dup(0) >= 0) {
    }
    const bool exhausted = errno == EMFILE;
    const cache::Lease lease = cache::lease_entry(cache_, a);
    const cache::Lease none = cache::lease_entry(cache_, std::string(64, '0'));
    _exit(exhausted && lease && !none ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

// Two runs finish the same node at once (their barriers meet) and both store its key: one
// entry, whole, that a third run restores; no temporaries left.
TEST_F(CacheAdminTest, TwoRunsWritingTheSameKeyKeepOneWholeEntry) {
  const std::string g =
      "cmpflow: 1\nname: w\nnodes:\n  b: {type: test.Barrier, params: {name: "
      "same-key, parties: 2}}\n  a: {type: test.Add, inputs: {a: b.out, b: "
      "b.out}}\noutputs: {a: a.sum}\n";
  RunResult r1, r2;
  std::thread t1([&] { r1 = run(g); });
  std::thread t2([&] { r2 = run(g); });
  t1.join();
  t2.join();
  ASSERT_TRUE(r1.ok) << r1.error;
  ASSERT_TRUE(r2.ok) << r2.error;
  EXPECT_EQ(list_cache(cache_).entries.size(), 2u);
  EXPECT_TRUE(fs::is_empty(cache_ / "tmp"));
  ran();
  const RunResult r3 = run(g);
  ASSERT_TRUE(r3.ok) << r3.error;
  EXPECT_EQ(r3.report("a")->status, NodeReport::kRestored);
  EXPECT_EQ(int_output(r3, "a"), 2);
  EXPECT_TRUE(ran().empty());
}

// The same, as two processes.
TEST_F(CacheAdminTest, TwoProcessesWritingTheSameKeysBothSucceed) {
  TempDir d;
  const auto g = d.write("g.yaml", chain(5)).string();
  const std::string cmd = std::string(CMPFLOW_BINARY) + " run " + g + " --quiet" + cache_arg() +
                          " --plugin-path " + CMPFLOW_TEST_PLUGIN_ROOT + "/good --out ";
  const std::string both = cmd + (dir_ / "r1").string() + " & p1=$!; " + cmd +
                           (dir_ / "r2").string() + " & p2=$!; wait $p1 && wait $p2";
  EXPECT_EQ(std::system(("bash -c '" + both + "' >/dev/null 2>&1").c_str()), 0);
  EXPECT_EQ(list_cache(cache_).entries.size(), 4u);
  EXPECT_TRUE(fs::is_empty(cache_ / "tmp"));
  const RunResult r = run(chain(5));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.report("a")->status, NodeReport::kRestored);
}

pid_t dead_pid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

// Item 7: a temp whose writer (a process of this machine) is dead goes at the next start, not
// after an hour; a live writer's stays; other machines' keep the hour rule.
TEST_F(CacheAdminTest, TempsOfDeadWritersGoAtTheNextStart) {
  const std::string key(64, 'e');
  const std::string me = cache::machine_tag();
  const auto make = [&](const std::string& name) {
    const fs::path p = cache_ / "tmp" / name;
    fs::create_directories(p);
    std::ofstream(p / "out_0.bin") << "partial";
    return p;
  };
  const fs::path dead = make(key + "." + me + "." + std::to_string(dead_pid()) + ".0");
  const fs::path pruned = make("pruned." + me + "." + std::to_string(dead_pid()) + ".3");
  const fs::path live = make(key + "." + me + "." + std::to_string(getpid()) + ".1");
  const fs::path other_new = make(key + ".elsewhere-1." + std::to_string(dead_pid()) + ".2");
  const fs::path other_old = make(key + ".elsewhere-1.12345.4");
  fs::last_write_time(other_old, fs::file_time_type::clock::now() - std::chrono::hours(2));
  EXPECT_EQ(cache::temp_path(cache_, "k")
                .filename()
                .string()
                .rfind("k." + me + "." + std::to_string(getpid()) + ".", 0),
            0u);

  const RunResult r = run(chain(1));
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(pruned));  // a prune killed while deleting
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other_new));
  EXPECT_FALSE(fs::exists(other_old));
  const CliOut du = cli("cache du" + cache_arg());
  EXPECT_THAT(du.text, HasSubstr("temporaries (writes under way, or left by killed runs): 2"));
}

}  // namespace
}  // namespace cmpflow::test
