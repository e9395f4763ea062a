// C10dCommunicator: the rendezvous, then ProcessGroupGloo's collectives and tagged messages.
#include "cmpflow/c10d/c10d_communicator.hpp"

#include <ATen/ATen.h>
#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>

#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include "cmpflow/thread_name.hpp"
#include "heartbeat.hpp"
#include "rendezvous.hpp"

namespace cmpflow::c10d {
namespace {

using detail::Heartbeat;
constexpr std::uint64_t kMaxMessage = std::uint64_t{1} << 31;  // 2 GiB: larger goes in chunks

std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
}

// The local address this machine uses to reach `host` (no packet is sent: a UDP connect only
// picks the route). "" when it cannot be found.
std::string local_address_towards(const std::string& host, int port) {
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res) != 0) return "";
  std::string out;
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd >= 0 && connect(fd, res->ai_addr, res->ai_addrlen) == 0) {
    sockaddr_in local{};
    socklen_t len = sizeof local;
    char buf[INET_ADDRSTRLEN] = {};
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) == 0 &&
        inet_ntop(AF_INET, &local.sin_addr, buf, sizeof buf)) {
      out = buf;
    }
  }
  if (fd >= 0) close(fd);
  freeaddrinfo(res);
  return out;
}

// The Gloo transport binds to --dist-interface / GLOO_SOCKET_IFNAME, else to the address that
// routes to MASTER_ADDR (the loopback address when MASTER_ADDR is loopback).
std::shared_ptr<::gloo::transport::Device> gloo_device(const DistSettings& s) {
  try {
    if (!s.interface.empty())
      return ::c10d::ProcessGroupGloo::createDeviceForInterface(s.interface);
    const std::string local = local_address_towards(s.master_addr, s.master_port);
    if (!local.empty()) return ::c10d::ProcessGroupGloo::createDeviceForHostname(local);
    return ::c10d::ProcessGroupGloo::createDefaultDevice();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw CommError("cannot open the Gloo transport" +
                    (s.interface.empty() ? std::string() : " on interface '" + s.interface + "'") +
                    ": " + what.substr(0, what.find('\n')) +
                    " (choose the interface with --dist-interface or GLOO_SOCKET_IFNAME)");
  }
}

class Impl final : public C10dCommunicator {
 public:
  Impl(const ConnectOptions& o, c10::intrusive_ptr<::c10d::Store> store,
       std::vector<detail::Peer> peers);
  ~Impl() override;

  int rank() const override { return s_.rank; }
  int size() const override { return s_.world_size; }
  std::string describe() const override {
    return detail::peer_name(s_.rank, heartbeat_->peer(s_.rank)) + " of " +
           std::to_string(s_.world_size);
  }
  void barrier() override;
  void broadcast(Bytes& bytes, int root) override;
  std::vector<Bytes> all_gather(const Bytes& mine) override;
  void all_reduce_sum(std::span<float> data) override;
  void send(std::span<const std::uint8_t> bytes, int dst, std::uint32_t tag) override;
  Bytes recv(int src, std::uint32_t tag, std::size_t max_bytes) override;
  void set_current_activity(const std::string& a) override { heartbeat_->set_activity(a); }
  void abort(const std::string& why) noexcept override { heartbeat_->abort(why); }
  void finish() override;
  void wait_finished(int r) override;
  std::string failure() const override { return heartbeat_->failure(); }

 private:
  void check_peer(int r, const char* op) const;
  void run(const c10::intrusive_ptr<::c10d::Work>& work, const std::string& op);
  std::mutex& pair_mutex(std::map<std::pair<int, std::uint32_t>, std::mutex>& m, int peer,
                         std::uint32_t tag);
  void complete_sends();
  void cancel_receives() noexcept override { cancelled_ = true; }
  std::atomic<bool> cancelled_{false};
  static std::string sent_key(int src, int dst, std::uint32_t tag);
  void wait_announced(int src, std::uint32_t tag);
  struct Announced {
    std::uint64_t sent = 0, received = 0;
  };
  std::map<std::pair<int, std::uint32_t>, Announced> announced_;  // by (src, tag), its lock held
  void throw_send_error();

