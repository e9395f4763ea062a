// The receiving side of a run over many ranks (scheduler.hpp; docs/distributed.md "What
// travels"): one thread per other rank reads that rank's messages in order, checks every count,
// index, name and path (BytesReader, dist_wire.hpp), writes the files they carry and puts the
// values into this rank's slots as if the node had run here (its consumers then start as
// usual). A malformed message fails the run, naming the rank and what was wrong.
#include <bit>
#include <fstream>
#include <istream>

#include "byte_streams.hpp"
#include "cmpflow/archive.hpp"
#include "cmpflow/atomic_file.hpp"
#include "cmpflow/comm.hpp"
#include "dist_wire.hpp"
#include "scheduler.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;
using namespace wire;  // NOLINT(google-build-using-namespace): the wire format's names

void Scheduler::receive_file(int src, const fs::path& target, std::uint64_t size) {
  fs::create_directories(target.parent_path());
  write_atomic(target, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    for (std::uint64_t left = size; left > 0;) {
      const std::uint64_t n = std::min(left, kChunk);
      const Bytes chunk = comm_->recv(src, kTag, n);
      if (chunk.size() != n) {
        throw CommError("rank " + std::to_string(src) + " sent " + std::to_string(chunk.size()) +
                        " bytes of " + target.string() + " where " + std::to_string(n) +
                        " were announced");
      }
      out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(n));
      left -= n;
    }
    out.flush();
    if (!out) throw Error("cannot write " + target.string() + " (received from another rank)");
  });
}

std::vector<Scheduler::Item> Scheduler::read_items(BytesReader& r, int src, std::size_t node,
                                                   bool stream, std::int64_t tick) {
  const ResolvedNode& n = g_.nodes[node];
  const auto& outs = n.contract().outputs();
  const std::uint64_t count = r.u64();
  if (count > outs.size()) throw CommError("more values than node '" + n.id + "' has outputs");
  struct Pending {
    std::uint32_t out;
    const TypeInfo* type;
    std::span<const std::uint8_t> payload;  // in the message being read
    std::map<std::string, fs::path> files;
    std::vector<std::pair<fs::path, std::uint64_t>> receive;
  };
  std::vector<Pending> pending;
  for (std::uint64_t j = 0; j < count; ++j) {
    Pending p;
    p.out = r.u32();
    if (p.out >= outs.size() || (outs[p.out].kind == Port::kStream) != stream) {
      throw CommError("output " + std::to_string(p.out) + " of node '" + n.id +
                      "' is not a " + (stream ? "stream" : "value") + " output");
    }
    const std::string type = r.string(kMaxName);
    p.type = reg_.find_type(type);
    if (p.type == nullptr || !p.type->serializable() ||
        (outs[p.out].type != "Any" && outs[p.out].type != type)) {
      throw CommError("a value of type '" + type + "' for output '" + outs[p.out].name +
                      "' of node '" + n.id + "' (" + outs[p.out].type + ")");
    }
    p.payload = r.view(kMaxHeader);
    const std::uint64_t files = r.u64();
    if (files > 4096) throw CommError("too many attached files");
    for (std::uint64_t f = 0; f < files; ++f) {
      const std::string name = r.string(kMaxName), rel = r.string(kMaxName);
      const std::uint64_t size = r.u64();
      if (name.empty() || name.find('/') != std::string::npos || name.front() == '.' ||
          (!rel.empty() && !safe_relative(rel)) || p.files.count(name)) {
        throw CommError("attached file '" + name + "' (" + rel + ") of node '" + n.id + "'");
      }
      const fs::path target =
          !rel.empty() ? run_dir_path_ / rel
                       : run_dir_path_ / ".received" / n.id /
                             (std::to_string(src) + "-" + std::to_string(p.out) + "-" +
                              std::to_string(tick)) /
                             name;
      p.files[name] = target;
      p.receive.emplace_back(target, size);
    }
    pending.push_back(std::move(p));
  }
  r.expect_end();
  std::vector<Item> items;
  for (auto& p : pending) {
    for (const auto& [target, size] : p.receive) {
      receive_file(src, target, size);
      std::lock_guard<std::mutex> sl(known_m_);
      std::error_code ec;
      known_to_0_[node].insert(fs::weakly_canonical(target, ec).string());  // not shipped back
    }
    SpanBuf buf(p.payload);
    std::istream in(&buf);
    InArchive archive = InArchive::with_files(in, p.files,
                      "the value of '" + n.id + "." + outs[p.out].name + "' rank " +
                          std::to_string(src) + " sent");
    std::shared_ptr<const void> object = p.type->load(archive);
    if (!object) throw CommError("node '" + n.id + "': its serializer read no value");
    items.push_back({p.out, Value::from_shared(std::move(object), *p.type)});
  }
  return items;
}

