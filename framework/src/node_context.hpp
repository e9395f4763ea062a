// The Context a node sees in a graph run (internal): one per open/close and per tick. It reads
// inputs from the producers' outputs and writes outputs through the scheduler, checking each
// against the node's contract.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "cmpflow/node.hpp"

namespace cmpflow::detail {

class Scheduler;

class NodeContext : public Context {
 public:
  NodeContext(Scheduler& run, std::size_t index, std::int64_t tick)
      : run_(run), index_(index), tick_(tick) {}
  bool has_input(const std::string& port) const override;
  const Value& input(const std::string& port) const override;
  void output(const std::string& port, Value value) override;
  void set_ticks(std::int64_t n) override;
  std::int64_t ticks() const override;
  std::int64_t tick() const override { return tick_; }
  std::uint64_t seed() const override;
  std::filesystem::path artifacts_dir() const override;
  int threads() const override;
  void progress(double done, double total, const std::string& message) override;
  void log(const std::string& message) override;
  bool stop_requested() const override;
  Communicator& communicator() const override;

 protected:
  const Params& params_() const override;
  const std::string& node_id_() const override;
  const TypeInfo& output_type(const std::string& port) const override;
  const TypeInfo& type(const std::string& name) const override;

 private:
  const Port& declared_output(const std::string& port) const;

  Scheduler& run_;
  std::size_t index_;
  std::int64_t tick_;
};

}  // namespace cmpflow::detail
