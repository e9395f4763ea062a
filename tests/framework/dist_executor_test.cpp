// The executor over many ranks, seen from rank 0 with the other rank played by the test: a fake
// communicator of two ranks whose rank 1 "sends" the messages the test queued. What rank 0 does
// with well-formed messages (the packets of the ticks rank 1 ran, then its end), and that every
// malformed one (docs/distributed.md "What travels": read through validating readers) fails the
// run with a message saying what and where, without a crash.
//
// The wire format written here is the one of framework/src/scheduler_dist.cpp: a u32 kind
// (2: a tick's packets, 1: a tick count, 3: a node done, 4: a file, 5: the end), the node's
// index in graph order, then the kind's fields; values as their type's serializer writes them.
#include <deque>
#include <mutex>
#include <sstream>

#include "cmpflow/archive.hpp"
#include "cmpflow/comm.hpp"
#include "helpers.hpp"

namespace cmpflow::test {
namespace {

using ::testing::HasSubstr;

class FakeRank1 final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 2; }
  std::string describe() const override { return "rank 0 of 2 (a test)"; }
  void barrier() override {}
  void broadcast(Bytes&, int) override {}  // rank 0 is the root: its bytes stand
  std::vector<Bytes> all_gather(const Bytes& mine) override { return {mine, mine}; }
  void all_reduce_sum(std::span<float>) override {}
  void send(std::span<const std::uint8_t> bytes, int, std::uint32_t) override {
    std::lock_guard<std::mutex> l(m_);
    sent.emplace_back(bytes.begin(), bytes.end());
  }
  // The queued messages, in order; then the peer is gone (a CommError, as a lost rank's).
  Bytes recv(int, std::uint32_t, std::size_t max_bytes) override {
    std::lock_guard<std::mutex> l(m_);
    if (inbox.empty()) throw CommError("rank 1 is gone (the test has no more messages)");
    Bytes b = std::move(inbox.front());
    inbox.pop_front();
    if (b.size() > max_bytes) throw CommError("too long");
    return b;
  }
  void set_current_activity(const std::string&) override {}
  void abort(const std::string&) noexcept override {}
  void finish() override {}

  std::deque<Bytes> inbox;
  std::vector<Bytes> sent;

 private:
  std::mutex m_;
};

// ticks (node 0): 4 ticks shared by the 2 ranks (0 and 2 here, 1 and 3 on rank 1); sum (node 1)
// aggregates them on rank 0, so rank 0 waits for rank 1's packets of ticks 1 and 3.
const char* kGraph = R"(cmpflow: 1
name: two
nodes:
  ticks: {type: test.SlowSource, params: {count: 4, ms: 0}}
  sum: {type: test.Sum, inputs: {x: ticks.out}}
outputs: {sum: sum.sum, order: sum.order}
)";

std::string int_payload(std::int64_t v) {
  std::ostringstream os;
  OutArchive a(os);
  session().registry().type("Int").save(&v, a);
  return os.str();
}

// A tick's packets: `type` / `payload` for output `out` of node `node`.
Bytes tick(std::uint32_t node, std::uint64_t t, std::uint32_t out = 0, const std::string& type = "Int",
           std::string payload = "", std::vector<std::pair<std::string, std::string>> files = {}) {
  BytesWriter w;
  w.u32(2).u32(node).u64(t).u64(1).u32(out).string(type);
  w.string(payload.empty() ? int_payload(static_cast<std::int64_t>(t)) : payload);
  w.u64(files.size());
  for (const auto& [name, rel] : files) w.string(name).string(rel).u64(0);
  return w.take();
}

Bytes end() { return BytesWriter().u32(5).take(); }

// Several messages in one (kind 7), as a rank batches its ticks' packets.
Bytes batch(const std::vector<Bytes>& messages) {
  BytesWriter w;
  w.u32(7).u64(messages.size());
  for (const auto& m : messages) w.string(std::string(m.begin(), m.end()));
  return w.take();
}

RunResult run_with(FakeRank1& comm) {
  RunOptions o;
  o.threads = 1;
  o.comm = &comm;
  return session().run(graph(kGraph), o);
}

