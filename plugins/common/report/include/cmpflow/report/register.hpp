// Registration of the report Table as the value type "Table" (name, doc, cache serializer).
// The common_types plugin calls it.
#pragma once

#include <cmpflow/plugin.hpp>

namespace cmpflow::common {

void register_table_type(Registrar& registrar);

}  // namespace cmpflow::common
