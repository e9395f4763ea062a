// Console progress: on a terminal one status line redrawn in place (a bar per active node);
// otherwise plain lines, at most one per node every `interval` seconds, plus each node's last.
// The remaining time is the node's own pace since its first report, times the work left.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <ostream>

#include "cmpflow/executor.hpp"

namespace cmpflow {
namespace {

using Clock = std::chrono::steady_clock;

class ConsoleProgress : public ProgressSink {
 public:
  ConsoleProgress(std::ostream& out, bool tty, double interval, std::function<double()> clock)
      : out_(out), tty_(tty), interval_(interval), clock_(std::move(clock)) {
    if (!clock_) {
      clock_ = [] {
        return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
      };
    }
  }

  void progress(const std::string& node, double done, double total,
                const std::string& message) override {
    const double now = clock_();
    Entry& e = entries_[node];
    if (!e.started) {
      e.started = true;
      e.first_time = now;
      e.first_done = done;
    }
    e.done = done;
    e.total = total;
    e.message = message;
    e.left = -1;
    if (total > 0 && done > e.first_done && now > e.first_time) {
      e.left = (now - e.first_time) / (done - e.first_done) * std::max(0.0, total - done);
    }
    const bool last = total > 0 && done >= total;
    if (tty_) {
      if (last) entries_.erase(node);
      redraw();
      return;
    }
    if (last || !e.ever || now - e.printed >= interval_) {
      e.printed = now;
      e.ever = true;
      out_ << "[" << node << "] " << line(e) << "\n" << std::flush;
    }
    if (last) entries_.erase(node);
  }

  void log(const std::string& node, const std::string& message) override {
    if (tty_) out_ << "\r\033[K";
    out_ << "[" << node << "] " << message << "\n";
    if (tty_) redraw();
    out_ << std::flush;
  }

  void finish() override {
    if (tty_) out_ << "\r\033[K" << std::flush;
    entries_.clear();
  }

 private:
  struct Entry {
    double done = 0, total = 0;
    std::string message;
    bool started = false;                 // first_*: the first report, where the pace starts
    double first_time = 0, first_done = 0;
    double left = -1;                     // seconds; -1 before the pace is known
    double printed = 0;
    bool ever = false;
  };

  static std::string line(const Entry& e) {
    std::string s;
    if (e.total > 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.0f/%.0f (%.0f%%)", e.done, e.total,
                    100.0 * e.done / e.total);
      s = buf;
      if (e.left >= 0 && e.done < e.total) s += " ~" + format_remaining(e.left) + " left";
    }
    if (!e.message.empty()) s += (s.empty() ? "" : " ") + e.message;
    return s;
  }

  void redraw() {
    std::string s;
    for (const auto& [node, e] : entries_) {
      std::string bar;
      if (e.total > 0) {
        const int width = 20;
        const int fill = static_cast<int>(std::lround(width * std::min(1.0, e.done / e.total)));
        bar = "[" + std::string(fill, '#') + std::string(width - fill, '.') + "] ";
      }
      s += (s.empty() ? "" : " | ") + node + " " + bar + line(e);
    }
    if (s.size() > 200) s = s.substr(0, 197) + "...";
    out_ << "\r\033[K" << s << std::flush;
  }

  std::ostream& out_;
  bool tty_;
  double interval_;
  std::function<double()> clock_;
  std::map<std::string, Entry> entries_;
};

class SilentProgress : public ProgressSink {
 public:
  void progress(const std::string&, double, double, const std::string&) override {}
  void log(const std::string&, const std::string&) override {}
};

}  // namespace

std::unique_ptr<ProgressSink> make_console_progress(std::ostream& out, bool tty, double interval_s,
                                                    std::function<double()> clock) {
  return std::make_unique<ConsoleProgress>(out, tty, interval_s, std::move(clock));
}

std::string format_remaining(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%lds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  }
  return buf;
}
std::unique_ptr<ProgressSink> make_silent_progress() { return std::make_unique<SilentProgress>(); }

}  // namespace cmpflow
