// Registration of the Dataset handle as the value type "Dataset": the cache attaches the HDF5
// file to the entry and re-opens it (with the reader's checks) on load. The common_types plugin
// calls it.
#pragma once

#include <cmpflow/plugin.hpp>

namespace cmpflow::common {

void register_dataset_type(Registrar& registrar);

}  // namespace cmpflow::common