TEST(DistExecutor, BatchedPacketsArriveInTheirTicks) {
  FakeRank1 comm;
  comm.inbox = {batch({tick(0, 3), tick(0, 1)}), end()};
  const RunResult r = run_with(comm);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.outputs.at("sum").value.get<std::int64_t>(), 6);
  EXPECT_EQ(r.outputs.at("order").value.get<std::string>(), "0 1 2 3 ");
}

TEST(DistExecutor, PacketsFromTheOtherRankArriveInTheirTicks) {
  FakeRank1 comm;
  comm.inbox = {tick(0, 1), tick(0, 3), end()};
  const RunResult r = run_with(comm);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.outputs.at("sum").value.get<std::int64_t>(), 0 + 1 + 2 + 3);
  EXPECT_EQ(r.outputs.at("order").value.get<std::string>(), "0 1 2 3 ");  // in tick order
  EXPECT_EQ(r.report("ticks")->rank, -1);  // shared
  EXPECT_EQ(comm.sent.size(), 1u);         // its end: rank 1 needed nothing of rank 0
}

// Each malformed message: the run fails naming rank 1 and what was wrong; nothing crashes.
void expect_refused(std::deque<Bytes> inbox, const std::string& what) {
  FakeRank1 comm;
  comm.inbox = std::move(inbox);
  if (!what.starts_with("rank 1 is gone")) comm.inbox.push_back(end());  // as a live peer would
  const RunResult r = run_with(comm);
  EXPECT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("rank 1")) << r.error;
  EXPECT_THAT(r.error, HasSubstr(what)) << r.error;
}

TEST(DistExecutor, MalformedMessagesFailTheRunWithWhatWasWrong) {
  expect_refused({BytesWriter().u32(99).u32(0).take()}, "of an unknown kind 99");
  expect_refused({tick(7, 1)}, "names node 7");
  expect_refused({tick(0, 9)}, "an unexpected tick 9 of node 'ticks' (it has 4 ticks)");
  expect_refused({tick(0, 2)}, "an unexpected tick 2 of node 'ticks'");  // rank 0's own
  expect_refused({tick(0, 1), tick(0, 1)}, "an unexpected tick 1 of node 'ticks'");  // twice
  expect_refused({tick(0, 1, 0, "String")}, "a value of type 'String' for output 'out'");
  expect_refused({tick(0, 1, 0, "NoSuchType")}, "a value of type 'NoSuchType'");
  expect_refused({tick(0, 1, 3)}, "output 3 of node 'ticks' is not a stream output");
  expect_refused({BytesWriter().u32(2).u32(0).take()}, "the message rank 1 sent");  // truncated
  expect_refused({tick(0, 1, 0, "Int", "x")}, "is truncated");  // a payload cut short
  expect_refused({tick(0, 1, 0, "Int", "", {{"f", "../escape"}})}, "attached file 'f' (../escape)");
  expect_refused({tick(0, 1, 0, "Int", "", {{"../f", ""}})}, "attached file '../f'");
  expect_refused({BytesWriter().u32(1).u32(0).u64(4).take()}, "an unexpected tick count");
  expect_refused({BytesWriter().u32(3).u32(0).u64(0).u64(0).u64(0).take()},
                 "an unexpected 'done' of node 'ticks'");
  expect_refused({BytesWriter().u32(4).u32(0).string("../../etc/x").u64(1).take()},
                 "names the artifact '../../etc/x'");
  expect_refused({BytesWriter().u32(6).u64(1).take()}, "the trace rank 1 sent");  // trace: truncated
  expect_refused({batch({tick(0, 1), end()})}, "batches a message that is not a tick's");
  expect_refused({batch({tick(0, 1)}), batch({tick(0, 1)})}, "an unexpected tick 1");
  expect_refused({BytesWriter().u32(7).u64(1000000).take()}, "a batch of a bad count");
  expect_refused({}, "rank 1 is gone");  // the peer lost before its ticks came
}

}  // namespace
}  // namespace cmpflow::test