  DistSettings s_;
  c10::intrusive_ptr<::c10d::Store> store_;
  c10::intrusive_ptr<::c10d::ProcessGroupGloo> pg_;
  std::unique_ptr<Heartbeat> heartbeat_;
  std::mutex maps_mu_;
  std::map<std::pair<int, std::uint32_t>, std::mutex> send_mu_, recv_mu_;
  // Posted sends (a Gloo send completes only when the receiver has posted its recv): a thread
  // waits for each in turn, so that send() returns at once; the first error is kept.
  struct PendingSend {
    c10::intrusive_ptr<::c10d::Work> work;
    at::Tensor bytes;  // kept alive until sent
    int dst = 0;
  };
  std::mutex send_q_mu_;
  std::condition_variable send_q_cv_;
  std::deque<PendingSend> send_q_;
  std::size_t sends_in_flight_ = 0;
  bool closing_ = false;
  std::string send_error_;
  std::thread send_thread_;
  // Announcements of posted sends, made by their own thread (a store round trip each would
  // cost every send one): counts per key since the last store call, coalesced.
  void announce_loop();
  std::mutex announce_mu_;
  std::condition_variable announce_cv_;
  std::map<std::string, std::int64_t> to_announce_;
  bool announce_closing_ = false;
  std::thread announce_thread_;
};

Impl::Impl(const ConnectOptions& o, c10::intrusive_ptr<::c10d::Store> store,
           std::vector<detail::Peer> peers)
    : s_(o.settings), store_(std::move(store)) {
  auto opts = ::c10d::ProcessGroupGloo::Options::create(ms(s_.op_timeout_s));
  opts->devices.push_back(gloo_device(s_));
  opts->threads = 2;
  auto prefixed = c10::make_intrusive<::c10d::PrefixStore>("gloo", store_);
  try {
    // Gloo's own rendezvous waits on the store: bounded by the connect timeout, not the 300 s.
    store_->setTimeout(ms(s_.connect_timeout_s));
    pg_ = c10::make_intrusive<::c10d::ProcessGroupGloo>(prefixed, s_.rank, s_.world_size, opts);
    store_->setTimeout(ms(s_.op_timeout_s));
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw CommError("the Gloo process group did not connect: " + what.substr(0, what.find('\n')));
  }
  // The heartbeat has its own connection: a blocked store call elsewhere never delays it.
  DistSettings client = s_;
  client.connect_timeout_s = std::max(1.0, s_.heartbeat_timeout_s);
  heartbeat_ = std::make_unique<Heartbeat>(detail::open_store(client, false), s_, std::move(peers),
                                           o.on_lost, o.exit_grace_s);
  send_thread_ = std::thread([this] {
    name_this_thread("c10d-sends");
    complete_sends();
  });
  announce_thread_ = std::thread([this] {
    name_this_thread("c10d-announce");
    announce_loop();
  });
}

Impl::~Impl() {
  {
    std::lock_guard<std::mutex> lock(send_q_mu_);
    closing_ = true;
  }
  send_q_cv_.notify_all();
  send_thread_.join();
  {
    std::lock_guard<std::mutex> lock(announce_mu_);
    announce_closing_ = true;
  }
  announce_cv_.notify_all();
  announce_thread_.join();
  heartbeat_.reset();
  pg_.reset();
}

void Impl::complete_sends() {
  std::unique_lock<std::mutex> lock(send_q_mu_);
  for (;;) {
    send_q_cv_.wait(lock, [this] { return closing_ || !send_q_.empty(); });
    if (send_q_.empty()) return;
    PendingSend p = std::move(send_q_.front());
    send_q_.pop_front();
    lock.unlock();
    std::string error;
    try {
      p.work->wait(ms(s_.op_timeout_s));
    } catch (const std::exception& e) {
      const std::string what = e.what();
      error = "send to rank " + std::to_string(p.dst) +
              " failed: " + (failure().empty() ? what.substr(0, what.find('\n')) : failure());
    }
    lock.lock();
    if (send_error_.empty()) send_error_ = error;
    --sends_in_flight_;
    send_q_cv_.notify_all();
  }
}

