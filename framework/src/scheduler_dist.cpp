// The scheduler over many ranks (scheduler.hpp; docs/distributed.md "What runs where"): the
// plan's broadcast, data-parallel turns, and what each rank sends when a task of its own
// finishes (the receivers are scheduler_receive.cpp; the wire format dist_wire.hpp).
//
// Every rank runs the same Scheduler on the same graph. A node this rank does not run is
// "remote": when this rank needs something of it, it stays waiting until its owner's messages
// arrive (its tick count, its packets, its values and "done"), then it completes here like a
// node that ran here (consumers count down, advance); otherwise it is done from the start. One
// channel per pair of ranks (tag kTag) carries every message in the order it was sent: a
// header read through BytesReader (every count, index and name checked), then the bytes of
// each file it names, in chunks.
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <fstream>
#include <ostream>

#include "byte_streams.hpp"
#include "cmpflow/archive.hpp"
#include "cmpflow/atomic_file.hpp"
#include "cmpflow/comm.hpp"
#include "cmpflow/thread_name.hpp"
#include "dist_wire.hpp"
#include "scheduler.hpp"
#include "yaml_out.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

using namespace wire;  // NOLINT(google-build-using-namespace): the wire format's names

namespace {

// A file a value's serializer attached, sent after the message that names it.
struct SentFile {
  std::string name, rel;  // rel: its path in the run directory ("" when outside it)
  fs::path source;
  std::uint64_t size = 0;
};

// Integers as BytesWriter writes them (little-endian), appended to or patched in a message
// being built in place.
void put_u64(Bytes& b, std::uint64_t x) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
}
void put_u32(Bytes& b, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
}
void put_string(Bytes& b, const std::string& s) {
  put_u64(b, s.size());
  b.insert(b.end(), s.begin(), s.end());
}
void patch_u64(Bytes& b, std::size_t at, std::uint64_t x) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>(x >> (8 * i));
}

// `p` relative to `root` when inside it, else "".
std::string inside(const fs::path& p, const fs::path& root) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec);
  const fs::path b = fs::weakly_canonical(root, ec);
  const fs::path rel = a.lexically_relative(b);
  const std::string s = rel.generic_string();
  if (ec || s.empty() || s == "." || s.rfind("..", 0) == 0) return "";
  return s;
}

// Appends to `msg` the number of items, then each: its output's index, its type's name, its
// serializer's bytes (written straight into `msg`: no copy of an image on the way) and the
// names and sizes of the files the serializer attached. Returns those files.
std::vector<SentFile> pack_items(Bytes& msg,
                                 const std::vector<std::pair<std::uint32_t, const Value*>>& items,
                                 const ResolvedNode& node, int dst, const fs::path& run_dir) {
  std::vector<SentFile> files;
  put_u64(msg, items.size());
  for (const auto& [out, value] : items) {
    const TypeInfo* type = value->type();
    if (type == nullptr || !type->serializable()) {
      throw Error("output '" + node.contract().outputs()[out].name + "' cannot be sent to rank " +
                  std::to_string(dst) + ": its type has no serializer");
    }
    put_u32(msg, out);
    put_string(msg, type->name);
    const std::size_t length_at = msg.size();
    put_u64(msg, 0);
    AppendBuf buf(msg);
    std::ostream os(&buf);
    OutArchive archive(os);
    type->save(value->raw(), archive);
    patch_u64(msg, length_at, msg.size() - length_at - 8);
    put_u64(msg, archive.attached().size());
    for (const auto& [name, source] : archive.attached()) {
      std::error_code ec;
      const auto size = fs::file_size(source, ec);
      if (ec) throw Error("attached file " + source.string() + ": " + ec.message());
      SentFile f{name, inside(source, run_dir), source, size};
      put_string(msg, f.name);
      put_string(msg, f.rel);
      put_u64(msg, f.size);
      files.push_back(std::move(f));
    }
  }
  return files;
}

}  // namespace

