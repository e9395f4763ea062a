// Registration of the value types of cmpflow_types (Camera, Image, Scene, Task, Trajectory,
// Weights, WeightDistribution, Goal, Model, Outcome, ReachMap): names, docs and the versioned
// serializers the cache uses. The common_types plugin calls it.
#pragma once

#include <cmpflow/plugin.hpp>

namespace cmpflow::common {

void register_types(Registrar& registrar);

}  // namespace cmpflow::common
