// The Chrome/Perfetto trace of a run (internal): one complete event per task (a node, an open,
// a tick, a close, a restore), on the track of the thread that ran it. Written once at the end.
// Over many ranks each rank's events are one process track ("rank r"): the other ranks send
// theirs to rank 0 (encode/add), their times taken from the moment every rank left the plan's
// broadcast (set_origin), so that the tracks line up to that collective's latency.
#pragma once

#include <chrono>
#include <filesystem>
#include <cstdint>
#include <mutex>
#include <span>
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

  // Over many ranks: the common origin, this rank's events as bytes (times from the origin),
  // and another rank's events added as the track of `rank`.
  void set_origin(Clock::time_point origin) { origin_ = origin; }
  std::vector<std::uint8_t> encode() const;
  void add(int rank, std::span<const std::uint8_t> bytes);  // throws CommError when malformed
  void set_ranks(int n) { ranks_ = n; }

 private:
  struct Event {
    std::string name;
    std::string category;
    double ts_us, dur_us;
    int tid;
    int pid = 0;  // the rank
  };
  Clock::time_point t0_;
  Clock::time_point origin_ = t0_;
  int ranks_ = 1;
  mutable std::mutex m_;
  std::vector<Event> events_;
};

// JSON string escaping (quotes, backslashes, control characters).
std::string json_escape(const std::string& s);

}  // namespace cmpflow::detail
