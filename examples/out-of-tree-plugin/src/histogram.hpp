// Histogram: the plugin's value type. Plain data (no cmpflow type inside), with the serializer
// the cache stores it with and checks it by when it restores it.
#pragma once

#include <cmath>
#include <cmpflow/archive.hpp>
#include <cmpflow/error.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace histogram {

struct Histogram {
  double lo = 0.0, hi = 1.0;         // the bins split [lo, hi) into counts.size() equal parts
  std::vector<std::int64_t> counts;  // one per bin

  // The bin x falls in; none when x is outside [lo, hi) or not finite.
  std::optional<std::size_t> bin_of(double x) const {
    if (!std::isfinite(x) || x < lo || x >= hi || counts.empty()) return std::nullopt;
    const auto n = counts.size();
    const auto i = static_cast<std::size_t>((x - lo) / (hi - lo) * static_cast<double>(n));
    return i < n ? i : n - 1;  // rounding at the top edge stays in the last bin
  }
  std::int64_t total() const {
    std::int64_t t = 0;
    for (auto c : counts) t += c;
    return t;
  }
};

inline void save(const Histogram& h, cmpflow::OutArchive& a) {
  a.write(h.lo);
  a.write(h.hi);
  a.write_vector(h.counts);
}

inline Histogram load(cmpflow::InArchive& a) {
  Histogram h;
  h.lo = a.read<double>();
  h.hi = a.read<double>();
  h.counts = a.read_vector<std::int64_t>();  // the archive checks the length against its size
  if (!(h.hi > h.lo) || h.counts.empty()) {
    throw cmpflow::Error("cached Histogram is corrupt (lo " + std::to_string(h.lo) + ", hi " +
                         std::to_string(h.hi) + ", " + std::to_string(h.counts.size()) +
                         " bins); clear the cache");
  }
  return h;
}

}  // namespace histogram
