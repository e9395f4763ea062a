// Where cmpflow's data is: `share/cmpflow/` of the prefix it is installed in (the stock graphs,
// the graph schema and what plugins ship: a robot description, object sets). Found from the
// framework library's own file, so a prefix that is moved or copied elsewhere keeps working; the
// build tree has the same layout (`build/share/cmpflow/` links to the sources' data).
//
//   $CMPFLOW_DATA_DIR                   when set: it, and nothing else (an error if not a
//   directory) <dir of libcmpflow_framework.so>/../share/cmpflow        (P/lib -> P/share/cmpflow)
//
// A plugin finds its files under it: data_dir() / "objects" / "cubes.yaml".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace cmpflow {

// The data directory; throws cmpflow::Error saying where it looked and how to point at one.
std::filesystem::path data_dir();
// The same search; empty when it finds nothing (then `looked`, when given, says where it looked).
std::filesystem::path find_data_dir(std::vector<std::string>* looked = nullptr);

// The file of the executable or shared library that holds `address` (dladdr); empty when unknown.
std::filesystem::path module_file(const void* address);

}  // namespace cmpflow
