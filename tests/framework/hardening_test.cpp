// Hardening (issue 17): each case that crashed, escaped or went silently wrong, with what it
// does now — a clear error naming where and what, before anything runs where it can be.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

#include "helpers.hpp"

namespace cmpflow::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const char* kOk = "cmpflow: 1\nname: ok\nnodes:\n  c: {type: test.Const, params: {value: 3}}\n";

TEST(Hardening, ThreadsOutsideOneTo256AreRefused) {
  TempDir dir;
  const auto g = dir.write("ok.yaml", kOk).string();
  for (const std::string bad : {"0", "257", "100000", "4294967297", "-1", "2x"}) {
    const auto r = cli("run " + g + " --no-cache --threads " + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_THAT(r.text, HasSubstr("--threads expects an integer in [1, 256], got '" + bad + "'"));
  }
}

TEST(Hardening, OptionsTakeTheEqualsFormAndMeanSomethingToTheirCommand) {
  TempDir dir;
  const auto g = dir.write("ok.yaml", kOk).string();
  const auto out = (dir.path() / "run").string();
  EXPECT_EQ(cli("run " + g + " --no-cache --threads=2 --out=" + out).code, 0);
  EXPECT_TRUE(fs::exists(fs::path(out) / "manifest.yaml"));
  const auto check = cli("check " + g + " --threads 3");
  EXPECT_EQ(check.code, 2);
  EXPECT_THAT(check.text, HasSubstr("option --threads means nothing to `cmpflow check`"));
  EXPECT_THAT(cli("run " + g + " --no-cache=yes").text, HasSubstr("--no-cache takes no value"));
}

TEST(Hardening, ACacheThatIsAFileAndATraceInAMissingDirectoryAreRefused) {
  TempDir dir;
  const auto g = dir.write("ok.yaml", kOk).string();
  const auto file = dir.write("not-a-dir", "x").string();
  const auto c = cli("run " + g + " --cache " + file);
  EXPECT_EQ(c.code, 2);
  EXPECT_THAT(c.text, HasSubstr("is a file, not a directory"));
  const auto t = cli("run " + g + " --no-cache --trace " + (dir.path() / "no" / "t.json").string());
  EXPECT_EQ(t.code, 2);
  EXPECT_THAT(t.text, HasSubstr("does not exist"));
}

TEST(Hardening, TheManifestRecordsTheInstructionSetAndWhatPluginsRunOn) {
  TempDir dir;
  const auto g = dir.write("ok.yaml", kOk).string();
  const auto out = dir.path() / "run";
  ASSERT_EQ(cli("run " + g + " --no-cache --out " + out.string()).code, 0);
  const std::string manifest = read_text(out / "manifest.yaml");
  EXPECT_THAT(manifest, HasSubstr("  instruction_set: "));
  EXPECT_THAT(manifest, HasSubstr("environment:\n  test:\n    fixture_library: 1.2.3\n"
                                  "    fixture_blas: slow\n"));
  ::setenv("CMPFLOW_TEST_ENV_WARNING", "the fixture BLAS is slow", 1);
  const auto warned = cli("run " + g + " --no-cache --out " + (dir.path() / "run2").string());
  ::unsetenv("CMPFLOW_TEST_ENV_WARNING");
  EXPECT_EQ(warned.code, 0);
  EXPECT_THAT(warned.text, HasSubstr("[run] warning: test: the fixture BLAS is slow"));
}

TEST(Hardening, ARestoreFromAnotherInstructionSetIsExplained) {
  TempDir dir;
  // c is restored for s, which --rerun runs again.
  const auto g = dir.write("two.yaml", "cmpflow: 1\nname: two\nnodes:\n"
                                       "  c: {type: test.Const, params: {value: 3}}\n"
                                       "  s: {type: test.Add, inputs: {a: c.out}}\n").string();
  const auto cache = dir.path() / "cache";
  const std::string out = " --out " + (dir.path() / "run").string();
  ASSERT_EQ(cli("run " + g + " --cache " + cache.string() + out).code, 0);
  int entries = 0;
  for (const auto& f : fs::recursive_directory_iterator(cache)) {
    if (f.path().filename() != "meta.yaml") continue;
    ++entries;
    std::string meta = read_text(f.path());
    EXPECT_THAT(meta, HasSubstr("made_on:"));
    EXPECT_THAT(meta, HasSubstr("test.fixture_library: 1.2.3"));
    const auto at = meta.find("instruction_set: ");
    ASSERT_NE(at, std::string::npos);
    meta.replace(at, meta.find('\n', at) - at, "instruction_set: x86-64-v9 imaginary");
    std::ofstream(f.path(), std::ios::trunc) << meta;
  }
  ASSERT_EQ(entries, 2);
  const auto r = cli("run " + g + " --cache " + cache.string() + " --explain --rerun s --out " +
                     (dir.path() / "run2").string());
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.text, HasSubstr("made on another instruction set (x86-64-v9 imaginary, this machine"));
  EXPECT_THAT(r.text, HasSubstr("valid results, not bit-identical"));
}

