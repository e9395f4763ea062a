#include "dist_plan.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "cmpflow/atomic_file.hpp"
#include "cmpflow/hash.hpp"

namespace cmpflow::detail {
namespace fs = std::filesystem;

namespace {

bool output_serializable(const Port& p, const Registry& registry) {
  const TypeInfo* t = registry.find_type(p.type);
  return t != nullptr && t->serializable();
}

bool all_serializable(const ResolvedNode& n, const Registry& registry) {
  for (const auto& p : n.contract().outputs()) {
    if (!output_serializable(p, registry)) return false;
  }
  return true;
}

}  // namespace

bool may_share_ticks(const ResolvedNode& n, const Registry& registry) {
  const Contract& c = n.contract();
  if (!(c.has_stream_output() || c.has_stream_input()) || !c.is_reentrant()) return false;
  for (const auto& p : c.outputs()) {
    if (p.kind != Port::kStream) return false;
  }
  return all_serializable(n, registry);
}

void place_nodes(const ResolvedGraph& g, const Registry& registry, DistPlan& plan) {
  const std::size_t n = g.nodes.size();
  plan.owner.assign(n, 0);
  std::vector<std::size_t> placed;  // single-owner nodes heavy enough to spread
  for (std::size_t i = 0; i < n; ++i) {
    if (plan.state[i] != DistPlan::kRun) continue;  // restored or skipped: rank 0
    const Contract& c = g.nodes[i].contract();
    if (plan.size > 1 && c.runs_data_parallel(g.nodes[i].params) && !c.has_stream_input() &&
        !c.has_stream_output()) {
      plan.owner[i] = DistPlan::kAll;
    } else if (may_share_ticks(g.nodes[i], registry)) {
      plan.owner[i] = DistPlan::kShared;
    } else if (plan.cost[i] >= DistPlan::kPlaceAboveSeconds) {
      placed.push_back(i);
    }
  }
  // The longest first, each to the least loaded rank (ties: the lower index, the lower rank).
  std::stable_sort(placed.begin(), placed.end(),
                   [&](std::size_t a, std::size_t b) { return plan.cost[a] > plan.cost[b]; });
  std::vector<double> load(static_cast<std::size_t>(plan.size), 0.0);
  for (std::size_t i : placed) {
    const auto r = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    plan.owner[i] = static_cast<int>(r);
    load[r] += plan.cost[i];
  }
  // Values without a serializer cannot travel: such a node and every node reading such an
  // output run on rank 0, unshared (repeated until nothing moves: a move can expose another).
  for (bool moved = true; moved;) {
    moved = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (plan.state[i] == DistPlan::kSkip || plan.owner[i] == DistPlan::kAll) continue;
      const auto& outs = g.nodes[i].contract().outputs();
      for (std::size_t k = 0; k < outs.size(); ++k) {
        if (output_serializable(outs[k], registry)) continue;
        auto pin = [&](std::size_t j) {
          if (plan.owner[j] != 0 && plan.owner[j] != DistPlan::kAll) {
            plan.owner[j] = 0;
            moved = true;
          }
        };
        pin(i);
        for (std::size_t c : g.nodes[i].consumers) {
          if (plan.state[c] != DistPlan::kRun) continue;
          for (const auto& in : g.nodes[c].inputs) {
            if (in.producer == i && in.out_index == k) pin(c);
          }
        }
      }
    }
  }
}

// ---- the broadcast form ----

Bytes DistPlan::encode() const {
  BytesWriter w;
  w.u32(0x43504431u);  // "CPD1"
  w.u32(static_cast<std::uint32_t>(size)).u32(static_cast<std::uint32_t>(threads));
  w.u64(state.size());
  for (std::size_t i = 0; i < state.size(); ++i) {
    w.u32(state[i]).u32(keep[i]).u32(static_cast<std::uint32_t>(owner[i] + 2));
    w.u64(std::bit_cast<std::uint64_t>(cost[i]));
  }
  return w.take();
}

DistPlan DistPlan::decode(const Bytes& bytes, std::size_t nodes) {
  BytesReader r(bytes, "the plan rank 0 broadcast");
  if (r.u32() != 0x43504431u) throw CommError("the plan rank 0 broadcast has another format");
  DistPlan p;
  p.size = static_cast<int>(r.u32());
  p.threads = static_cast<int>(r.u32());
  if (r.u64() != nodes) {
    throw CommError("the plan rank 0 broadcast is for another graph (its node count differs)");
  }
  if (p.size < 1 || p.threads < 1 || p.threads > 65536) {
    throw CommError("the plan rank 0 broadcast has a bad world size or thread count");
  }
  for (std::size_t i = 0; i < nodes; ++i) {
    const std::uint32_t state = r.u32(), keep = r.u32(), owner = r.u32();
    const double cost = std::bit_cast<double>(r.u64());
    if (state > kSkip || keep > 1 || owner > static_cast<std::uint32_t>(p.size) + 1 ||
        !std::isfinite(cost)) {
      throw CommError("the plan rank 0 broadcast has a bad entry for node " + std::to_string(i));
    }
    p.state.push_back(static_cast<std::uint8_t>(state));
    p.keep.push_back(static_cast<std::uint8_t>(keep));
    p.owner.push_back(static_cast<int>(owner) - 2);
    p.cost.push_back(cost);
  }
  r.expect_end();
  return p;
}

