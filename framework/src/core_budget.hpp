// The run's core budget (internal). A node whose threads are counted (its contract says
// own_thread() or depends_on_threads()) takes its thread count from the run's --threads before
// it starts and gives it back when it ends, however it ends; nodes on the pool are not counted.
// A node that does not fit waits in line, ordered by node index (the graph's topological order):
// the first in line starts before any later one, so a wide node is not overtaken for ever. Each
// request is at most the budget, so once the running nodes are done the first in line fits:
// nothing deadlocks.
#pragma once

#include <cstddef>
#include <map>
#include <mutex>
#include <vector>

namespace cmpflow::detail {

class CoreBudget {
 public:
  explicit CoreBudget(int cores);

  // Node `node` wants `cores` (clamped to [1, budget]). Returns the nodes that may start now,
  // each holding its cores: `node` itself when it fits and no node waits before it; maybe none.
  std::vector<std::size_t> request(std::size_t node, int cores);
  // Gives back what `node` holds (nothing when it holds nothing: calling twice is harmless) and
  // returns the waiting nodes that may start now, each holding its cores.
  std::vector<std::size_t> release(std::size_t node);

  int free() const;
  std::size_t waiting() const;

 private:
  std::vector<std::size_t> admit();  // under m_: the head of the line, while it fits

  const int cores_;
  mutable std::mutex m_;
  int free_;
  std::map<std::size_t, int> waiting_;  // node -> cores, in node order
  std::map<std::size_t, int> held_;     // node -> cores
};

}  // namespace cmpflow::detail
