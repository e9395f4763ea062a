#include "trace.hpp"

#include <atomic>
#include <cstdio>
#include <sstream>

#include <bit>
#include <cmath>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/comm.hpp"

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
        << json_escape(ev.category) << "\",\"ph\":\"X\",\"pid\":" << ev.pid + 1
        << ",\"tid\":" << ev.tid << ",\"ts\":" << ev.ts_us << ",\"dur\":" << ev.dur_us << "}";
  }
  for (int r = 0; ranks_ > 1 && r < ranks_; ++r) {  // a named process track per rank
    out << (events_.empty() && r == 0 ? "" : ",\n") << "{\"name\":\"process_name\",\"ph\":\"M\",\"pid\":"
        << r + 1 << ",\"args\":{\"name\":\"rank " << r << "\"}}";
  }
  out << "\n],\"displayTimeUnit\":\"ms\"}\n";
  write_file_atomic(file, out.str());
}

std::vector<std::uint8_t> Trace::encode() const {
  const double shift = std::chrono::duration<double, std::micro>(origin_ - t0_).count();
  BytesWriter w;
  std::lock_guard<std::mutex> l(m_);
  w.u64(events_.size());
  for (const Event& ev : events_) {
    w.string(ev.name).string(ev.category);
    w.u64(std::bit_cast<std::uint64_t>(ev.ts_us - shift)).u64(std::bit_cast<std::uint64_t>(ev.dur_us));
    w.u32(static_cast<std::uint32_t>(ev.tid));
  }
  return w.take();
}

void Trace::add(int rank, std::span<const std::uint8_t> bytes) {
  const double shift = std::chrono::duration<double, std::micro>(origin_ - t0_).count();
  BytesReader r(bytes, "the trace rank " + std::to_string(rank) + " sent");
  const std::uint64_t n = r.u64();
  if (n > bytes.size()) throw CommError("the trace rank " + std::to_string(rank) + " sent is malformed");
  std::vector<Event> got;
  for (std::uint64_t k = 0; k < n; ++k) {
    Event ev;
    ev.name = r.string(4096);
    ev.category = r.string(64);
    ev.ts_us = std::bit_cast<double>(r.u64()) + shift;
    ev.dur_us = std::bit_cast<double>(r.u64());
    ev.tid = static_cast<int>(r.u32() & 0xffff);
    ev.pid = rank;
    if (!std::isfinite(ev.ts_us) || !std::isfinite(ev.dur_us)) {
      throw CommError("the trace rank " + std::to_string(rank) + " sent has a bad time");
    }
    got.push_back(std::move(ev));
  }
  r.expect_end();
  std::lock_guard<std::mutex> l(m_);
  for (auto& ev : got) events_.push_back(std::move(ev));
}

}  // namespace cmpflow::detail