Communicator& Scheduler::communicator_for(std::size_t i) {
  if (everywhere(i)) return *comm_;
  if (!local_comm_) {
    std::lock_guard<std::mutex> l(turn_m_);
    if (!local_comm_) local_comm_ = std::make_unique<LocalCommunicator>();
  }
  return *local_comm_;
}

bool Scheduler::take_turn(std::size_t i) {
  std::lock_guard<std::mutex> l(turn_m_);
  if (turn_ < turns_.size() && turns_[turn_] == i) return true;
  parked_[i] = 1;
  return false;
}

void Scheduler::end_turn(std::size_t i) {
  std::size_t next = 0;
  {
    std::lock_guard<std::mutex> l(turn_m_);
    if (turn_ >= turns_.size() || turns_[turn_] != i) return;
    ++turn_;
    if (turn_ >= turns_.size() || !parked_[turns_[turn_]]) return;
    next = turns_[turn_];
    parked_[next] = 0;
  }
  if (!stop_requested()) launch(next, kSingle);
}

bool Scheduler::use_cache() const {
  return opt_.use_cache && !opt_.cache_dir.empty() && rank_ == 0;
}

// ---- the plan ----

void Scheduler::dist_setup() {
  const std::size_t n = g_.nodes.size();
  DistPlan p;
  if (rank_ == 0) {
    p.size = size_;
    p.threads = threads_;
    std::vector<char> is_output(n, 0);
    for (const auto& o : g_.outputs) is_output[o.node] = 1;
    const auto history = opt_.cache_dir.empty() ? std::map<std::string, double>()
                                                : read_costs(opt_.cache_dir, g_.name);
    for (std::size_t i = 0; i < n; ++i) {
      const NodeState& s = st_[i];
      p.state.push_back(s.phase == NodeState::kSkipped ? DistPlan::kSkip
                        : s.restore                    ? DistPlan::kRestore
                                                       : DistPlan::kRun);
      p.keep.push_back(s.run && ((use_cache() && !keys_[i].empty()) || is_output[i]) ? 1 : 0);
      const auto h = history.find(g_.nodes[i].id);
      p.cost.push_back(h != history.end() ? h->second : g_.nodes[i].contract().declared_cost());
    }
    place_nodes(g_, reg_, p);
    Bytes bytes = p.encode();
    comm_->broadcast(bytes, 0);
    origin_ = Clock::now();  // every rank leaves the broadcast at about the same time
  } else {
    Bytes bytes;
    comm_->broadcast(bytes, 0);
    origin_ = Clock::now();
    p = DistPlan::decode(bytes, n);
    if (p.size != size_) throw CommError("rank 0 runs in a world of another size");
    if (p.threads != threads_) {
      throw Error("this rank runs with --threads " + std::to_string(threads_) + " and rank 0 with " +
                  std::to_string(p.threads) +
                  ": every rank must run with the same --threads (results may depend on it)");
    }
    for (std::size_t i = 0; i < n; ++i) {
      st_[i].run = p.state[i] == DistPlan::kRun;
      st_[i].restore = p.state[i] == DistPlan::kRestore;
      if (p.state[i] == DistPlan::kSkip) {
        st_[i].phase = NodeState::kSkipped;
        reports_[i].status = NodeReport::kSkipped;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (p.state[i] != DistPlan::kRun) continue;
    reports_[i].rank = p.owner[i];
    std::string& reason = reports_[i].reason;
    const std::string where =
        p.everywhere(i) ? "data-parallel on all " + std::to_string(size_) +
                              " ranks (the key records the number of ranks)"
        : p.shared(i) ? "ticks shared by " + std::to_string(size_) + " ranks (tick t on rank t mod " +
                          std::to_string(size_) + ")"
                    : "on rank " + std::to_string(p.owner[i]);
    reason += (reason.empty() ? "" : "; ") + where;
    if (p.owner[i] >= 0 && p.cost[i] > 0) reason += " (estimated " + format_g(p.cost[i], 3) + " s)";
  }
  dist_.emplace(std::move(p));
  parked_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (dist_->everywhere(i) && dist_->state[i] == DistPlan::kRun) turns_.push_back(i);
  }
  needs_.emplace(g_, *dist_);
  early_.resize(n);
  known_to_0_.resize(n);
  send_m_ = std::make_unique<std::mutex[]>(static_cast<std::size_t>(size_));
  outbox_ = std::make_unique<Outbox[]>(static_cast<std::size_t>(size_));
}

// Whether this rank waits for remote node i (its values, ticks or, on rank 0, its report).
void Scheduler::dist_start() {
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (!remote(i) || st_[i].phase == NodeState::kSkipped) continue;
    const bool waits = rank_ == 0 || needs_->any_value(i, rank_) || needs_->ticks(i, rank_);
    if (!waits) {
      st_[i].phase = NodeState::kDone;
      done_count_.fetch_add(1);
    }
  }
  flusher_ = std::thread([this] {
    name_this_thread("cmpflow-flush");
    flush_loop();
  });
  for (int src = 0; src < size_; ++src) {
    if (src != rank_) {
      receivers_.emplace_back([this, src, gate = gate_, comm = comm_] {
        name_this_thread("cmpflow-recv" + std::to_string(src));
        receive_from(src, *gate, *comm);
      });
    }
  }
}