// A node with a known schedule: 30 s of set-up, then twenty steps of 50 s. The remaining time
// must be the pace of the steps times the steps left — not the set-up, not a patience bound.
TEST(Hardening, TheRemainingTimeIsThePaceTimesTheWorkLeft) {
  std::ostringstream out;
  double now = 1000;
  auto sink = make_console_progress(out, false, 0.0, [&] { return now; });
  now += 30;  // set-up, before the node's measured work
  sink->progress("train", 0, 20, "epoch 1/20");
  EXPECT_THAT(out.str(), Not(HasSubstr("left")));  // no pace yet
  for (int k = 1; k <= 20; ++k) {
    now += 50;
    out.str("");
    sink->progress("train", k, 20, "epoch " + std::to_string(k));
    if (k == 1) {
      EXPECT_THAT(out.str(), HasSubstr("1/20 (5%) ~15m50s left"));
    } else if (k == 12) {
      EXPECT_THAT(out.str(), HasSubstr("12/20 (60%) ~6m40s left"));
    } else if (k == 20) {
      EXPECT_THAT(out.str(), Not(HasSubstr("left")));
    }
  }
  EXPECT_EQ(format_remaining(45), "45s");
  EXPECT_EQ(format_remaining(400), "6m40s");
  EXPECT_EQ(format_remaining(7500), "2h05m");
}

// Every name and path a graph's author or the command line controls, tried for an escape: the
// graph name, node ids, a param naming a file the node writes (given directly, through an arg,
// through --set of the arg and of the param), as "../", absolute and nested "a/../../" paths.
// Each is refused before anything runs, and nothing appears outside the run directory and the
// cache; the same graph with a plain file name writes it where it belongs (the control).
TEST(Hardening, NoNameOrPathEscapesTheRunDirectoryAndTheCache) {
  TempDir dir;
  const fs::path work = dir.path() / "work";
  const fs::path outside = dir.path() / "outside";
  fs::create_directories(work);
  const std::string run = " --out " + (work / "run").string() + " --cache " + (work / "cache").string();
  const auto graph = [&](const std::string& name, const std::string& id, const std::string& file) {
    return "cmpflow: 1\nname: " + name + "\nargs: {f: \"" + file + "\"}\nnodes:\n  " + id +
           ": {type: test.WriteFile, params: {file: \"${f}\"}}\n";
  };
  const std::string abs = (outside / "x.txt").string();
  struct Attack {
    std::string name, id, file, sets;
  };
  std::vector<Attack> attacks;
  for (const std::string bad : {"../outside", "/abs", "a/../../outside", "..", "."}) {
    attacks.push_back({bad, "w", "ok.txt", ""});
    attacks.push_back({"g", bad, "ok.txt", ""});
  }
  for (const std::string& bad : std::vector<std::string>{"../../../outside/x.txt", abs,
                                "a/../../../../outside/x.txt", "..",
                                "sub/../../../outside/x.txt"}) {
    attacks.push_back({"g", "w", bad, ""});                          // in the graph (via ${f})
    attacks.push_back({"g", "w", "ok.txt", " --set f=" + bad});      // --set of the arg
    attacks.push_back({"g", "w", "ok.txt", " --set w.file=" + bad});  // --set of the param
  }
  for (const auto& a : attacks) {
    const auto g = dir.write("g.yaml", graph(a.name, a.id, a.file));
    const auto r = cli("run " + g.string() + run + a.sets);
    EXPECT_EQ(r.code, 2) << a.name << " " << a.id << " " << a.file << a.sets << "\n" << r.text;
    EXPECT_FALSE(fs::exists(outside)) << a.name << " " << a.id << " " << a.file << a.sets;
    EXPECT_FALSE(fs::exists(work / "run")) << "ran: " << a.name << " " << a.id << " " << a.file;
  }
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    const auto rel = fs::relative(e.path(), dir.path()).string();
    EXPECT_TRUE(rel == "g.yaml" || rel == "work" || rel.rfind("work/cache", 0) == 0) << rel;
  }
  // The control: a plain nested name is written inside the node's artifacts.
  const auto g = dir.write("g.yaml", graph("g", "w", "sub/ok.txt"));
  ASSERT_EQ(cli("run " + g.string() + run).code, 0);
  EXPECT_EQ(read_text(work / "run" / "w" / "sub" / "ok.txt"), "written");
}