void Impl::throw_send_error() {
  std::lock_guard<std::mutex> lock(send_q_mu_);
  if (!send_error_.empty()) throw CommError(send_error_);
}

// Every posted send completed (or failed), then the heartbeat's clean departure.
void Impl::finish() {
  {
    std::unique_lock<std::mutex> lock(send_q_mu_);
    send_q_cv_.wait(lock, [this] { return sends_in_flight_ == 0; });
  }
  throw_send_error();
  heartbeat_->finish();
}

void Impl::check_peer(int r, const char* op) const {
  if (r < 0 || r >= s_.world_size || r == s_.rank) {
    throw CommError(std::string(op) + ": rank " + std::to_string(r) + " is not another rank of " +
                    std::to_string(s_.world_size) + " (this is rank " + std::to_string(s_.rank) +
                    ")");
  }
}

void Impl::run(const c10::intrusive_ptr<::c10d::Work>& work, const std::string& op) {
  try {
    work->wait(ms(s_.op_timeout_s));
  } catch (const std::exception& e) {
    const std::string lost = failure();
    const std::string what = e.what();
    throw CommError(op + " failed on rank " + std::to_string(s_.rank) + ": " +
                    (lost.empty() ? what.substr(0, what.find('\n')) : lost));
  }
}

void Impl::barrier() { run(pg_->barrier(), "barrier"); }

void Impl::broadcast(Bytes& bytes, int root) {
  if (root < 0 || root >= s_.world_size) {
    throw CommError("broadcast: root " + std::to_string(root) + " is not a rank of " +
                    std::to_string(s_.world_size));
  }
  auto len = at::tensor({static_cast<std::int64_t>(bytes.size())}, at::kLong);
  std::vector<at::Tensor> t{len};
  run(pg_->broadcast(t, {root, 0}), "broadcast (length)");
  const auto n = static_cast<std::uint64_t>(len.item<std::int64_t>());
  if (n > kMaxMessage) {
    throw CommError("broadcast from rank " + std::to_string(root) + ": a length of " +
                    std::to_string(n) + " bytes (at most 2 GiB in one message)");
  }
  if (s_.rank != root) bytes.assign(n, 0);
  if (n == 0) return;
  std::vector<at::Tensor> data{
      at::from_blob(bytes.data(), {static_cast<std::int64_t>(n)}, at::kByte)};
  run(pg_->broadcast(data, {root, 0}), "broadcast");
}

std::vector<Bytes> Impl::all_gather(const Bytes& mine) {
  const int n = s_.world_size;
  std::vector<std::vector<at::Tensor>> lens_out(1);
  for (int r = 0; r < n; ++r) lens_out[0].push_back(at::empty({1}, at::kLong));
  std::vector<at::Tensor> lens_in{at::tensor({static_cast<std::int64_t>(mine.size())}, at::kLong)};
  run(pg_->allgather(lens_out, lens_in), "all_gather (lengths)");
  std::int64_t longest = 0;
  std::vector<std::uint64_t> lens(n);
  for (int r = 0; r < n; ++r) {
    const std::int64_t l = lens_out[0][r].item<std::int64_t>();
    if (l < 0 || static_cast<std::uint64_t>(l) > kMaxMessage) {
      throw CommError("all_gather: rank " + std::to_string(r) + " announced " + std::to_string(l) +
                      " bytes (0 to 2 GiB allowed)");
    }
    lens[r] = static_cast<std::uint64_t>(l);
    longest = std::max(longest, l);
  }
  std::vector<Bytes> out(n);
  if (longest == 0) return out;
  auto in = at::zeros({longest}, at::kByte);
  std::memcpy(in.data_ptr(), mine.data(), mine.size());
  std::vector<std::vector<at::Tensor>> data_out(1);
  for (int r = 0; r < n; ++r) data_out[0].push_back(at::empty({longest}, at::kByte));
  std::vector<at::Tensor> data_in{in};
  run(pg_->allgather(data_out, data_in), "all_gather");
  for (int r = 0; r < n; ++r) {
    const auto* p = data_out[0][r].data_ptr<std::uint8_t>();
    out[r].assign(p, p + lens[r]);
  }
  return out;
}

