// Console progress: on a terminal one status line redrawn in place (a bar per active node);
// otherwise plain lines, at most one per node every `interval` seconds, plus each node's last.
#include <chrono>
#include <cmath>
#include <map>
#include <ostream>

#include "cmpflow/executor.hpp"

namespace cmpflow {
namespace {

using Clock = std::chrono::steady_clock;

class ConsoleProgress : public ProgressSink {
 public:
  ConsoleProgress(std::ostream& out, bool tty, double interval)
      : out_(out), tty_(tty), interval_(interval) {}

  void progress(const std::string& node, double done, double total,
                const std::string& message) override {
    const auto now = Clock::now();
    Entry& e = entries_[node];
    e.done = done;
    e.total = total;
    e.message = message;
    const bool last = total > 0 && done >= total;
    if (tty_) {
      if (last) entries_.erase(node);
      redraw();
      return;
    }
    const double since = std::chrono::duration<double>(now - e.printed).count();
    if (last || !e.ever || since >= interval_) {
      e.printed = now;
      e.ever = true;
      out_ << "[" << node << "] " << line(done, total, message) << "\n" << std::flush;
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
    Clock::time_point printed;
    bool ever = false;
  };

  static std::string line(double done, double total, const std::string& message) {
    std::string s;
    if (total > 0) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.0f/%.0f (%.0f%%)", done, total, 100.0 * done / total);
      s = buf;
    }
    if (!message.empty()) s += (s.empty() ? "" : " ") + message;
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
      s += (s.empty() ? "" : " | ") + node + " " + bar + line(e.done, e.total, e.message);
    }
    if (s.size() > 200) s = s.substr(0, 197) + "...";
    out_ << "\r\033[K" << s << std::flush;
  }

  std::ostream& out_;
  bool tty_;
  double interval_;
  std::map<std::string, Entry> entries_;
};

class SilentProgress : public ProgressSink {
 public:
  void progress(const std::string&, double, double, const std::string&) override {}
  void log(const std::string&, const std::string&) override {}
};

}  // namespace

std::unique_ptr<ProgressSink> make_console_progress(std::ostream& out, bool tty, double interval_s) {
  return std::make_unique<ConsoleProgress>(out, tty, interval_s);
}
std::unique_ptr<ProgressSink> make_silent_progress() { return std::make_unique<SilentProgress>(); }

}  // namespace cmpflow
