// A rank of the c10d tests (tests/dist/dist_cases.sh), started by `cmpflow launch -n N --
// dist_peer SCENARIO` or by hand with RANK/WORLD_SIZE/MASTER_ADDR/MASTER_PORT:
//   collectives  barrier, broadcast from every root, all_gather of unequal lengths, all_reduce_sum,
//                tagged send/recv round a ring, checked against the values each rank computes
//   idle         rank 0 stays 60 s ("sleeping in the idle scenario"), the others wait for it:
//                a rank killed meanwhile makes the others exit 1 naming it
//   fail         rank 1 aborts just after the rendezvous: the others exit 1 naming it
//   oversized    rank 1 sends 100 bytes where rank 0 allows 10: refused, rank 0 aborts
// DIST_PEER_ODD_RANK=R with DIST_PEER_ODD=graph|plugins|no-token|other-token makes rank R differ.
// Prints "rank R: SCENARIO ok" and exits 0, or "rank R: error: ..." and exits 1.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <numeric>
#include <thread>

#include "cmpflow/c10d/c10d_communicator.hpp"

namespace {

using cmpflow::Bytes;

void expect(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("check failed: " + what);
}

template <class F>
void expect_refused(F f, const std::string& text) {
  try {
    f();
  } catch (const cmpflow::CommError& e) {
    expect(std::string(e.what()).find(text) != std::string::npos,
           "the error '" + std::string(e.what()) + "' says '" + text + "'");
    return;
  }
  expect(false, "refused with '" + text + "'");
}

Bytes pattern(std::size_t n, int seed) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(i * 31 + seed);
  return b;
}

void broadcasts(cmpflow::Communicator& c) {
  for (int root = 0; root < c.size(); ++root) {
    Bytes b = c.rank() == root ? pattern(1000 * root + 7, root) : pattern(3, 99);
    c.broadcast(b, root);
    expect(b == pattern(1000 * root + 7, root), "broadcast from root " + std::to_string(root));
  }
  Bytes empty;
  c.broadcast(empty, 0);
  expect(empty.empty(), "an empty broadcast");
}

void gathers(cmpflow::Communicator& c) {
  const auto all = c.all_gather(pattern(3 * c.rank(), c.rank()));  // rank 0 gives 0 bytes
  expect(static_cast<int>(all.size()) == c.size(), "all_gather gives one buffer per rank");
  for (int r = 0; r < c.size(); ++r) {
    expect(all[r] == pattern(3 * r, r), "all_gather's buffer of rank " + std::to_string(r));
  }
}

void reduces(cmpflow::Communicator& c) {
  std::vector<float> x(1000);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(c.rank() + 1) * (i % 7);
  c.all_reduce_sum(x);
  const int n = c.size();
  for (std::size_t i = 0; i < x.size(); ++i) {
    expect(x[i] == static_cast<float>(n * (n + 1) / 2) * (i % 7),
           "all_reduce_sum element " + std::to_string(i));
  }
}

// Round a ring: two messages on tag 5 then one on tag 9; received tag 9 first, then tag 5's in
// order (tags are independent, one tag keeps its order); then a 1 MB message.
void messages(cmpflow::Communicator& c) {
  const int next = (c.rank() + 1) % c.size(), prev = (c.rank() + c.size() - 1) % c.size();
  std::thread sender([&] {
    c.send(pattern(10, c.rank()), next, 5);
    c.send(pattern(20, c.rank()), next, 5);
    c.send(pattern(0, 0), next, 9);
    c.send(pattern(1 << 20, c.rank()), next, 7);
  });
  expect(c.recv(prev, 9, 100).empty(), "the empty message on tag 9");
  expect(c.recv(prev, 5, 100) == pattern(10, prev), "the first message on tag 5");
  expect(c.recv(prev, 5, 100) == pattern(20, prev), "the second message on tag 5");
  expect(c.recv(prev, 7, 1 << 20) == pattern(1 << 20, prev), "the 1 MB message on tag 7");
  sender.join();
  expect_refused([&] { c.send(pattern(1, 0), c.rank(), 1); }, "is not another rank of");
  expect_refused([&] { c.send(pattern(1, 0), next, cmpflow::Communicator::kMaxTag + 1); },
                 "above kMaxTag");
  expect_refused([&] { c.recv(c.size(), 1, 10); }, "is not another rank of");
}