void Impl::all_reduce_sum(std::span<float> data) {
  if (data.empty()) return;
  std::vector<at::Tensor> t{
      at::from_blob(data.data(), {static_cast<std::int64_t>(data.size())}, at::kFloat)};
  run(pg_->allreduce(t, {::c10d::ReduceOp::SUM}), "all_reduce_sum");
}

std::mutex& Impl::pair_mutex(std::map<std::pair<int, std::uint32_t>, std::mutex>& m, int peer,
                             std::uint32_t tag) {
  std::lock_guard<std::mutex> lock(maps_mu_);
  return m[{peer, tag}];  // std::map never moves its elements
}

// A message is its length on slot 2*tag, then its bytes (copied) on slot 2*tag+1: both posted
// under one lock per (peer, tag), so concurrent senders never interleave their halves. Returns
// once posted; complete_sends() waits for the transfers.
void Impl::send(std::span<const std::uint8_t> bytes, int dst, std::uint32_t tag) {
  check_peer(dst, "send");
  if (tag > kMaxTag) throw CommError("send: tag " + std::to_string(tag) + " above kMaxTag");
  if (bytes.size() > kMaxMessage) throw CommError("send: more than 2 GiB in one message");
  throw_send_error();
  std::vector<at::Tensor> len{at::tensor({static_cast<std::int64_t>(bytes.size())}, at::kLong)};
  std::vector<at::Tensor> data{at::empty({static_cast<std::int64_t>(bytes.size())}, at::kByte)};
  if (!bytes.empty()) std::memcpy(data[0].data_ptr(), bytes.data(), bytes.size());
  std::lock_guard<std::mutex> lock(pair_mutex(send_mu_, dst, tag));
  std::vector<PendingSend> posted;
  try {
    posted.push_back({pg_->send(len, dst, static_cast<int>(2 * tag)), len[0], dst});
    if (!bytes.empty()) {
      posted.push_back({pg_->send(data, dst, static_cast<int>(2 * tag + 1)), data[0], dst});
    }
  } catch (const std::exception& e) {
    const std::string what = e.what();
    throw CommError("send to rank " + std::to_string(dst) + ": " + what.substr(0, what.find('\n')));
  }
  {
    std::lock_guard<std::mutex> q(send_q_mu_);
    for (auto& p : posted) send_q_.push_back(std::move(p));
    sends_in_flight_ += posted.size();
    send_q_cv_.notify_all();
  }
  {  // the announcement recv waits for, made by announce_loop
    std::lock_guard<std::mutex> lock(announce_mu_);
    ++to_announce_[sent_key(s_.rank, dst, tag)];
  }
  announce_cv_.notify_all();
}

void Impl::announce_loop() {
  std::unique_lock<std::mutex> lock(announce_mu_);
  for (;;) {
    announce_cv_.wait(lock, [this] { return announce_closing_ || !to_announce_.empty(); });
    if (to_announce_.empty()) return;
    std::map<std::string, std::int64_t> batch;
    batch.swap(to_announce_);
    lock.unlock();
    std::string error;
    for (const auto& [key, n] : batch) {
      try {
        store_->add(key, n);
      } catch (const std::exception& e) {
        const std::string what = e.what();
        error = "announcing a message in the store: " + what.substr(0, what.find('\n'));
      }
    }
    if (!error.empty()) {  // the sends it announced cannot complete: the next send says why
      std::lock_guard<std::mutex> q(send_q_mu_);
      if (send_error_.empty()) send_error_ = error;
    }
    lock.lock();
  }
}

std::string Impl::sent_key(int src, int dst, std::uint32_t tag) {
  return "cmpflow/sent/" + std::to_string(src) + "/" + std::to_string(dst) + "/" +
         std::to_string(tag);
}