void Scheduler::apply_ticks(std::size_t i, std::int64_t n) {
  std::lock_guard<std::mutex> l(m_);
  NodeState& s = st_[i];
  if (!remote(i) || !s.per_tick || s.opened || n < 0 || n > (std::int64_t{1} << 40)) {
    throw CommError("an unexpected tick count for node '" + g_.nodes[i].id + "'");
  }
  s.ticks = n;
  const auto& outs = g_.nodes[i].contract().outputs();
  for (std::size_t k = 0; k < outs.size(); ++k) {
    if (outs[k].kind == Port::kStream) slot(i, k).packets.resize(static_cast<std::size_t>(n));
  }
  s.tick_ready.assign(static_cast<std::size_t>(n), 0);
  reports_[i].ticks = n;
  s.opened = true;
  for (std::size_t c : g_.nodes[i].consumers) advance(c);
}

// Under m_ (from a receiver or dist_opened).
void Scheduler::apply_tick(std::size_t i, std::int64_t t, std::vector<Item> items, int src) {
  NodeState& s = st_[i];
  const auto unexpected = [&](const std::string& why) {
    return CommError("rank " + std::to_string(src) + " sent an unexpected tick " + std::to_string(t) +
                     " of node '" + g_.nodes[i].id + "' (" + why + ")");
  };
  if (!s.opened) {
    if (remote(i)) throw CommError("packets of node '" + g_.nodes[i].id + "' before its ticks");
    if (t < 0 || mine(i, t)) throw unexpected("this rank's own");
    early_[i].push_back({src, t, std::move(items)});
    return;
  }
  if (t < 0 || t >= s.ticks || s.tick_ready[static_cast<std::size_t>(t)] || mine(i, t)) {
    throw unexpected("it has " + std::to_string(s.ticks) + " ticks");
  }
  for (auto& item : items) {
    Value& packet = slot(i, item.out).packets[static_cast<std::size_t>(t)];
    if (!packet.empty()) throw CommError("a packet received twice");
    packet = std::move(item.value);
  }
  s.tick_ready[static_cast<std::size_t>(t)] = 1;
  if (!remote(i)) ++s.finished;  // a tick another rank ran for this rank's shared node
  for (std::size_t c : g_.nodes[i].consumers) advance(c);
  advance(i);
}

void Scheduler::apply_done(std::size_t i, int src, double seconds, std::int64_t ticks,
                           std::vector<Item> items) {
  NodeState& s = st_[i];
  if (!remote(i) || s.phase != NodeState::kWaiting || dist_->owner[i] != src) {
    throw CommError("an unexpected 'done' of node '" + g_.nodes[i].id + "'");
  }
  for (auto& item : items) slot(i, item.out).value = std::move(item.value);
  s.seconds = seconds;
  if (s.per_tick) s.ticks = ticks;
  if (st_[i].restore) {
    reports_[i].status = NodeReport::kRestored;
  } else {
    if (use_cache() && !keys_[i].empty() && !stop_) {
      try {
        store_in_cache(i);
      } catch (const std::exception& e) {
        fail(i, std::string("its outputs cannot be cached: ") + e.what(), false);
        return;
      }
    }
    reports_[i].status = NodeReport::kRan;
  }
  reports_[i].seconds = seconds;
  reports_[i].ticks = s.per_tick ? ticks : -1;
  node_done(i);
}

