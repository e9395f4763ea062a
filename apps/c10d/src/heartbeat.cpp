// The heartbeat thread: beat, watch the others, fail the run when one is lost.
#include "heartbeat.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "cmpflow/comm.hpp"
#include "cmpflow/thread_name.hpp"

namespace cmpflow::c10d::detail {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kMaxActivity = 1000;

std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(seconds * 1000));
}

// "node 'x'" from a heartbeat value "counter\nactivity" another rank wrote (bounded: a value
// longer than this rank would write is not printed).
std::string activity_of(const std::string& value) {
  if (value.size() > kMaxActivity + 32) return "(an oversized heartbeat value)";
  const auto nl = value.find('\n');
  return nl == std::string::npos ? "" : value.substr(nl + 1);
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}

}  // namespace

Heartbeat::Heartbeat(c10::intrusive_ptr<::c10d::Store> store, const DistSettings& s,
                     std::vector<Peer> peers, OnFail on_fail, double exit_grace_s)
    : store_(std::move(store)),
      s_(s),
      peers_(std::move(peers)),
      on_fail_(std::move(on_fail)),
      exit_grace_s_(exit_grace_s),
      last_value_(s.world_size),
      last_change_(s.world_size, Clock::now()),
      finished_(s.world_size, false) {
  thread_ = std::thread([this] {
    name_this_thread("c10d-heartbeat");
    run();
  });
}

Heartbeat::~Heartbeat() { stop(); }

void Heartbeat::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Heartbeat::set_activity(const std::string& activity) {
  std::lock_guard<std::mutex> lock(mu_);
  activity_ = activity.substr(0, kMaxActivity);
}

std::string Heartbeat::failure() const {
  std::lock_guard<std::mutex> lock(mu_);
  return failure_;
}

void Heartbeat::throw_if_failed() const {
  const std::string f = failure();
  if (!f.empty()) throw CommError(f);
}

std::string Heartbeat::store_failure(const std::exception& e) const {
  const std::string what = std::string(e.what()).substr(0, std::string(e.what()).find('\n'));
  return s_.rank == 0 ? "the rendezvous store failed: " + what
                      : "lost " + peer_name(0, peers_[0]) + ", which hosts the rendezvous store (" +
                            what + ")";
}

void Heartbeat::run() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    lock.unlock();
    try {
      beat();
      watch();
    } catch (const std::exception& e) {
      lock.lock();
      if (leaving_) break;  // this rank finished: rank 0 may close the store any moment now
      lock.unlock();
      fail(store_failure(e));
    }
    lock.lock();
    if (!failure_.empty()) break;  // nothing more to watch; the process is ending
    cv_.wait_for(lock, ms(s_.heartbeat_interval_s), [this] { return stopping_; });
  }
}

void Heartbeat::beat() {
  std::string value;
  {
    std::lock_guard<std::mutex> lock(mu_);
    value = std::to_string(++counter_) + "\n" + activity_;
  }
  store_->set(key("hb", s_.rank), to_bytes(value));
}

void Heartbeat::watch() {
  const std::string abort = read_abort(*store_, s_.rank);
  if (!abort.empty()) {
    store_->set(key("ack", s_.rank), to_bytes("1"));
    keep_store_until_seen(abort_origin(*store_), -1);
    fail(abort);
    return;
  }
  const auto now = Clock::now();
  for (int r = 0; r < s_.world_size; ++r) {
    if (r == s_.rank || finished_[r]) continue;
    if (store_->check({key("done", r)})) {
      finished_[r] = true;
      continue;
    }
    const std::string v = to_string(store_->get(key("hb", r)));
    if (v != last_value_[r]) {
      last_value_[r] = v;
      last_change_[r] = now;
      continue;
    }
    const double silent = std::chrono::duration<double>(now - last_change_[r]).count();
    if (silent > s_.heartbeat_timeout_s) {
      const std::string doing = activity_of(v);
      const std::string msg = "lost " + peer_name(r, peers_[r]) + ": no heartbeat for " +
                              seconds(silent) + " s (the limit is " +
                              seconds(s_.heartbeat_timeout_s) + " s" +
                              (doing.empty() ? "" : "; last activity: " + doing) + ")";
      publish_abort(msg, r);  // the other ranks report the lost rank too, not this one leaving
      fail(msg);
      return;
    }
  }
}

// Once: record, tell the owner, and make sure the process ends even if a collective blocks.
void Heartbeat::fail(const std::string& message) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (fail_started_) return;
    fail_started_ = true;
  }
  if (on_fail_) on_fail_(message);  // first: waiters see the failure after the owner has
  {
    std::lock_guard<std::mutex> lock(mu_);
    failure_ = message;
  }
  cv_.notify_all();
  const double grace = exit_grace_s_;
  const int rank = s_.rank;
  std::thread([grace, rank] {
    std::this_thread::sleep_for(ms(grace));
    std::fprintf(stderr, "cmpflow: rank %d: still running %.1f s after the run failed: exit 1\n",
                 rank, grace);
    std::fflush(stderr);
    _exit(1);
  }).detach();
}

void Heartbeat::abort(const std::string& why) noexcept {
  publish_abort(peer_name(s_.rank, peers_[s_.rank]) + " failed: " + why.substr(0, 4 * kMaxActivity),
                -1);
}

// Leaves `message` for the other ranks (the first abort stays). Rank 0 hosts the store: it keeps
// it up until every other rank but `lost` has seen the abort (bounded by three heartbeats).
void Heartbeat::publish_abort(const std::string& message, int lost) noexcept {
  try {
    if (!store_->check({kAbortKey})) {
      store_->set(kAbortKey, to_bytes(std::to_string(s_.rank) + "\n" + message));
    }
    keep_store_until_seen(lost, -1);
  } catch (const std::exception&) {
    // The store is gone: the others will see rank 0 lost instead.
  }
}

// On rank 0 (the store's host): waits until every other rank but `skip_a` and `skip_b` has
// acknowledged the abort or finished, at most three heartbeats. Elsewhere returns at once.
void Heartbeat::keep_store_until_seen(int skip_a, int skip_b) {
  if (s_.rank != 0) return;
  const auto deadline = Clock::now() + ms(3 * s_.heartbeat_interval_s + 1);
  for (int r = 1; r < s_.world_size && Clock::now() < deadline; ++r) {
    while (r != skip_a && r != skip_b && !store_->check({key("ack", r)}) &&
           !store_->check({key("done", r)}) && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

void Heartbeat::finish() {
  throw_if_failed();
  if (s_.rank != 0) {
    std::lock_guard<std::mutex> lock(mu_);
    leaving_ = true;
  }
  store_->set(key("done", s_.rank), to_bytes("1"));
  if (s_.rank == 0) {
    for (int r = 1; r < s_.world_size; ++r) wait_finished(r);
  }
  stop();
}

void Heartbeat::wait_finished(int rank) {
  const std::string k = key("done", rank);
  for (;;) {
    throw_if_failed();
    bool done = false;
    try {
      done = store_->check({k});
    } catch (const std::exception& e) {
      fail(store_failure(e));
      throw_if_failed();
    }
    if (done) return;
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, std::chrono::milliseconds(50), [this] { return !failure_.empty(); });
  }
}

}  // namespace cmpflow::c10d::detail
