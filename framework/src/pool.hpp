// The executor's thread pool (internal). Each worker owns a queue: a task posted from a worker
// goes to that worker's queue and is taken back by it, newest first (a chain of nodes runs on
// one warm thread); idle workers steal the oldest task of another queue and up to half of the rest
// (a fan-out spreads over all of them, a batch per visit). Tasks are three integers, so posting allocates nothing; one handler runs them.
// Sleeping workers are woken only when there is work they could take.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace cmpflow::detail {

struct Task {
  std::uint32_t node = 0;
  std::uint32_t kind = 0;
  std::int64_t tick = -1;
};

class Pool {
 public:
  using Handler = std::function<void(const Task&)>;
  // Starts `threads` workers (throws Error, with no thread left running, if they cannot start).
  Pool(int threads, Handler handler);
  ~Pool();
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  void post(const Task& task);

 private:
  struct alignas(64) Queue {
    std::mutex m;
    std::deque<Task> tasks;
  };
  void loop(std::size_t self);
  bool take(std::size_t self, Task& task);
  void wake(int n);
  void stop_workers();

  Handler handler_;
  std::size_t workers_count_ = 1;
  std::vector<std::unique_ptr<Queue>> queues_;  // one per worker, plus one for outside posts
  std::vector<std::thread> workers_;
  std::atomic<std::int64_t> queued_{0};
  std::atomic<int> sleepers_{0};
  std::mutex sleep_m_;
  std::condition_variable sleep_cv_;
  bool quit_ = false;
};

}  // namespace cmpflow::detail