// One message (not a batch, not the end) from `src`, whose kind was read.
void Scheduler::receive_one(int src, std::uint32_t kind, BytesReader& r, const std::string& from) {
  const std::uint32_t i = r.u32();
  if (i >= g_.nodes.size()) throw CommError(from + " names node " + std::to_string(i));
  switch (kind) {
    case kTicks: {
      const auto n = static_cast<std::int64_t>(r.u64());
      r.expect_end();
      apply_ticks(i, n);
      break;
    }
    case kTick: {
      const auto t = static_cast<std::int64_t>(r.u64());
      auto items = read_items(r, src, i, true, t);
      std::lock_guard<std::mutex> l(m_);
      apply_tick(i, t, std::move(items), src);
      break;
    }
    case kDone: {
      const double seconds = std::bit_cast<double>(r.u64());
      const auto ticks = static_cast<std::int64_t>(r.u64());
      apply_done(i, src, seconds, ticks, read_items(r, src, i, false, -1));
      break;
    }
    case kFile: {
      const std::string rel = r.string(kMaxName);
      const std::uint64_t size = r.u64();
      r.expect_end();
      if (!safe_relative(rel) || rank_ != 0) {
        throw CommError(from + " names the artifact '" + rel + "'");
      }
      receive_file(src, run_dir_path_ / g_.nodes[i].id / rel, size);
      break;
    }
    default:
      throw CommError(from + " is of an unknown kind " + std::to_string(kind));
  }
}

// A batch: tick messages, each as if it came alone.
void Scheduler::receive_batch(int src, BytesReader& r, std::size_t bytes, const std::string& from) {
  const std::uint64_t n = r.u64();
  if (n > bytes) throw CommError(from + " is a batch of a bad count");
  for (std::uint64_t k = 0; k < n; ++k) {
    BytesReader sub(r.view(kMaxHeader), from);
    if (sub.u32() != kTick) throw CommError(from + " batches a message that is not a tick's");
    receive_one(src, kTick, sub, from);
  }
  r.expect_end();
}

void Scheduler::receive_from(int src, Gate& gate, Communicator& comm) {
  const std::string from = "the message rank " + std::to_string(src) + " sent";
  try {
    for (;;) {
      const Bytes m = comm.recv(src, kTag, kMaxHeader);
      std::lock_guard<std::timed_mutex> held(gate.m);
      if (gate.closed) return;  // the run failed: apply nothing more
      BytesReader r(m, from);
      const std::uint32_t kind = r.u32();
      if (kind == kEnd) {
        r.expect_end();
        return;
      }
      if (kind == kTrace) {
        if (rank_ != 0) throw CommError(from + " is a trace, which only rank 0 gathers");
        Trace checked(Clock::now());  // read (and checked) even when this run traces nothing
        (trace_ ? *trace_ : checked).add(src, std::span<const std::uint8_t>(m).subspan(4));
        continue;
      }
      if (kind == kBatch) {
        receive_batch(src, r, m.size(), from);
      } else {
        receive_one(src, kind, r, from);
      }
      std::lock_guard<std::mutex> l(m_);
      cv_.notify_all();
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::timed_mutex> held(gate.m);
    if (gate.closed) return;
    std::lock_guard<std::mutex> l(m_);
    if (error_.empty()) {
      error_ = "rank " + std::to_string(rank_) + ", receiving from rank " + std::to_string(src) +
               ": " + e.what();
    }
    stop_ = true;
    cv_.notify_all();
  }
}

}  // namespace cmpflow::detail
