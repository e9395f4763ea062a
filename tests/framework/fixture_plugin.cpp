// The test plugin: small domain-free nodes that the framework tests wire into graphs.
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <thread>

#include <cmpflow/archive.hpp>
#include <cmpflow/hash.hpp>
#include <cmpflow/plugin.hpp>

namespace {

using cmpflow::Context;
using cmpflow::Contract;
using cmpflow::Port;

// Appends the node id to $CMPFLOW_TEST_LOG, so tests can count what actually ran.
void record(const Context& ctx) {
  if (const char* f = std::getenv("CMPFLOW_TEST_LOG")) {
    static std::mutex m;
    std::lock_guard<std::mutex> l(m);
    std::ofstream(f, std::ios::app) << ctx.node_id() << "\n";
  }
}

class Const : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Const", "Emits an integer")
        .output("out", "Int", Port::kValue, "the value")
        .param_int("value", 0, -1000000, 1000000, "what to emit")
        .param_float("scale", 1.0, 0.0, 10.0, "unused; a float param to validate")
        .param_bool("flag", false, "unused; a bool param to validate")
        .param_choice("mode", "fast", {"fast", "slow"}, "unused; a choice param")
        .param_floats("list", {1.0, 2.0}, "unused; a list param");
  }
  void process(Context& ctx) override {
    record(ctx);
    ctx.out<std::int64_t>("out", ctx.params().get_int("value"));
  }
};

// Emits the size of a data file; the file's content is part of its cache key (a fingerprint).
class FileSize : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.FileSize", "Emits a file's size in bytes")
        .output("out", "Int", Port::kValue, "the size")
        .param_string("file", "", "the file read")
        .fingerprint([](const cmpflow::Params& p) {
          return cmpflow::sha256_file(p.get_string("file"));
        });
  }
  void process(Context& ctx) override {
    record(ctx);
    std::ifstream in(ctx.params().get_string("file"), std::ios::binary | std::ios::ate);
    ctx.out<std::int64_t>("out", static_cast<std::int64_t>(in.tellg()));
  }
};

class Add : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Add", "Adds two integers")
        .input("a", "Int", Port::kValue, "left")
        .optional_input("b", "Int", Port::kValue, "right (0 when unwired)")
        .output("sum", "Int", Port::kValue, "a + b");
  }
  void process(Context& ctx) override {
    record(ctx);
    const std::int64_t b = ctx.has_input("b") ? ctx.in<std::int64_t>("b") : 0;
    ctx.out<std::int64_t>("sum", ctx.in<std::int64_t>("a") + b);
  }
};

class Text : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Text", "Emits a string")
        .output("out", "String", Port::kValue, "the text")
        .param_string("text", "hello", "what to emit");
  }
  void process(Context& ctx) override { ctx.out<std::string>("out", ctx.params().get_string("text")); }
};

// Writes `text` to `file` in its artifacts (an output_file param: check keeps it inside).
class WriteFile : public cmpflow::Node {
 public:
  struct Opts {
    std::string file = "out.txt";
    std::string text = "written";
  };
  static Contract contract() {
    return Contract("test.WriteFile", "Writes a text file into its artifacts")
        .output("path", "String", Port::kValue, "the file written")
        .param("file", &Opts::file, "the file, relative to the node's artifacts")
        .output_file()
        .param("text", &Opts::text, "its content");
  }
  void process(Context& ctx) override {
    const auto& o = ctx.options<Opts>();
    const std::filesystem::path p = ctx.artifacts_dir() / o.file;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << o.text;
    ctx.out<std::string>("path", p.string());
  }
};

class Upper : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Upper", "Upper-cases a string")
        .input("text", "String", Port::kValue, "input")
        .output("out", "String", Port::kValue, "upper case");
  }
  void process(Context& ctx) override {
    std::string s = ctx.in<std::string>("text");
    for (auto& c : s) c = static_cast<char>(std::toupper(c));
    ctx.out<std::string>("out", s);
  }
};

