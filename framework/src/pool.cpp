#include "pool.hpp"

#include <algorithm>
#include <string>

#include "cmpflow/error.hpp"
#include "cmpflow/thread_name.hpp"

namespace cmpflow::detail {

namespace {
// The worker this thread is, in the pool it belongs to (none for other threads).
thread_local const void* current_pool = nullptr;
thread_local std::size_t current_worker = 0;
// Tasks this worker posted while running its current task (it keeps the first for itself).
thread_local int posted_during_task = 0;
constexpr std::size_t kStealBatch = 64;
}  // namespace

Pool::Pool(int threads, Handler handler) : handler_(std::move(handler)) {
  const auto n = static_cast<std::size_t>(threads < 1 ? 1 : threads);
  workers_count_ = n;
  for (std::size_t i = 0; i <= n; ++i) queues_.push_back(std::make_unique<Queue>());
  try {
    for (std::size_t i = 0; i < n; ++i) workers_.emplace_back([this, i] {
      name_this_thread("cmpflow-work" + std::to_string(i));
      loop(i);
    });
  } catch (const std::exception& e) {
    stop_workers();
    throw Error("cannot start " + std::to_string(n) + " worker threads (" + e.what() +
                "); use fewer --threads");
  }
}

Pool::~Pool() { stop_workers(); }

void Pool::stop_workers() {
  {
    std::lock_guard<std::mutex> l(sleep_m_);
    quit_ = true;
  }
  sleep_cv_.notify_all();
  for (auto& w : workers_) w.join();
  workers_.clear();
}

void Pool::post(const Task& task) {
  const bool from_worker = current_pool == this;
  Queue& q = *queues_[from_worker ? current_worker : queues_.size() - 1];
  {
    std::lock_guard<std::mutex> l(q.m);
    q.tasks.push_back(task);
  }
  queued_.fetch_add(1, std::memory_order_seq_cst);
  if (from_worker) {
    ++posted_during_task;  // the first is kept for this worker; others are woken after the task
  } else {
    wake(1);
  }
}

void Pool::wake(int n) {
  if (n <= 0 || sleepers_.load(std::memory_order_seq_cst) == 0) return;
  std::lock_guard<std::mutex> l(sleep_m_);
  if (n == 1) {
    sleep_cv_.notify_one();
  } else {
    sleep_cv_.notify_all();
  }
}

bool Pool::take(std::size_t self, Task& task) {
  {
    Queue& own = *queues_[self];
    std::lock_guard<std::mutex> l(own.m);
    if (!own.tasks.empty()) {
      task = own.tasks.back();
      own.tasks.pop_back();
      return true;
    }
  }
  // A thief takes the oldest task and up to half of the rest (at most kStealBatch) into its own
  // queue: a fan-out's thousand ready nodes then cost it one visit to the producer's lock per
  // batch, not one per task.
  std::vector<Task> batch;
  for (std::size_t k = 1; k <= queues_.size(); ++k) {
    Queue& other = *queues_[(self + k) % queues_.size()];
    {
      std::lock_guard<std::mutex> l(other.m);
      if (other.tasks.empty()) continue;
      task = other.tasks.front();
      other.tasks.pop_front();
      const std::size_t more = std::min(other.tasks.size() / 2, kStealBatch);
      batch.assign(other.tasks.begin(), other.tasks.begin() + static_cast<std::ptrdiff_t>(more));
      other.tasks.erase(other.tasks.begin(), other.tasks.begin() + static_cast<std::ptrdiff_t>(more));
    }
    if (!batch.empty()) {
      Queue& own = *queues_[self];
      std::lock_guard<std::mutex> l(own.m);
      // Oldest at the front, as in the queue they came from: the owner takes from the back.
      own.tasks.insert(own.tasks.begin(), batch.begin(), batch.end());
    }
    return true;
  }
  return false;
}

void Pool::loop(std::size_t self) {
  current_pool = this;
  current_worker = self;
  for (;;) {
    Task task;
    if (take(self, task)) {
      queued_.fetch_sub(1, std::memory_order_seq_cst);
      posted_during_task = 0;
      handler_(task);
      const int others = static_cast<int>(workers_count_) - 1;
      wake(std::min(posted_during_task - 1, others));
      continue;
    }
    std::unique_lock<std::mutex> l(sleep_m_);
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    sleep_cv_.wait(l, [&] { return quit_ || queued_.load(std::memory_order_seq_cst) > 0; });
    sleepers_.fetch_sub(1, std::memory_order_seq_cst);
    if (quit_ && queued_.load() == 0) return;
  }
}

}  // namespace cmpflow::detail
