#include "core_budget.hpp"

#include <algorithm>

namespace cmpflow::detail {

CoreBudget::CoreBudget(int cores) : cores_(std::max(1, cores)), free_(cores_) {}

std::vector<std::size_t> CoreBudget::request(std::size_t node, int cores) {
  std::lock_guard<std::mutex> l(m_);
  waiting_[node] = std::clamp(cores, 1, cores_);
  return admit();
}

std::vector<std::size_t> CoreBudget::release(std::size_t node) {
  std::lock_guard<std::mutex> l(m_);
  const auto it = held_.find(node);
  if (it == held_.end()) return {};
  free_ += it->second;
  held_.erase(it);
  return admit();
}

std::vector<std::size_t> CoreBudget::admit() {
  std::vector<std::size_t> started;
  while (!waiting_.empty() && waiting_.begin()->second <= free_) {
    const auto [node, cores] = *waiting_.begin();
    waiting_.erase(waiting_.begin());
    free_ -= cores;
    held_[node] = cores;
    started.push_back(node);
  }
  return started;
}

int CoreBudget::free() const {
  std::lock_guard<std::mutex> l(m_);
  return free_;
}

std::size_t CoreBudget::waiting() const {
  std::lock_guard<std::mutex> l(m_);
  return waiting_.size();
}

}  // namespace cmpflow::detail