class Source : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Source", "Emits 0..count-1, one per tick")
        .output("out", "Int", Port::kStream, "the tick index")
        .param_int("count", 5, 0, 1000000, "ticks")
        .reentrant();
  }
  void open(Context& ctx) override {
    record(ctx);
    ctx.set_ticks(ctx.params().get_int("count"));
  }
  void process(Context& ctx) override { ctx.out<std::int64_t>("out", ctx.tick()); }
};

class Map : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Map", "x -> 2x + offset")
        .input("x", "Int", Port::kStream, "packets")
        .optional_input("offset", "Int", Port::kStream, "added to every packet (a side input)")
        .output("y", "Int", Port::kStream, "2x + offset")
        .param_int("fail_at", -1, -1, 1000000, "throw on this tick (-1: never)")
        .reentrant();
  }
  void process(Context& ctx) override {
    if (ctx.tick() == ctx.params().get_int("fail_at")) throw cmpflow::Error("bad packet");
    const std::int64_t off = ctx.has_input("offset") ? ctx.in<std::int64_t>("offset") : 0;
    ctx.out<std::int64_t>("y", 2 * ctx.in<std::int64_t>("x") + off);
  }
};

class Seeds : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Seeds", "Emits a random number per tick from the tick's seed")
        .output("out", "Int", Port::kStream, "a draw")
        .param_int("count", 8, 0, 100000, "ticks")
        .reentrant();
  }
  void open(Context& ctx) override { ctx.set_ticks(ctx.params().get_int("count")); }
  void process(Context& ctx) override {
    auto rng = ctx.rng();
    ctx.out<std::int64_t>("out", static_cast<std::int64_t>(rng() >> 2));
  }
};

class Sum : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Sum", "Sums a stream (an aggregating node)")
        .input("x", "Int", Port::kStream, "packets")
        .output("sum", "Int", Port::kValue, "their sum")
        .output("order", "String", Port::kValue, "the ticks in the order they were seen");
  }
  void process(Context& ctx) override {
    record(ctx);
    sum_ += ctx.in<std::int64_t>("x");
    order_ += std::to_string(ctx.tick()) + " ";
  }
  void close(Context& ctx) override {
    ctx.out<std::int64_t>("sum", sum_);
    ctx.out<std::string>("order", order_);
  }

 private:
  std::int64_t sum_ = 0;
  std::string order_;
};

// Nodes that wait until `parties` of them have arrived: they can only all finish if they run at
// the same time. Proves parallelism without timing.
class Barrier : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Barrier", "Waits until `parties` barrier nodes run at once")
        .output("out", "Int", Port::kValue, "1")
        .param_string("name", "b", "barrier name")
        .param_int("parties", 2, 1, 64, "how many must meet")
        .param_float("timeout", 10.0, 0.0, 60.0, "seconds before giving up");
  }
  void process(Context& ctx) override {
    static std::mutex m;
    static std::condition_variable cv;
    static std::map<std::string, int> arrived;
    std::unique_lock<std::mutex> l(m);
    const std::string name = ctx.params().get_string("name");
    const int parties = static_cast<int>(ctx.params().get_int("parties"));
    ++arrived[name];
    cv.notify_all();
    const auto timeout = std::chrono::duration<double>(ctx.params().get_float("timeout"));
    if (!cv.wait_for(l, timeout, [&] { return arrived[name] >= parties; })) {
      throw cmpflow::Error("barrier '" + name + "' timed out: the nodes did not run in parallel");
    }
    ctx.out<std::int64_t>("out", 1);
  }
};

class Fail : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Fail", "Throws")
        .optional_input("after", "Int", Port::kValue, "run after this")
        .output("out", "Int", Port::kValue, "never")
        .param_string("message", "boom", "the error");
  }
  void process(Context& ctx) override { throw cmpflow::Error(ctx.params().get_string("message")); }
};

