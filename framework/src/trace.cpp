#include "trace.hpp"

#include <atomic>
#include <cstdio>
#include <sstream>

#include "cmpflow/atomic_file.hpp"

namespace cmpflow::detail {

namespace {
int thread_track() {
  static std::atomic<int> next{0};
  thread_local int id = next++;
  return id;
}
}  // namespace

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += c;
    }
  }
  return o;
}

void Trace::record(std::string name, const char* category, Clock::time_point start,
                   Clock::time_point end) {
  Event e{std::move(name), category,
          std::chrono::duration<double, std::micro>(start - t0_).count(),
          std::chrono::duration<double, std::micro>(end - start).count(), thread_track()};
  std::lock_guard<std::mutex> l(m_);
  events_.push_back(std::move(e));
}

void Trace::write(const std::filesystem::path& file) const {
  std::ostringstream out;
  out << "{\"traceEvents\":[\n";
  std::lock_guard<std::mutex> l(m_);
  for (std::size_t k = 0; k < events_.size(); ++k) {
    const Event& ev = events_[k];
    out << (k ? ",\n" : "") << "{\"name\":\"" << json_escape(ev.name) << "\",\"cat\":\""
        << ev.category << "\",\"ph\":\"X\",\"pid\":1,\"tid\":" << ev.tid << ",\"ts\":" << ev.ts_us
        << ",\"dur\":" << ev.dur_us << "}";
  }
  out << "\n],\"displayTimeUnit\":\"ms\"}\n";
  write_file_atomic(file, out.str());
}

}  // namespace cmpflow::detail
