// The Chrome/Perfetto trace of a run (internal): one complete event per task (a node, an open,
// a tick, a close, a restore), on the track of the thread that ran it. Written once at the end.
#pragma once

#include <chrono>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace cmpflow::detail {

class Trace {
 public:
  using Clock = std::chrono::steady_clock;
  explicit Trace(Clock::time_point t0) : t0_(t0) {}

  void record(std::string name, const char* category, Clock::time_point start,
              Clock::time_point end);
  // The trace JSON (chrome://tracing, ui.perfetto.dev), written atomically.
  void write(const std::filesystem::path& file) const;

 private:
  struct Event {
    std::string name;
    const char* category;
    double ts_us, dur_us;
    int tid;
  };
  Clock::time_point t0_;
  mutable std::mutex m_;
  std::vector<Event> events_;
};

// JSON string escaping (quotes, backslashes, control characters).
std::string json_escape(const std::string& s);

}  // namespace cmpflow::detail