// Runs until asked to stop. Used for first-error and SIGINT tests.
class Stall : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Stall", "Waits until the run stops")
        .output("out", "Int", Port::kValue, "never")
        .param_float("max_seconds", 20.0, 0.0, 60.0, "safety limit");
  }
  void process(Context& ctx) override {
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start <
           std::chrono::duration<double>(ctx.params().get_float("max_seconds"))) {
      ctx.throw_if_stopped();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ctx.out<std::int64_t>("out", 0);
  }
};

class Spin : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Spin", "Burns CPU for about `ms` milliseconds (benchmarks)")
        .output("out", "Int", Port::kValue, "a checksum")
        .param_float("ms", 10.0, 0.0, 10000.0, "CPU time");
  }
  void process(Context& ctx) override {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration<double, std::milli>(ctx.params().get_float("ms"));
    std::uint64_t x = 1;
    while (std::chrono::steady_clock::now() < end) {
      for (int i = 0; i < 1000; ++i) x = x * 6364136223846793005ull + 1442695040888963407ull;
    }
    ctx.out<std::int64_t>("out", static_cast<std::int64_t>(x & 0xffff));
  }
};

class Clock : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Clock", "Emits the time: never cached")
        .output("out", "Int", Port::kValue, "nanoseconds")
        .uncacheable();
  }
  void process(Context& ctx) override {
    record(ctx);
    ctx.out<std::int64_t>(
        "out", std::chrono::steady_clock::now().time_since_epoch().count());
  }
};

// A type without a serializer.
struct Blob {
  int x = 0;
};
class MakeBlob : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.MakeBlob", "Emits a Blob (a type that cannot be cached)")
        .output("out", "Blob", Port::kValue, "a blob");
  }
  void process(Context& ctx) override {
    record(ctx);
    ctx.out<Blob>("out", Blob{7});
  }
};

class ReadBlob : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.ReadBlob", "Reads a Blob")
        .input("in", "Blob", Port::kValue, "a blob")
        .output("out", "Int", Port::kValue, "its x");
  }
  void process(Context& ctx) override {
    record(ctx);
    ctx.out<std::int64_t>("out", ctx.in<Blob>("in").x);
  }
};

class Ticks : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Ticks", "Checks its tick order is sequential (not reentrant)")
        .input("x", "Int", Port::kStream, "packets")
        .output("y", "Int", Port::kStream, "the same");
  }
  void process(Context& ctx) override {
    if (ctx.tick() != expected_) throw cmpflow::Error("ticks out of order");
    ++expected_;
    ctx.out<std::int64_t>("y", ctx.in<std::int64_t>("x"));
  }

 private:
  std::int64_t expected_ = 0;
};

class Own : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.OwnThread", "Reports whether it runs off the pool")
        .output("out", "Int", Port::kValue, "1")
        .own_thread();
  }
  void process(Context& ctx) override { ctx.out<std::int64_t>("out", 1); }
};

}  // namespace

// Emits the run's thread count: its output depends on --threads, and its contract says so.
class Threads : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Threads", "Emits ctx.threads()")
        .output("out", "Int", Port::kValue, "the thread count")
        .depends_on_threads();
  }
  void process(Context& ctx) override { ctx.out<std::int64_t>("out", ctx.threads()); }
};

