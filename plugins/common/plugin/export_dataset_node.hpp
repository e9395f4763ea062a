// Registers common.ExportDataset (export_dataset_node.cpp).
#pragma once

#include <cmpflow/plugin.hpp>

namespace cmpflow::common {
void register_export_dataset_node(Registrar& r);
}