// Until the sender has announced a message that this rank has not received yet: however long
// (a placed node may run for an hour), polling the store from every millisecond up to every
// 50 ms while nothing comes, and throwing as soon as the run has failed (a lost rank, an abort).
// Only then is the Gloo recv posted, which then completes at once: a Gloo op would time out
// after the 300 s operation timeout.
void Impl::wait_announced(int src, std::uint32_t tag) {
  Announced* found = nullptr;
  {
    std::lock_guard<std::mutex> lock(maps_mu_);
    found = &announced_[{src, tag}];  // std::map never moves its elements
  }
  Announced& a = *found;  // used under the (src, tag) recv lock
  auto delay = std::chrono::milliseconds(1);
  while (a.sent <= a.received) {
    if (cancelled_) {
      throw CommError("recv from rank " + std::to_string(src) + ": cancelled (the run stopped)");
    }
    std::int64_t sent = 0;
    try {
      sent = store_->add(sent_key(src, s_.rank, tag), 0);
    } catch (const std::exception& e) {
      const std::string what = failure().empty() ? std::string(e.what()) : failure();
      throw CommError("recv from rank " + std::to_string(src) + ": " +
                      what.substr(0, what.find('\n')));
    }
    a.sent = static_cast<std::uint64_t>(std::max<std::int64_t>(sent, 0));
    if (a.sent > a.received) break;
    if (!failure().empty()) {
      throw CommError("recv from rank " + std::to_string(src) + ": the run failed: " + failure());
    }
    std::this_thread::sleep_for(delay);
    delay = std::min(delay * 2, std::chrono::milliseconds(50));
  }
  ++a.received;
}

Bytes Impl::recv(int src, std::uint32_t tag, std::size_t max_bytes) {
  check_peer(src, "recv");
  if (tag > kMaxTag) throw CommError("recv: tag " + std::to_string(tag) + " above kMaxTag");
  std::lock_guard<std::mutex> lock(pair_mutex(recv_mu_, src, tag));
  wait_announced(src, tag);
  std::vector<at::Tensor> len{at::empty({1}, at::kLong)};
  run(pg_->recv(len, src, static_cast<int>(2 * tag)), "recv from rank " + std::to_string(src));
  const std::int64_t n = len[0].item<std::int64_t>();
  if (n < 0 || static_cast<std::uint64_t>(n) > std::min<std::uint64_t>(max_bytes, kMaxMessage)) {
    throw CommError("recv from rank " + std::to_string(src) + " (tag " + std::to_string(tag) +
                    "): a message of " + std::to_string(n) + " bytes, at most " +
                    std::to_string(max_bytes) + " expected");
  }
  Bytes out(static_cast<std::size_t>(n));
  if (n == 0) return out;
  std::vector<at::Tensor> data{at::from_blob(out.data(), {n}, at::kByte)};
  run(pg_->recv(data, src, static_cast<int>(2 * tag + 1)), "recv from rank " + std::to_string(src));
  return out;
}

void Impl::wait_finished(int r) {
  if (r < 0 || r >= s_.world_size) {
    throw CommError("wait_finished: rank " + std::to_string(r) + " is not a rank of " +
                    std::to_string(s_.world_size));
  }
  heartbeat_->wait_finished(r);
}

}  // namespace

std::unique_ptr<C10dCommunicator> C10dCommunicator::connect(const ConnectOptions& o) {
  const DistSettings& s = o.settings;
  if (s.world_size < 1 || s.rank < 0 || s.rank >= s.world_size) {
    throw CommError("rank " + std::to_string(s.rank) + " of a world of " +
                    std::to_string(s.world_size) + ": ranks are 0 to world size - 1");
  }
  auto store = detail::open_store(s, s.rank == 0);
  std::vector<detail::Peer> peers = detail::rendezvous(*store, s, o.identity);
  return std::make_unique<Impl>(o, std::move(store), std::move(peers));
}

}  // namespace cmpflow::c10d

extern "C" __attribute__((visibility("default"))) cmpflow::c10d::C10dCommunicator*
cmpflow_c10d_connect(const cmpflow::c10d::ConnectOptions* options, std::string* error) {
  try {
    return cmpflow::c10d::C10dCommunicator::connect(*options).release();
  } catch (const std::exception& e) {
    *error = e.what();
    return nullptr;
  }
}