TEST(Hardening, NodeIdsAndGraphNamesArePlain) {
  TempDir dir;
  const auto slash = dir.write("a.yaml", "cmpflow: 1\nname: a\nnodes:\n  /x: {type: test.Const}\n");
  EXPECT_THAT(cli("check " + slash.string()).text,
              HasSubstr("node id '/x' contains '/' (U+002F); use ASCII letters, digits"));
  const auto up = dir.write("b.yaml", "cmpflow: 1\nname: ../up\nnodes:\n  c: {type: test.Const}\n");
  const auto r = cli("check " + up.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.text, HasSubstr("graph name '../up' contains '.' (U+002E)"));
  // A Cyrillic 'а' looks like an ASCII 'a': refused by what it is.
  const auto look = dir.write("c.yaml", "cmpflow: 1\nname: c\nnodes:\n  \xd0\xb0: {type: test.Const}\n");
  EXPECT_THAT(cli("check " + look.string()).text, HasSubstr("(U+0430)"));
}

TEST(Hardening, AnOverlayThatMergesIntoAMissingIdSaysSo) {
  TempDir dir;
  dir.write("base.yaml", "cmpflow: 1\nname: base\nnodes:\n  square: {type: test.Const}\n");
  const auto child = dir.write(
      "child.yaml", "cmpflow: 1\nextends: base.yaml\nname: child\nnodes:\n  sqare: {params: {value: 2}}\n");
  const auto r = cli("check " + child.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.text, HasSubstr("child.yaml:5:3: error: node 'sqare' has no 'type', and the graphs "
                                "it overlays have no node 'sqare' to merge into (did you mean "
                                "'square'?)"));
}

TEST(Hardening, AnIntegerBeyond64BitsSaysSo) {
  const std::string e = errors("cmpflow: 1\nname: t\nnodes:\n  c: {type: test.Const, params: "
                               "{value: 1234567890123456789012345678901}}\n");
  EXPECT_THAT(e, HasSubstr("is out of range"));
  EXPECT_THAT(e, HasSubstr("beyond a 64-bit integer"));
}

class CacheHardening : public ::testing::Test {
 protected:
  RunResult run(const std::string& yaml, std::vector<std::string> rerun = {}) {
    RunOptions o;
    o.cache_dir = dir_.path() / "cache";
    o.rerun = std::move(rerun);
    return session().run(graph(yaml), o);
  }
  fs::path only(const std::string& name) {
    for (const auto& e : fs::recursive_directory_iterator(dir_.path() / "cache")) {
      if (e.path().filename() == name) return e.path();
    }
    return {};
  }
  TempDir dir_;
};

const char* kStream =
    "cmpflow: 1\nname: s\nnodes:\n  src: {type: test.Source, params: {count: 5}}\n"
    "  sum: {type: test.Sum, inputs: {x: src.out}}\noutputs: {sum: sum.sum}\n";
// The same with one more consumer of the stream, so that `src` is restored (not skipped).
const char* kMore =
    "cmpflow: 1\nname: s\nnodes:\n  src: {type: test.Source, params: {count: 5}}\n"
    "  sum: {type: test.Sum, inputs: {x: src.out}}\n  more: {type: test.Sum, inputs: {x: src.out}}\n"
    "outputs: {sum: sum.sum}\n";

TEST_F(CacheHardening, ANegativeTickCountIsAnErrorNotACrash) {
  ASSERT_TRUE(run(kStream).ok);
  for (const auto& e : fs::recursive_directory_iterator(dir_.path() / "cache")) {
    if (e.path().filename() != "meta.yaml") continue;
    std::ifstream in(e.path());
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto at = text.find("ticks: 5");
    // src's entry only: sum's says 5 ticks too, and which restore fails first is not fixed.
    if (at == std::string::npos || text.find("node: src\n") == std::string::npos) continue;
    text.replace(at, 8, "ticks: -7");
    std::ofstream(e.path()) << text;
  }
  const auto r = run(kMore);
  ASSERT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("says -7 ticks; rebuild it with --rerun src"));
}

