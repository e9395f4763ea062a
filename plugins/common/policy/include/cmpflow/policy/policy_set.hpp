// Several policies for one episode, in the order drawn: the alternatives an executor may choose
// among (sampling.MakePolicies -> baxter.ExecutePolicy's `alternatives`; docs/baxter.md,
// "Choosing among samples"). Registered as "PolicySet"; like Policy, never cached.
#pragma once

#include <memory>
#include <vector>

#include "cmpflow/policy/policy.hpp"

namespace cmpflow::common {

struct PolicySet {
  std::vector<std::shared_ptr<const Policy>> policies;
};

}  // namespace cmpflow::common
