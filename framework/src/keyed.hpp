// Ordered key-value lists (a graph's args, a node's params and inputs keep the order they were
// written in), looked up and set by key (internal).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace cmpflow::detail {

template <class T>
T* find_pair(std::vector<std::pair<std::string, T>>& v, const std::string& k) {
  for (auto& [key, val] : v)
    if (key == k) return &val;
  return nullptr;
}

// Replaces the value of `k` where it is, or appends it.
template <class T>
void set_pair(std::vector<std::pair<std::string, T>>& v, const std::string& k, T value) {
  if (T* p = find_pair(v, k)) {
    *p = std::move(value);
  } else {
    v.emplace_back(k, std::move(value));
  }
}

}  // namespace cmpflow::detail
