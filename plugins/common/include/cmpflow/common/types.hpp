// Registration of the shared domain types. Each type's source file in plugins/common/src adds
// its registration function with CMPFLOW_COMMON_TYPES(fn); the common_types plugin calls them all.
#pragma once

#include <cmpflow/plugin.hpp>

namespace cmpflow::common {

using TypeRegistration = void (*)(Registrar&);
bool add_type_registration(TypeRegistration fn);
void register_all_types(Registrar& registrar);

}  // namespace cmpflow::common

#define CMPFLOW_COMMON_TYPES_CAT2(a, b) a##b
#define CMPFLOW_COMMON_TYPES_CAT(a, b) CMPFLOW_COMMON_TYPES_CAT2(a, b)
#define CMPFLOW_COMMON_TYPES(fn)                                                   \
  [[maybe_unused]] static const bool CMPFLOW_COMMON_TYPES_CAT(cmpflow_common_reg_, \
                                                              __LINE__) =          \
      ::cmpflow::common::add_type_registration(&fn)