cmpflow::c10d::Identity identity(int rank) {
  cmpflow::c10d::Identity id{"graph-hash-of-the-test", {"framework test", "peer 1.0 abc"}};
  const char* odd_rank = std::getenv("DIST_PEER_ODD_RANK");
  const char* odd = std::getenv("DIST_PEER_ODD");
  if (!odd_rank || !odd || std::atoi(odd_rank) != rank) return id;
  const std::string what = odd;
  if (what == "graph") id.graph_hash = "another-graph-hash";
  if (what == "plugins") id.plugins[1] = "peer 1.1 def";
  if (what == "no-token") unsetenv("CMPFLOW_DIST_TOKEN");
  if (what == "other-token") setenv("CMPFLOW_DIST_TOKEN", "another secret", 1);
  return id;
}

int scenario(const std::string& name, cmpflow::c10d::C10dCommunicator& c) {
  if (name == "collectives") {
    c.barrier();
    broadcasts(c);
    gathers(c);
    reduces(c);
    messages(c);
    c.barrier();
  } else if (name == "idle") {
    std::cout << "rank " << c.rank() << " ready pid " << getpid() << std::endl;
    if (c.rank() == 0) {
      c.set_current_activity("sleeping in the idle scenario");
      for (int i = 0; i < 600 && c.failure().empty(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      if (!c.failure().empty()) throw cmpflow::CommError(c.failure());
    } else {
      c.set_current_activity("waiting for rank 0 (idle scenario)");
      c.wait_finished(0);
    }
  } else if (name == "oversized") {  // a message longer than the receiver allows
    if (c.rank() == 1) {
      c.send(pattern(100, 1), 0, 11);
      c.wait_finished(0);  // rank 0 aborts: this throws
    } else {
      expect_refused([&] { c.recv(1, 11, 10); },
                     "recv from rank 1 (tag 11): a message of 100 bytes, at most 10 expected");
      std::cout << "rank 0: oversized refused" << std::endl;
      c.abort("refused an oversized message");
      return 1;
    }
  } else if (name == "fail") {
    if (c.rank() == 1) {
      c.abort("the fail scenario's failure");
      return 1;
    }
    c.wait_finished(1);
  } else {
    throw std::runtime_error("unknown scenario '" + name + "'");
  }
  c.finish();
  return 0;
}

}  // namespace

// One write per line: the ranks share one stderr, where a line written in pieces interleaves.
void say(const std::string& line) {
  const std::string all = line + "\n";
  [[maybe_unused]] const auto n = ::write(STDERR_FILENO, all.data(), all.size());
}

int main(int argc, char** argv) {
  const std::string name = argc > 1 ? argv[1] : "";
  int rank = -1;
  try {
    cmpflow::c10d::ConnectOptions o;
    const char* r = std::getenv("RANK");
    rank = r ? std::atoi(r) : -1;
    o.identity = identity(rank);
    o.settings = cmpflow::c10d::dist_settings({}, [](const char* n) { return std::getenv(n); });
    o.on_lost = [rank](const std::string& m) {
      say("rank " + std::to_string(rank) + ": lost: " + m);
    };
    auto c = cmpflow::c10d::C10dCommunicator::connect(o);
    const int rc = scenario(name, *c);
    if (rc == 0) std::cout << "rank " << c->rank() << ": " << name << " ok" << std::endl;
    return rc;
  } catch (const std::exception& e) {
    say("rank " + std::to_string(rank) + ": error: " + e.what());
    return 1;
  }
}
