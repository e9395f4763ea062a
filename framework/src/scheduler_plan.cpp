// The scheduler's plan (scheduler.hpp): before anything starts, which nodes run, which are
// restored from the cache and which are skipped, and why (what `run --explain` prints).
#include <set>

#include "cache.hpp"
#include "scheduler.hpp"

namespace cmpflow::detail {

void Scheduler::plan() {
  const bool lookup = use_cache();  // rank 0 alone in a run over many ranks
  keys_ = lookup ? cache_keys(g_, threads_, size_) : std::vector<std::string>(g_.nodes.size());
  reports_.resize(g_.nodes.size());
  std::vector<char> is_output(g_.nodes.size(), 0);
  for (const auto& o : g_.outputs) is_output[o.node] = 1;
  const std::set<std::string> rerun(opt_.rerun.begin(), opt_.rerun.end());
  for (const auto& id : opt_.rerun) (void)g_.index_of(id);  // throws with "did you mean"

  std::vector<char> cached(g_.nodes.size(), 0);
  if (lookup) leases_.resize(g_.nodes.size());  // only a cache lookup takes leases
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    const ResolvedNode& n = g_.nodes[i];
    NodeReport& r = reports_[i];
    r.id = n.id;
    r.type = n.contract().type();
    if (!lookup) {
      if (!opt_.cache_dir.empty()) r.reason = "--no-cache";
      continue;
    }
    bool serializable = true;
    for (const auto& p : n.contract().outputs()) {
      const TypeInfo* t = reg_.find_type(p.type);
      serializable = serializable && t != nullptr && t->serializable();
    }
    if (keys_[i].empty() || !serializable) {
      keys_[i].clear();  // nothing downstream may trust a key built on it either
      r.reason = !n.contract().is_cacheable() ? "its contract says uncacheable"
                 : !serializable             ? "an output type has no serializer"
                                             : "an upstream node is uncacheable";
      continue;
    }
    r.key = keys_[i];
    if (rerun.count(n.id)) {
      r.reason = "--rerun " + n.id;
    } else if (cache::Lease lease = cache::lease_entry(opt_.cache_dir, keys_[i])) {
      leases_[i] = std::move(lease);  // held to the end of the run: prune leaves it be
      cached[i] = 1;
      const std::string isa =
          cache::made_on_instruction_set(cache::entry_dir(opt_.cache_dir, keys_[i]));
      r.reason = "restored from the cache (key " + keys_[i].substr(0, 12) +
                 (n.contract().threads_matter() && n.threads == 0
                      ? ", made with --threads " + std::to_string(threads_)
                      : std::string()) +
                 ")" +
                 (!isa.empty() && isa != instruction_set()
                      ? "; made on another instruction set (" + isa + ", this machine " +
                            instruction_set() + "): valid results, not bit-identical to this one's"
                      : std::string());
    } else {
      r.reason = "not in the cache (key " + keys_[i].substr(0, 12) + ")";
    }
  }
  // Keys downstream of an unserializable node are not trusted either.
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    for (const auto& in : g_.nodes[i].inputs) {
      if (keys_[in.producer].empty() && !keys_[i].empty()) {
        keys_[i].clear();
        reports_[i].key.clear();
        cached[i] = 0;
        reports_[i].reason = "an upstream node is uncacheable";
      }
    }
  }
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) st_[i].run = !cached[i];
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (!cached[i]) continue;
    bool needed = is_output[i];
    for (std::size_t c : g_.nodes[i].consumers) needed = needed || st_[c].run;
    st_[i].restore = needed;
    if (!needed) {
      st_[i].phase = NodeState::kSkipped;
      leases_[i] = {};  // not restored
      reports_[i].status = NodeReport::kSkipped;
      reports_[i].reason = "cached, and nothing that runs needs its outputs";
    }
  }
  explain_threads();
}

// A node with `threads:` says in --explain how many it gets (and made its entry with).
void Scheduler::explain_threads() {
  for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
    if (g_.nodes[i].threads == 0) continue;
    std::string& reason = reports_[i].reason;
    reason += (reason.empty() ? "" : "; ") + std::string("threads: ") +
              std::to_string(threads_of(i)) + " of --threads " + std::to_string(threads_);
  }
}

}  // namespace cmpflow::detail
