// A relative path someone else named (another rank, a file in a repository), checked before it
// is joined to a directory of ours (internal).
#pragma once

#include <algorithm>
#include <cstddef>
#include <string>

namespace cmpflow::detail {

// Plain components only: not empty, not absolute, no "..", "." or hidden component, no NUL, at
// most `max_size` bytes. So the path stays inside whatever directory it is joined to.
inline bool safe_relative(const std::string& s, std::size_t max_size = 4096) {
  if (s.empty() || s.size() > max_size || s.front() == '/') return false;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = std::min(s.find('/', start), s.size());
    const std::string part = s.substr(start, end - start);
    if (part.empty() || part.front() == '.' || part.find('\0') != std::string::npos) return false;
    start = end + 1;
  }
  return true;
}

}  // namespace cmpflow::detail