void Scheduler::dist_finish() {
  stop_flusher();
  const bool ok = error_.empty() && !stop_requested() && done_count_ == g_.nodes.size();
  if (ok) {
    if (opt_.on_activity) opt_.on_activity("waiting for the other ranks");
    try {
      flush_all();
      if (trace_ && rank_ != 0) {  // this rank's track of the merged trace
        Bytes m = BytesWriter().u32(kTrace).take();
        const Bytes events = trace_->encode();
        m.insert(m.end(), events.begin(), events.end());
        std::lock_guard<std::mutex> l(send_m_[0]);
        comm_->send(m, 0, kTag);
      }
      for (int dst = 0; dst < size_; ++dst) {
        if (dst == rank_) continue;
        std::lock_guard<std::mutex> l(send_m_[static_cast<std::size_t>(dst)]);
        const Bytes end = BytesWriter().u32(kEnd).take();
        comm_->send(end, dst, kTag);
      }
      for (auto& t : receivers_) t.join();
      receivers_.clear();
      return;
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> l(m_);
      if (error_.empty()) error_ = std::string("rank ") + std::to_string(rank_) + ": " + e.what();
      stop_ = true;
    }
  }
  // The run failed: no receiver applies anything more, every waiting recv throws, and every
  // receiver is joined before the scheduler goes (none may outlive it or the communicator).
  if (gate_->m.try_lock_for(std::chrono::seconds(2))) {
    gate_->closed = true;
    gate_->m.unlock();
  }
  comm_->cancel_receives();
  for (auto& t : receivers_) t.join();
  receivers_.clear();
}

// Under m_, when stream node i opened here: the ticks other ranks run that this rank does not
// need are counted as finished; packets that arrived before the open are stored.
void Scheduler::dist_opened(std::size_t i) {
  NodeState& s = st_[i];
  if (dist_->shared(i)) {
    for (std::int64_t t = 0; t < s.ticks; ++t) {
      if (!mine(i, t) && !needs_->any_packet(i, t, rank_)) ++s.finished;
    }
  }
  auto early = std::move(early_[i]);
  early_[i].clear();
  for (auto& r : early) apply_tick(i, r.tick, std::move(r.items), r.src);
}

// ---- sending ----