// A node that owns its threads, like a torch training: it waits `ms` and emits ctx.threads() and
// when it started and ended (steady clock, ns), so tests see which such nodes ran at once.
class Cores : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.Cores", "Waits `ms` on a thread of its own; emits ctx.threads() and when")
        .optional_input("after", "Int", Port::kValue, "run after this")
        .output("threads", "Int", Port::kValue, "ctx.threads()")
        .output("start", "Int", Port::kValue, "steady-clock nanoseconds at the start")
        .output("end", "Int", Port::kValue, "steady-clock nanoseconds at the end")
        .param_float("ms", 50.0, 0.0, 10000.0, "how long it runs")
        .param_bool("fail", false, "throw instead of emitting")
        .own_thread()
        .depends_on_threads()
        .uncacheable();
  }
  void process(Context& ctx) override {
    const auto now = [] { return std::chrono::steady_clock::now().time_since_epoch().count(); };
    const std::int64_t start = now();
    std::this_thread::sleep_for(
        std::chrono::duration<double, std::milli>(ctx.params().get_float("ms")));
    if (ctx.params().get_bool("fail")) throw cmpflow::Error("failed on purpose");
    ctx.out<std::int64_t>("threads", ctx.threads());
    ctx.out<std::int64_t>("start", start);
    ctx.out<std::int64_t>("end", now());
  }
};

// test.Cores as a stream source: ticks of `ms` each, from open (start) to close (end).
class CoreTicks : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.CoreTicks", "Emits `count` ticks of `ms` each on a thread of its own")
        .output("x", "Int", Port::kStream, "ctx.threads(), per tick")
        .output("start", "Int", Port::kValue, "steady-clock nanoseconds at open()")
        .output("end", "Int", Port::kValue, "steady-clock nanoseconds at close()")
        .param_int("count", 3, 0, 1000, "ticks")
        .param_float("ms", 10.0, 0.0, 10000.0, "each tick's duration")
        .own_thread()
        .depends_on_threads()
        .uncacheable();
  }
  void open(Context& ctx) override {
    start_ = std::chrono::steady_clock::now().time_since_epoch().count();
    ctx.set_ticks(ctx.params().get_int("count"));
  }
  void process(Context& ctx) override {
    std::this_thread::sleep_for(
        std::chrono::duration<double, std::milli>(ctx.params().get_float("ms")));
    ctx.out<std::int64_t>("x", ctx.threads());
  }
  void close(Context& ctx) override {
    ctx.out<std::int64_t>("start", start_);
    ctx.out<std::int64_t>("end", std::chrono::steady_clock::now().time_since_epoch().count());
  }

 private:
  std::int64_t start_ = 0;
};

// A value that is a file (as a dataset or a model is): its serializer attaches the file.
struct TestFile {
  std::string path;
};

// Writes `text` into <artifacts>/value.txt (carried by its output) and <artifacts>/extra.txt
// (an artifact only); declares a cost, so that a run over many ranks places it.
class MakeFile : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.MakeFile", "Writes a file and emits it (declared cost: 5 s)")
        .output("file", "TestFile", Port::kValue, "the file")
        .param_string("text", "hello", "its content")
        .cost(5);
  }
  void process(Context& ctx) override {
    record(ctx);
    const auto dir = ctx.artifacts_dir();
    std::ofstream(dir / "value.txt") << ctx.params().get_string("text");
    std::ofstream(dir / "extra.txt") << "extra " << ctx.params().get_string("text");
    ctx.out<TestFile>("file", TestFile{(dir / "value.txt").string()});
  }
};

class ReadFile : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.ReadFile", "Emits a TestFile's content")
        .input("file", "TestFile", Port::kValue, "the file")
        .output("text", "String", Port::kValue, "its content");
  }
  void process(Context& ctx) override {
    std::ifstream in(ctx.in<TestFile>("file").path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ctx.out<std::string>("text", text);
  }
};

// A stream of files: tick t writes <artifacts>/tick<t>.txt ("tick <t> of <text>") and emits it
// (reentrant: a run over many ranks shares the ticks, and their files travel with the packets).
class FileTicks : public cmpflow::Node {
 public:
  struct Opts {
    std::int64_t count = 10;
    std::string text = "files";
  };
  static Contract contract() {
    return Contract("test.FileTicks", "Emits one file per tick")
        .output("file", "TestFile", Port::kStream, "the tick's file")
        .param("count", &Opts::count, 0, 100000, "ticks")
        .param("text", &Opts::text, "what each file says after its tick")
        .reentrant();
  }
  void open(Context& ctx) override { ctx.set_ticks(ctx.options<Opts>().count); }
  void process(Context& ctx) override {
    const auto path = ctx.artifacts_dir() / ("tick" + std::to_string(ctx.tick()) + ".txt");
    std::ofstream(path) << "tick " << ctx.tick() << " of " << ctx.options<Opts>().text;
    ctx.out<TestFile>("file", TestFile{path.string()});
  }
};

