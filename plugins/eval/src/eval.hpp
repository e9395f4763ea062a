// The eval plugin's node classes and shared helpers (internal header).
#pragma once

#include <cmpflow/plugin.hpp>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cmpflow/report/table.hpp"

namespace cmpflow::eval {

// The paper's published numbers (shared/reference/cmp-method.md), keyed by (row, column).
// Table 1: CLL, rows NN / "CMP, z ~ N(0, I)" / "CMP, learned prior", columns "D=1000 sim" ...
// Table 2: real Baxter, rows NN / "CMP − SAS − LN" / "CMP − LN" / CMP, columns success ...
const std::map<std::pair<std::string, std::string>, double>& paper_table(const std::string& name);

// Writes `table` as <dir>/<stem>.md and <dir>/<stem>.csv.
void write_table_files(const common::Table& table, const std::filesystem::path& dir,
                       const std::string& stem);

void register_tables(Registrar& r);
void register_figures(Registrar& r);
void register_curves(Registrar& r);
void register_report(Registrar& r);
void register_paired(Registrar& r);

}  // namespace cmpflow::eval