void Scheduler::send_items(int dst, BytesWriter& header,
                           const std::vector<std::pair<std::uint32_t, const Value*>>& items,
                           std::size_t node, bool batch) {
  const ResolvedNode& n = g_.nodes[node];
  std::vector<SentFile> files;
  Bytes alone;  // the message when it goes on its own
  std::lock_guard<std::mutex> l(send_m_[static_cast<std::size_t>(dst)]);
  if (batch) {  // a tick's packets: many to a message (a message costs syscalls)
    Outbox& box = outbox_[static_cast<std::size_t>(dst)];
    if (box.bytes.empty()) {
      put_u32(box.bytes, kBatch);
      put_u64(box.bytes, 0);  // the count, patched when sent
    }
    const std::size_t mark = box.bytes.size();
    put_u64(box.bytes, 0);  // this message's length, patched below
    box.bytes.insert(box.bytes.end(), header.bytes().begin(), header.bytes().end());
    try {
      files = pack_items(box.bytes, items, n, dst, run_dir_path_);
    } catch (...) {
      box.bytes.resize(mark);
      throw;
    }
    if (files.empty()) {
      patch_u64(box.bytes, mark, box.bytes.size() - mark - 8);
      ++box.count;
      if (box.bytes.size() >= kBatchBytes) flush_locked(dst);
      return;
    }
    // Files follow their message: it goes alone, after the batch that waited.
    alone.assign(box.bytes.begin() + static_cast<std::ptrdiff_t>(mark + 8), box.bytes.end());
    box.bytes.resize(mark);
  } else {
    alone = header.take();
    files = pack_items(alone, items, n, dst, run_dir_path_);
  }
  flush_locked(dst);
  comm_->send(alone, dst, kTag);
  for (const auto& f : files) {
    std::ifstream in(f.source, std::ios::binary);
    std::vector<std::uint8_t> chunk;
    for (std::uint64_t left = f.size; left > 0;) {
      const std::uint64_t k = std::min(left, kChunk);
      chunk.resize(k);
      in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(k));
      if (static_cast<std::uint64_t>(in.gcount()) != k) {
        throw Error("attached file " + f.source.string() + " changed while it was sent");
      }
      comm_->send(chunk, dst, kTag);
      left -= k;
    }
    if (dst == 0) {
      std::lock_guard<std::mutex> sl(known_m_);
      std::error_code ec;
      known_to_0_[node].insert(fs::weakly_canonical(f.source, ec).string());
    }
  }
}

// Under send_m_[dst]: the batched messages go out before anything sent after them.
void Scheduler::flush_locked(int dst) {
  Outbox& box = outbox_[static_cast<std::size_t>(dst)];
  if (box.count == 0) return;
  patch_u64(box.bytes, 4, box.count);
  comm_->send(box.bytes, dst, kTag);
  box.bytes.clear();  // its capacity kept for the next batch
  box.count = 0;
}

void Scheduler::flush_all() {
  for (int dst = 0; dst < size_; ++dst) {
    if (dst == rank_) continue;
    std::lock_guard<std::mutex> l(send_m_[static_cast<std::size_t>(dst)]);
    flush_locked(dst);
  }
}

// Sends what waited in the outboxes at most kBatchDelay late, until dist_finish stops it.
void Scheduler::flush_loop() {
  std::unique_lock<std::mutex> l(flusher_m_);
  while (!flusher_stop_) {
    flusher_cv_.wait_for(l, kBatchDelay, [this] { return flusher_stop_; });
    l.unlock();
    try {
      flush_all();
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lm(m_);
      if (error_.empty()) error_ = std::string("rank ") + std::to_string(rank_) + ": " + e.what();
      stop_ = true;
      cv_.notify_all();
    }
    l.lock();
  }
}

void Scheduler::stop_flusher() {
  {
    std::lock_guard<std::mutex> l(flusher_m_);
    flusher_stop_ = true;
  }
  flusher_cv_.notify_all();
  if (flusher_.joinable()) flusher_.join();
}

