// The common_types plugin: registers every shared domain type (Trajectory, Scene, ...).
#include "cmpflow/common/types.hpp"

CMPFLOW_PLUGIN("common", "0.1.0", registrar) { cmpflow::common::register_all_types(registrar); }
