#include "cmpflow/types/register.hpp"

#include "registrations.hpp"

namespace cmpflow::common {

void register_types(Registrar& registrar) {
  register_scene_types(registrar);
  register_motion_types(registrar);
  register_model_type(registrar);
  register_outcome_type(registrar);
  register_reach_map_type(registrar);
  register_perception_type(registrar);
}

}  // namespace cmpflow::common
