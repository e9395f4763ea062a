// The common_types plugin: registers every shared domain type with the framework — the value
// types (cmpflow_types), the Dataset handle (cmpflow_dataset), the report Table (cmpflow_report)
// and the Policy handle and PolicySet (cmpflow_policy; not serializable, so never cached); and one node,
// common.ExportDataset (a dataset as NumPy .npz files, for `cmpflow export dataset`).
#include "cmpflow/dataset/register.hpp"
#include "cmpflow/policy/policy.hpp"
#include "cmpflow/policy/policy_set.hpp"
#include "cmpflow/report/register.hpp"
#include "cmpflow/types/register.hpp"
#include "export_dataset_node.hpp"

CMPFLOW_PLUGIN("common", "0.1.0", registrar) {
  cmpflow::common::register_types(registrar);
  cmpflow::common::register_dataset_type(registrar);
  cmpflow::common::register_table_type(registrar);
  registrar.add_type<cmpflow::common::PolicyHandle>(
      "Policy", "a movement primitive an executor runs in closed loop (not cached)");
  registrar.add_type<cmpflow::common::PolicySet>(
      "PolicySet", "several policies for one episode, in the order drawn (not cached)");
  cmpflow::common::register_export_dataset_node(registrar);
}