TEST_F(CacheHardening, AFlippedBitIsFoundAndRerunReplacesTheEntry) {
  ASSERT_TRUE(run(kStream).ok);
  const fs::path bin = only("out_0.bin");
  ASSERT_FALSE(bin.empty());
  {
    std::fstream f(bin, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(9);
    f.put('\x5a');  // same size, other bytes
  }
  const std::string more = kMore;
  const auto bad = run(more);
  ASSERT_FALSE(bad.ok);
  EXPECT_THAT(bad.error, HasSubstr("is corrupt (out_0.bin changed since it was written)"));
  EXPECT_THAT(bad.error, HasSubstr("--rerun"));
  const auto rebuilt = run(more, {"src", "sum"});
  ASSERT_TRUE(rebuilt.ok) << rebuilt.error;
  // A third consumer makes the rebuilt `src` entry be read: it is whole again.
  std::string third = more;
  third.insert(third.find("outputs:"), "  third: {type: test.Sum, inputs: {x: src.out}}\n");
  const auto again = run(third);
  ASSERT_TRUE(again.ok) << again.error;
  EXPECT_EQ(again.report("src")->status, NodeReport::kRestored);
  EXPECT_EQ(again.outputs.at("sum").value.get<std::int64_t>(), 10);
}

TEST(Hardening, ANodeWhoseResultDependsOnTheThreadCountHasItInItsKey) {
  const auto g = graph(
      "cmpflow: 1\nname: t\nnodes:\n  t: {type: test.Threads}\n  c: {type: test.Const}\n");
  const auto one = cache_keys(g, 1), two = cache_keys(g, 2);
  EXPECT_NE(one[g.index_of("t")], two[g.index_of("t")]);
  EXPECT_EQ(one[g.index_of("c")], two[g.index_of("c")]);
  TempDir dir;
  RunOptions o;
  o.cache_dir = dir.path() / "cache";
  o.threads = 1;
  ASSERT_EQ(session().run(g, o).outputs.size(), 0u);
  o.threads = 2;
  const auto r = session().run(g, o);
  EXPECT_EQ(r.report("t")->status, NodeReport::kRan);  // not restored from the 1-thread run
}

TEST(Hardening, AFileANodeWritesStaysInItsArtifacts) {
  EXPECT_EQ(output_file_problem("bars.png"), "");
  EXPECT_EQ(output_file_problem("figures/bars.png"), "");
  for (const std::string bad : {"", "/tmp/x.png", "../x.png", "a/../../x.png", "a//b.png", "./a.png",
                                "a/"}) {
    EXPECT_NE(output_file_problem(bad), "") << bad;
  }
  Session s({}, false);
  s.registry().register_in_process("files", [](Registrar& g) {
    struct Write : Node {
      struct Opts {
        std::string file = "out.txt";
      };
      static Contract contract() {
        return Contract("files.Write", "writes a file")
            .output("path", "String", Port::kValue, "where")
            .param("file", &Opts::file, "file name in the node's artifacts")
            .output_file();
      }
      void process(Context& ctx) override {
        ctx.out<std::string>("path", (ctx.artifacts_dir() / ctx.options<Opts>().file).string());
      }
    };
    g.add_node<Write>();
  });
  try {
    s.check_text("cmpflow: 1\nname: w\nnodes:\n  w: {type: files.Write, params: {file: ../../x}}\n",
                 {}, "w.yaml");
    FAIL() << "expected a GraphError";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("w.yaml:4:"));
    EXPECT_THAT(e.what(), HasSubstr("names a file the node writes, and may not have"));
  }
  EXPECT_NO_THROW(s.check_text(
      "cmpflow: 1\nname: w\nnodes:\n  w: {type: files.Write, params: {file: sub/x.txt}}\n"));
}

TEST(Hardening, DeepNestingSaysSo) {
  std::string yaml = "cmpflow: 1\nname: d\nnodes:\n  c: {type: test.Const, params: {value: ";
  yaml += std::string(5000, '[') + std::string(5000, ']') + "}}\n";
  EXPECT_THAT(errors(yaml), HasSubstr("nested too deep: more than 64 levels"));
}

// SIGINT and SIGTERM stop a run cleanly: the manifest says so, and the exit code is 128 + signal.
void stop_with(int sig, int expected) {
  TempDir dir;
  const auto g = dir.write("stall.yaml",
                           "cmpflow: 1\nname: stall\nnodes:\n  s: {type: test.Stall}\n");
  const auto out = dir.path() / "run";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string plugins = std::string(CMPFLOW_TEST_PLUGIN_ROOT) + "/good";
    execl(CMPFLOW_BINARY, CMPFLOW_BINARY, "run", g.c_str(), "--no-cache", "--quiet", "--out",
          out.c_str(), "--plugin-path", plugins.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && !fs::exists(out / "manifest.yaml"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), expected);
  std::ifstream in(out / "manifest.yaml");
  const std::string manifest((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(manifest, HasSubstr("status: interrupted"));
}

TEST(Hardening, SigintExits130AndSigtermExits143AfterCleanup) {
  stop_with(SIGINT, 130);
  stop_with(SIGTERM, 143);
}

}  // namespace
}  // namespace cmpflow::test
