#include "cmpflow/error.hpp"

#include <algorithm>
#include <limits>

namespace cmpflow {

std::string Location::str() const {
  if (file.empty() && line <= 0) return "";
  std::string s = file.empty() ? "<graph>" : file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  return s;
}

std::string Diagnostic::str() const {
  const std::string w = where.str();
  return (w.empty() ? "" : w + ": ") + "error: " + message;
}

Error::Error(Location where, const std::string& message)
    : std::runtime_error(Diagnostic{where, message}.str()), where_(std::move(where)) {}

namespace {
std::string join_diagnostics(const std::vector<Diagnostic>& ds) {
  std::string s;
  for (const auto& d : ds) s += (s.empty() ? "" : "\n") + d.str();
  return s;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(a[i - 1]) == std::tolower(b[j - 1]);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

GraphError::GraphError(std::vector<Diagnostic> diagnostics)
    : Error(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  const std::string* best_word = nullptr;
  for (const auto& c : candidates) {
    // Also compare against the part after the last '.', so "FitWeight" finds "primitives.FitWeights".
    std::size_t d = edit_distance(word, c);
    const auto dot = c.rfind('.');
    if (dot != std::string::npos && word.find('.') == std::string::npos) {
      d = std::min(d, edit_distance(word, c.substr(dot + 1)));
    }
    if (d < best) {
      best = d;
      best_word = &c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (best_word == nullptr || best > limit) {
    // A truncated name ("out" for "outcome") is a likely slip too.
    for (const auto& c : candidates) {
      if (word.size() >= 2 && c.size() > word.size() && c.compare(0, word.size(), word) == 0) {
        return " (did you mean '" + c + "'?)";
      }
    }
    return "";
  }
  return " (did you mean '" + *best_word + "'?)";
}

}  // namespace cmpflow