// The files of a stream, their contents joined in tick order (an aggregating node), also
// written to <artifacts>/joined.txt.
class JoinFiles : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.JoinFiles", "Joins the contents of a stream of files")
        .input("file", "TestFile", Port::kStream, "the files")
        .output("text", "String", Port::kValue, "their contents, one per line, in tick order");
  }
  void process(Context& ctx) override {
    std::ifstream in(ctx.in<TestFile>("file").path);
    text_ += std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text_ += "\n";
  }
  void close(Context& ctx) override {
    std::ofstream(ctx.artifacts_dir() / "joined.txt") << text_;
    ctx.out<std::string>("text", text_);
  }

 private:
  std::string text_;
};

// A stream source whose ticks each take `ms` of sleep (reentrant: a run over many ranks shares
// them), emitting the tick index.
class SlowSource : public cmpflow::Node {
 public:
  static Contract contract() {
    return Contract("test.SlowSource", "Emits 0..count-1, each tick after `ms` milliseconds")
        .output("out", "Int", Port::kStream, "the tick index")
        .param_int("count", 10, 0, 1000000, "ticks")
        .param_float("ms", 10.0, 0.0, 100000.0, "each tick's sleep")
        .reentrant();
  }
  void open(Context& ctx) override { ctx.set_ticks(ctx.params().get_int("count")); }
  void process(Context& ctx) override {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration<double, std::milli>(ctx.params().get_float("ms"));
    while (std::chrono::steady_clock::now() < end && !ctx.stop_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ctx.throw_if_stopped();
    ctx.out<std::int64_t>("out", ctx.tick());
  }
};

CMPFLOW_PLUGIN("test", "1.0.0", r) {
  // What a plugin's libraries run on, for the manifest; CMPFLOW_TEST_ENV_WARNING makes it warn.
  r.add_environment([] {
    const char* warn = std::getenv("CMPFLOW_TEST_ENV_WARNING");
    return std::vector<cmpflow::EnvironmentFact>{{"fixture_library", "1.2.3", ""},
                                                 {"fixture_blas", "slow", warn ? warn : ""}};
  });
  r.add_node<Const>();
  r.add_node<Add>();
  r.add_node<FileSize>();
  r.add_node<Text>();
  r.add_node<Upper>();
  r.add_node<WriteFile>();
  r.add_node<Source>();
  r.add_node<Map>();
  r.add_node<Seeds>();
  r.add_node<Sum>();
  r.add_node<Barrier>();
  r.add_node<Fail>();
  r.add_node<Stall>();
  r.add_node<Spin>();
  r.add_node<Clock>();
  r.add_node<MakeBlob>();
  r.add_node<ReadBlob>();
  r.add_node<Ticks>();
  r.add_node<Own>();
  r.add_node<Threads>();
  r.add_node<Cores>();
  r.add_node<CoreTicks>();
  r.add_type<Blob>("Blob", "a test type without a serializer");
  r.add_type<TestFile>(
      "TestFile", "a file (the test plugin's)",
      [](const TestFile& f, cmpflow::OutArchive& a) { a.attach_file(f.path, "value.txt"); },
      [](cmpflow::InArchive& a) { return TestFile{a.file("value.txt").string()}; });
  r.add_node<MakeFile>();
  r.add_node<ReadFile>();
  r.add_node<SlowSource>();
  r.add_node<FileTicks>();
  r.add_node<JoinFiles>();
}
