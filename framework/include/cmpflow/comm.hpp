// The communication a run over many processes needs, as an interface: the framework stays free of
// any transport. The CLI links an implementation on PyTorch's c10d (apps/c10d, ProcessGroupGloo
// over a TCPStore); a one-process run uses LocalCommunicator. docs/distributed.md says what uses
// it today.
//
// Rules every caller follows (they are those of c10d and MPI):
// - Collectives (barrier, broadcast, all_gather, all_reduce_sum) are called by every rank, in the
//   same order, with the same root and the same float count; they block until this rank's part is
//   done. Issue them from one thread per process (the "collective thread"): two threads issuing
//   collectives concurrently may pair them differently on different ranks.
// - Point-to-point send/recv may be called from any thread, concurrently with collectives. Messages
//   from one rank to another with the same tag arrive in the order they were sent; messages with
//   different tags are independent. Tags are in [0, kMaxTag].
// - Every failure (a peer gone, a timeout, a message larger than the receiver allows) throws
//   CommError naming the peer; nothing received is used before its size is checked.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cmpflow/error.hpp"

namespace cmpflow {

using Bytes = std::vector<std::uint8_t>;

class CommError : public Error {
 public:
  using Error::Error;
};

class Communicator {
 public:
  static constexpr std::uint32_t kMaxTag = (1u << 24) - 1;

  virtual ~Communicator() = default;

  // This process's rank in [0, size()), and the number of ranks. Constant for the object's life.
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // "rank 1 of 3 (host node-b, pid 4242)": for messages.
  virtual std::string describe() const = 0;

  // Collective: returns when every rank has entered it.
  virtual void barrier() = 0;
  // Collective: on return every rank's `bytes` equals the root's. Non-root ranks' input contents
  // and lengths are ignored (the length travels first). `root` in [0, size()).
  virtual void broadcast(Bytes& bytes, int root) = 0;
  // Collective: every rank contributes `mine` (lengths may differ); the result holds size()
  // buffers, the i-th from rank i.
  virtual std::vector<Bytes> all_gather(const Bytes& mine) = 0;
  // Collective: element-wise sum over the ranks, in place. Every rank gives the same count. The
  // order of the additions is fixed by the implementation for a given world size (so a result is
  // reproducible run to run), but it may differ from a serial sum by rounding.
  virtual void all_reduce_sum(std::span<float> data) = 0;

  // Point-to-point: copies `bytes` and returns without waiting for the receiver (the transfer
  // completes when `dst` calls the matching recv). A send that fails later (the peer gone, the
  // op timeout) makes the next send or finish() throw. `dst` != rank().
  virtual void send(std::span<const std::uint8_t> bytes, int dst, std::uint32_t tag) = 0;
  // Point-to-point: blocks until the next message from `src` with `tag` has arrived and returns
  // it — however long that takes (no operation timeout: a message may be the output of an
  // hour-long node); throws CommError once the run has failed (a lost rank, an abort). A message
  // longer than `max_bytes` is refused (CommError) before anything is allocated.
  virtual Bytes recv(int src, std::uint32_t tag, std::size_t max_bytes) = 0;

  // Makes every recv of this process that is waiting (and every later one) throw CommError:
  // a run that stopped joins its receiving threads. An implementation whose recv can wait
  // must override it. May be called from any thread.
  virtual void cancel_receives() noexcept {}
  // What this rank is doing now ("node 'train' (learning.TrainCMP)"), for the message the other
  // ranks print when this rank is lost. Cheap; may be called from any thread.
  virtual void set_current_activity(const std::string& activity) = 0;
  // This rank failed: tells every other rank to stop now with `why` (they exit 1 naming this
  // rank), instead of waiting for the heartbeat to run out. Does not throw.
  virtual void abort(const std::string& why) noexcept = 0;
  // This rank is done and leaves cleanly: waits for its sends to complete, then its heartbeat
  // stops without it being taken for lost. Blocks on rank 0 (the store's host) until every rank
  // has finished; throws CommError when the run fails first.
  // No call but describe/rank/size after it.
  virtual void finish() = 0;
};

// One process: size 1. Collectives return at once (all_gather gives {mine}); send and recv to
// another rank are errors (there is none).
class LocalCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  std::string describe() const override { return "rank 0 of 1"; }
  void barrier() override {}
  void broadcast(Bytes& bytes, int root) override;
  std::vector<Bytes> all_gather(const Bytes& mine) override { return {mine}; }
  void all_reduce_sum(std::span<float>) override {}
  void send(std::span<const std::uint8_t> bytes, int dst, std::uint32_t tag) override;
  Bytes recv(int src, std::uint32_t tag, std::size_t max_bytes) override;
  void set_current_activity(const std::string&) override {}
  void abort(const std::string&) noexcept override {}
  void finish() override {}
};

// A validating reader of bytes another rank sent: every read checks the remaining length first
// and throws CommError naming `what` ("the rendezvous message of rank 2") and the offset.
class BytesReader {
 public:
  BytesReader(std::span<const std::uint8_t> bytes, std::string what)
      : bytes_(bytes), what_(std::move(what)) {}
  std::uint64_t u64();
  std::uint32_t u32();
  // A length-prefixed string of at most `max_len` bytes.
  std::string string(std::size_t max_len);
  // The same, as a view of the bytes being read (no copy; valid while they are).
  std::span<const std::uint8_t> view(std::size_t max_len);
  bool at_end() const { return pos_ == bytes_.size(); }
  // Throws unless every byte was read (trailing garbage is an error too).
  void expect_end() const;

 private:
  void need(std::size_t n, const char* field) const;
  std::span<const std::uint8_t> bytes_;
  std::string what_;
  std::size_t pos_ = 0;
};

// The writer matching BytesReader (little-endian fixed-width integers, u64-prefixed strings).
class BytesWriter {
 public:
  BytesWriter& u64(std::uint64_t x);
  BytesWriter& u32(std::uint32_t x);
  BytesWriter& string(const std::string& s);
  const Bytes& bytes() const { return bytes_; }
  Bytes take() { return std::move(bytes_); }

 private:
  Bytes bytes_;
};

}  // namespace cmpflow
