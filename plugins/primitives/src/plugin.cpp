// The primitives plugin: RBF weights (position and force space), ProMP distributions, DMP
// rollouts and closed-loop policies, as nodes. See docs/primitives.md.
#include <cmpflow/plugin.hpp>

#include "node_util.hpp"

CMPFLOW_PLUGIN("primitives", "0.1.0", registrar) {
  cmpflow::primitives::nodes::register_fit_nodes(registrar);
  cmpflow::primitives::nodes::register_rollout_nodes(registrar);
  cmpflow::primitives::nodes::register_promp_nodes(registrar);
  cmpflow::primitives::nodes::register_demo_nodes(registrar);
}