void Scheduler::publish_ticks(std::size_t i) {
  for (int dst = 0; dst < size_; ++dst) {
    if (dst == rank_ || !needs_->ticks(i, dst)) continue;
    const Bytes m = BytesWriter()
                        .u32(kTicks)
                        .u32(static_cast<std::uint32_t>(i))
                        .u64(static_cast<std::uint64_t>(st_[i].ticks))
                        .take();
    std::lock_guard<std::mutex> l(send_m_[static_cast<std::size_t>(dst)]);
    flush_locked(dst);
    comm_->send(m, dst, kTag);
  }
}

void Scheduler::publish_tick(std::size_t i, std::int64_t t) {
  const auto& outs = g_.nodes[i].contract().outputs();
  for (int dst = 0; dst < size_; ++dst) {
    if (dst == rank_) continue;
    std::vector<std::pair<std::uint32_t, const Value*>> items;
    for (std::size_t k = 0; k < outs.size(); ++k) {
      if (outs[k].kind == Port::kStream && needs_->packet(i, k, t, dst)) {
        items.emplace_back(static_cast<std::uint32_t>(k),
                           &slot(i, k).packets[static_cast<std::size_t>(t)]);
      }
    }
    if (items.empty()) continue;
    BytesWriter w;
    w.u32(kTick).u32(static_cast<std::uint32_t>(i)).u64(static_cast<std::uint64_t>(t));
    send_items(dst, w, items, i, true);
  }
}

void Scheduler::publish_done(std::size_t i) {
  const auto& outs = g_.nodes[i].contract().outputs();
  for (int dst = 0; dst < size_; ++dst) {
    if (dst == rank_) continue;
    if (dst != 0 && !needs_->any_value(i, dst) && !needs_->ticks(i, dst)) continue;
    std::vector<std::pair<std::uint32_t, const Value*>> items;
    for (std::size_t k = 0; k < outs.size(); ++k) {
      if (outs[k].kind == Port::kValue && needs_->value(i, k, dst)) {
        items.emplace_back(static_cast<std::uint32_t>(k), &slot(i, k).value);
      }
    }
    BytesWriter w;
    w.u32(kDone).u32(static_cast<std::uint32_t>(i));
    w.u64(std::bit_cast<std::uint64_t>(st_[i].seconds));
    w.u64(static_cast<std::uint64_t>(st_[i].per_tick ? st_[i].ticks : -1));
    send_items(dst, w, items, i, false);
  }
}

// The files node i wrote here (its artifacts directory), to rank 0's run directory: those a
// value did not carry there already.
void Scheduler::ship_artifacts(std::size_t i) {
  const fs::path dir = run_dir_path_ / g_.nodes[i].id;
  std::error_code ec;
  if (rank_ == 0 || !fs::is_directory(dir, ec)) return;
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (it->is_regular_file(ec) && !is_atomic_temp(it->path())) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    {
      std::lock_guard<std::mutex> sl(known_m_);
      if (known_to_0_[i].count(fs::weakly_canonical(f, ec).string())) continue;
    }
    const std::string rel = f.lexically_relative(dir).generic_string();
    if (!safe_relative(rel)) continue;  // e.g. a hidden file: not an artifact
    const auto size = fs::file_size(f, ec);
    if (ec) continue;
    std::vector<std::uint8_t> bytes(size);
    std::ifstream in(f, std::ios::binary);
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
    if (static_cast<std::uint64_t>(in.gcount()) != size) {
      throw Error("artifact " + f.string() + " changed while it was sent");
    }
    const Bytes header = BytesWriter()
                             .u32(kFile)
                             .u32(static_cast<std::uint32_t>(i))
                             .string(rel)
                             .u64(size)
                             .take();
    std::lock_guard<std::mutex> l(send_m_[0]);
    flush_locked(0);
    comm_->send(header, 0, kTag);
    for (std::uint64_t off = 0; off < size; off += kChunk) {
      const std::uint64_t n = std::min(kChunk, size - off);
      comm_->send(std::span<const std::uint8_t>(bytes.data() + off, n), 0, kTag);
    }
  }
}

}  // namespace cmpflow::detail
