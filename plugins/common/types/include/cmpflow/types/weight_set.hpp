// Several draws of weights for one image and task: the further samples of a CMP that a deployed
// robot may choose among (e.g. "CMP, best of S": docs/baxter.md, "Choosing among samples").
// Every member has the same basis and space.
#pragma once

#include <vector>

#include "cmpflow/types/weights.hpp"

namespace cmpflow::common {

struct WeightSet {
  std::vector<Weights> draws;
};

}  // namespace cmpflow::common