// ---- needs ----

Needs::Needs(const ResolvedGraph& g, const DistPlan& plan) : plan_(plan) {
  const std::size_t n = g.nodes.size();
  const auto size = static_cast<std::size_t>(plan.size);
  out_.resize(n);
  ticks_.assign(n, std::vector<char>(size, 0));
  for (std::size_t i = 0; i < n; ++i) {
    out_[i].resize(g.nodes[i].contract().outputs().size());
    for (auto& need : out_[i]) {
      need.ranks.assign(size, 0);
      if (plan.keep[i]) need.ranks[0] = 1;
    }
    if (plan.keep[i]) ticks_[i][0] = 1;
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (plan.state[c] != DistPlan::kRun) continue;  // restored or skipped: reads nothing
    for (const auto& in : g.nodes[c].inputs) {
      Need& need = out_[in.producer][in.out_index];
      const bool stream = in.out_port->kind == Port::kStream;
      if (plan.owner[c] < 0) {  // shared ticks, or every rank
        if (stream) {
          need.tick_owner = true;
          std::fill(ticks_[in.producer].begin(), ticks_[in.producer].end(), 1);
        } else {
          std::fill(need.ranks.begin(), need.ranks.end(), 1);
        }
      } else {
        need.ranks[static_cast<std::size_t>(plan.owner[c])] = 1;
        if (stream) ticks_[in.producer][static_cast<std::size_t>(plan.owner[c])] = 1;
      }
    }
  }
}

bool Needs::value(std::size_t node, std::size_t out, int rank) const {
  return out_[node][out].ranks[static_cast<std::size_t>(rank)] != 0;
}

bool Needs::packet(std::size_t node, std::size_t out, std::int64_t tick, int rank) const {
  const Need& need = out_[node][out];
  return need.ranks[static_cast<std::size_t>(rank)] != 0 ||
         (need.tick_owner && static_cast<int>(tick % plan_.size) == rank);
}

bool Needs::ticks(std::size_t node, int rank) const {
  return ticks_[node][static_cast<std::size_t>(rank)] != 0;
}

bool Needs::any_value(std::size_t node, int rank) const {
  for (std::size_t k = 0; k < out_[node].size(); ++k) {
    if (value(node, k, rank)) return true;
  }
  return false;
}

bool Needs::any_packet(std::size_t node, std::int64_t tick, int rank) const {
  for (std::size_t k = 0; k < out_[node].size(); ++k) {
    if (packet(node, k, tick, rank)) return true;
  }
  return false;
}

// ---- the cost history ----

namespace {

fs::path costs_file(const fs::path& cache_dir, const std::string& graph_name) {
  return cache_dir / "times" / (sha256_hex(graph_name).substr(0, 24) + ".tsv");
}

}  // namespace

std::map<std::string, double> read_costs(const fs::path& cache_dir, const std::string& graph_name) {
  std::map<std::string, double> out;
  std::ifstream in(costs_file(cache_dir, graph_name));
  std::string line;
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos || tab == 0 || tab > 256) continue;
    char* end = nullptr;
    const double s = std::strtod(line.c_str() + tab + 1, &end);
    if (end == line.c_str() + tab + 1 || *end != '\0' || !std::isfinite(s) || s < 0) continue;
    out[line.substr(0, tab)] = s;
  }
  return out;
}

void record_costs(const fs::path& cache_dir, const std::string& graph_name,
                  const std::map<std::string, double>& seconds) {
  if (seconds.empty()) return;
  std::map<std::string, double> all = read_costs(cache_dir, graph_name);
  for (const auto& [id, s] : seconds) all[id] = s;
  std::ostringstream text;
  for (const auto& [id, s] : all) {
    if (id.find_first_of("\t\n") != std::string::npos) continue;
    text << id << '\t' << s << '\n';
  }
  const fs::path file = costs_file(cache_dir, graph_name);
  fs::create_directories(file.parent_path());
  write_file_atomic(file, text.str());
}

}  // namespace cmpflow::detail
