// `cmpflow new plugin NAME [DIR]`: writes a plugin project that builds against an installed
// cmpflow (find_package(cmpflow)), the way `cargo new` does: a CMakeLists.txt, one node with a
// contract, a GoogleTest through cmpflow/testing.hpp, a graph using the node with stock nodes,
// and a README. The files' text is in scaffold.cpp, with @NAME@ where the plugin's name goes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace cmpflow::scaffold {

// What is wrong with NAME as a plugin's name ("" if fine): the framework's plain-name characters
// without '-' (the name is also the plugin's C++ namespace and library name), starting with a
// letter.
std::string plugin_name_problem(const std::string& name);

// Writes the project into `dir`, which must not exist (its parent must); all or nothing: the
// files go to a temporary sibling directory renamed to `dir` at the end. Returns the files
// written, relative to `dir`. Throws cmpflow::Error saying what is wrong and what to do.
std::vector<std::string> new_plugin(const std::string& name, const std::filesystem::path& dir);

}  // namespace cmpflow::scaffold
