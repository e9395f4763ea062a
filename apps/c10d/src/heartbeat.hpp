// The heartbeat: a thread that sets this rank's `cmpflow/hb/<rank>` (a counter and the current
// activity) every interval on its own store connection, and watches every other rank's; a rank
// whose counter has not moved for the timeout is lost. Also carries aborts and clean finishes.
// Internal to cmpflow_c10d.
#pragma once

#include <torch/csrc/distributed/c10d/Store.hpp>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cmpflow/c10d/dist_settings.hpp"
#include "store_util.hpp"

namespace cmpflow::c10d::detail {

class Heartbeat {
 public:
  using OnFail = std::function<void(const std::string&)>;
  Heartbeat(c10::intrusive_ptr<::c10d::Store> store, const DistSettings& s, std::vector<Peer> peers,
            OnFail on_fail, double exit_grace_s);
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

  void set_activity(const std::string& activity);
  // Marks this rank finished; rank 0 then waits for every rank to finish (or the run to fail).
  void finish();
  void abort(const std::string& why) noexcept;
  void wait_finished(int rank);  // throws CommError when the run fails first
  std::string failure() const;
  const Peer& peer(int rank) const { return peers_[rank]; }

 private:
  void run();
  void beat();
  void watch();
  void fail(const std::string& message);
  void publish_abort(const std::string& message, int lost) noexcept;
  void keep_store_until_seen(int skip_a, int skip_b);
  void stop();
  void throw_if_failed() const;
  std::string store_failure(const std::exception& e) const;

  c10::intrusive_ptr<::c10d::Store> store_;
  DistSettings s_;
  std::vector<Peer> peers_;
  OnFail on_fail_;
  double exit_grace_s_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stopping_ = false;
  bool fail_started_ = false;
  bool leaving_ = false;  // finish() called on a rank other than 0
  std::string activity_ = "joining";
  std::string failure_;
  std::uint64_t counter_ = 0;
  std::vector<std::string> last_value_;
  std::vector<std::chrono::steady_clock::time_point> last_change_;
  std::vector<bool> finished_;
  std::thread thread_;
};

}  // namespace cmpflow::c10d::detail
