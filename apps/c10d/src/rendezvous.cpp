// The rendezvous: the store, the rank claims, the hellos and their comparison.
#include "rendezvous.hpp"

#include <unistd.h>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdio>
#include <functional>
#include <random>
#include <thread>

#include "cmpflow/hash.hpp"

namespace cmpflow::c10d::detail {
namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kMagic = "cmpflow-rendezvous-1";
constexpr std::size_t kMaxField = 4096;
constexpr std::uint32_t kMaxPlugins = 4096;
constexpr std::size_t kMaxAbort = 8192;  // an abort message printed (a rank writes < 4100)

std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
}

// "30", "2.5": seconds for messages.
std::string secs(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

// c10d's messages end in a C++ stack trace: the first line is the cause.
std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

std::string token_proof(const std::optional<std::string>& token, const std::string& nonce,
                        int rank) {
  if (!token) return "";
  return sha256_hex(*token + "\n" + nonce + "\n" + std::to_string(rank));
}

struct Hello {
  std::uint32_t rank = 0, world_size = 0;
  Peer peer;
  bool has_token = false;
  std::string proof, graph_hash;
  std::vector<std::string> plugins;
};

Bytes encode(const Hello& h) {
  BytesWriter w;
  w.string(kMagic).u32(h.rank).u32(h.world_size).string(h.peer.host).u64(h.peer.pid);
  w.u32(h.has_token ? 1 : 0).string(h.proof).string(h.graph_hash);
  w.u32(static_cast<std::uint32_t>(h.plugins.size()));
  for (const auto& p : h.plugins) w.string(p);
  return w.take();
}

Hello decode(const std::vector<std::uint8_t>& bytes, int from) {
  BytesReader r(bytes, "the rendezvous message of rank " + std::to_string(from));
  if (r.string(kMaxField) != kMagic) {
    throw CommError("the rendezvous message of rank " + std::to_string(from) +
                    " is not a cmpflow rendezvous message (another program, or another "
                    "cmpflow version, uses this MASTER_ADDR:MASTER_PORT)");
  }
  Hello h;
  h.rank = r.u32();
  h.world_size = r.u32();
  h.peer.host = r.string(kMaxField);
  h.peer.pid = r.u64();
  h.has_token = r.u32() != 0;
  h.proof = r.string(kMaxField);
  h.graph_hash = r.string(kMaxField);
  const std::uint32_t n = r.u32();
  if (n > kMaxPlugins)
    throw CommError("rank " + std::to_string(from) + " lists " + std::to_string(n) +
                    " plugins (at most 4096)");
  for (std::uint32_t i = 0; i < n; ++i) h.plugins.push_back(r.string(kMaxField));
  r.expect_end();
  return h;
}

// Polls until every key exists; an abort from another rank or the deadline throws.
void wait_keys(::c10d::Store& store, const std::vector<std::string>& keys, const DistSettings& s,
               const std::function<std::string()>& timeout_message) {
  const auto deadline = Clock::now() + ms(s.connect_timeout_s);
  for (;;) {
    const std::string abort = read_abort(store, s.rank);
    if (!abort.empty()) throw CommError(abort);
    if (store.check(keys)) return;
    if (Clock::now() > deadline) throw CommError(timeout_message());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void claim_rank(::c10d::Store& store, const DistSettings& s, const Peer& me) {
  if (store.add(key("claim", s.rank), 1) == 1) return;
  const std::string msg = "rank " + std::to_string(s.rank) + " is claimed by two processes (" +
                          peer_name(s.rank, me) + " came second): give each process its own " +
                          s.source;
  store.set(kAbortKey, to_bytes(std::to_string(s.rank) + "\n" + msg));
  throw CommError(msg);
}

std::string missing_ranks(::c10d::Store& store, const DistSettings& s) {
  std::string list;
  for (int r = 0; r < s.world_size; ++r) {
    if (!store.check({key("hello", r)})) list += (list.empty() ? "" : ", ") + std::to_string(r);
  }
  return list;
}

void compare_token(const Hello& h, const Hello& mine, const DistSettings& s,
                   const std::string& nonce, const std::string& who) {
  if (h.has_token != mine.has_token) {
    throw CommError("CMPFLOW_DIST_TOKEN is set on " + (h.has_token ? who : "this rank") +
                    " but not on " + (h.has_token ? "this rank" : who) +
                    ": set the same token on every rank (or on none)");
  }
  if (h.has_token && h.proof != token_proof(s.token, nonce, static_cast<int>(h.rank))) {
    throw CommError(who +
                    " gave a different CMPFLOW_DIST_TOKEN from this rank's: set the same "
                    "token on every rank");
  }
}

// The first plugin line that differs between two lists, for the message.
std::string plugin_difference(const std::vector<std::string>& a,
                              const std::vector<std::string>& b) {
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(none)", y = i < b.size() ? b[i] : "(none)";
    if (x != y) return "'" + x + "' there, '" + y + "' here";
  }
  return "";
}

void compare(const Hello& h, const Hello& mine, const DistSettings& s, const std::string& nonce) {
  const std::string who = peer_name(static_cast<int>(h.rank), h.peer);
  if (h.world_size != mine.world_size) {
    throw CommError(who + " was started with a world size of " + std::to_string(h.world_size) +
                    ", this rank with " + std::to_string(mine.world_size) + " (" + s.source +
                    "): give every rank the same");
  }
  compare_token(h, mine, s, nonce, who);
  if (h.graph_hash != mine.graph_hash) {
    throw CommError(who + " runs a different graph (hash " + h.graph_hash.substr(0, 12) +
                    " there, " + mine.graph_hash.substr(0, 12) +
                    " here): every rank must run the same graph file with the same --set, "
                    "--seed and arguments (compare `cmpflow check GRAPH --print`)");
  }
  if (h.plugins != mine.plugins) {
    throw CommError(who + " loaded different plugins (" +
                    plugin_difference(h.plugins, mine.plugins) +
                    "): install the same cmpflow build on every machine");
  }
}

}  // namespace

std::string peer_name(int rank, const Peer& p) {
  return "rank " + std::to_string(rank) + " (host " + p.host + ", pid " + std::to_string(p.pid) +
         ")";
}

std::string read_abort(::c10d::Store& store, int self) {
  if (!store.check({kAbortKey})) return "";
  std::string v = to_string(store.get(kAbortKey));
  if (v.size() > kMaxAbort) v = v.substr(0, kMaxAbort) + " [...]";
  const auto nl = v.find('\n');
  if (nl == std::string::npos) return "another rank aborted the run";
  if (v.substr(0, nl) == std::to_string(self)) return "";  // this rank's own
  return "rank " + v.substr(0, nl) + " stopped the run: " + v.substr(nl + 1);
}

int abort_origin(::c10d::Store& store) {
  if (!store.check({kAbortKey})) return -1;
  const std::string v = to_string(store.get(kAbortKey));
  try {
    return std::stoi(v.substr(0, v.find('\n')));
  } catch (const std::exception&) {
    return -1;
  }
}

c10::intrusive_ptr<::c10d::Store> open_store(const DistSettings& s, bool host) {
  ::c10d::TCPStoreOptions o;
  o.port = static_cast<std::uint16_t>(s.master_port);
  o.isServer = host;
  o.waitWorkers = false;
  o.timeout = ms(s.connect_timeout_s);
  const std::string where = s.master_addr + ":" + std::to_string(s.master_port);
  try {
    auto store = c10::make_intrusive<::c10d::TCPStore>(s.master_addr, o);
    store->setTimeout(ms(s.op_timeout_s));  // c10d's default (300 s), set explicitly
    return store;
  } catch (const std::exception& e) {
    if (host) {
      throw CommError("rank 0 cannot host the rendezvous at " + where + ": " +
                      first_line(e.what()) +
                      " (is the port taken by another run, or do two processes have rank 0? Is "
                      "MASTER_ADDR an address of this machine?)");
    }
    throw CommError("cannot reach the rendezvous at " + where +
                    " (MASTER_ADDR:MASTER_PORT) "
                    "within " +
                    secs(s.connect_timeout_s) + " s: " + first_line(e.what()) +
                    " (rank 0 hosts it: is it running, is the "
                    "address right, does a firewall block the port?)");
  }
}

std::vector<Peer> rendezvous(::c10d::Store& store, const DistSettings& s, const Identity& id) {
  Hello mine;
  mine.rank = static_cast<std::uint32_t>(s.rank);
  mine.world_size = static_cast<std::uint32_t>(s.world_size);
  mine.peer = {host_name(), static_cast<std::uint64_t>(getpid())};
  claim_rank(store, s, mine.peer);
  if (s.rank == 0) {
    std::random_device rd;
    store.set("cmpflow/nonce", to_bytes(std::to_string(rd()) + "-" + std::to_string(rd())));
  }
  wait_keys(store, {"cmpflow/nonce"}, s,
            [&] { return "rank 0 did not join within the connect timeout"; });
  const std::string nonce = to_string(store.get("cmpflow/nonce"));
  mine.has_token = s.token.has_value();
  mine.proof = token_proof(s.token, nonce, s.rank);
  mine.graph_hash = id.graph_hash;
  mine.plugins = id.plugins;
  store.set(key("hb", s.rank), to_bytes("0\njoining"));
  store.set(key("hello", s.rank), encode(mine));
  std::vector<std::string> keys;
  for (int r = 0; r < s.world_size; ++r) keys.push_back(key("hello", r));
  wait_keys(store, keys, s, [&] {
    return "rank(s) " + missing_ranks(store, s) + " of " + std::to_string(s.world_size) +
           " did not join within " + secs(s.connect_timeout_s) +
           " s (started? the same MASTER_ADDR:MASTER_PORT and WORLD_SIZE?)";
  });
  std::vector<Peer> peers(s.world_size);
  for (int r = 0; r < s.world_size; ++r) {
    const Hello h = decode(store.get(key("hello", r)), r);
    if (h.rank != static_cast<std::uint32_t>(r)) {
      throw CommError("the rendezvous message under rank " + std::to_string(r) + " says rank " +
                      std::to_string(h.rank));
    }
    compare(h, mine, s, nonce);
    peers[r] = h.peer;
  }
  return peers;
}

}  // namespace cmpflow::c10d::detail
