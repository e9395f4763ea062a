#include "cmpflow/data_dir.hpp"

#include <dlfcn.h>

#include <cstdlib>

#include "cmpflow/error.hpp"

namespace cmpflow {
namespace fs = std::filesystem;

fs::path module_file(const void* address) {
  Dl_info info{};
  if (dladdr(address, &info) == 0 || info.dli_fname == nullptr || *info.dli_fname == '\0') {
    return {};
  }
  std::error_code ec;
  const fs::path file = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path(info.dli_fname) : file;
}

fs::path find_data_dir(std::vector<std::string>* looked) {
  std::error_code ec;
  if (const char* env = std::getenv("CMPFLOW_DATA_DIR"); env != nullptr && *env != '\0') {
    if (looked) looked->push_back(std::string(env) + " ($CMPFLOW_DATA_DIR)");
    return fs::is_directory(env, ec) ? fs::path(env) : fs::path();
  }
  const fs::path lib = module_file(reinterpret_cast<const void*>(&find_data_dir));
  if (lib.empty()) {
    if (looked) looked->push_back("(the framework library's file is unknown)");
    return {};
  }
  const fs::path dir = lib.parent_path().parent_path() / "share" / "cmpflow";
  if (looked) looked->push_back(dir.string());
  return fs::is_directory(dir, ec) ? dir : fs::path();
}

fs::path data_dir() {
  std::vector<std::string> looked;
  fs::path dir = find_data_dir(&looked);
  if (!dir.empty()) return dir;
  std::string where;
  for (const auto& l : looked) where += (where.empty() ? "" : ", ") + l;
  throw Error("cmpflow's data directory (share/cmpflow) not found: looked in " + where +
              "; set CMPFLOW_DATA_DIR to the share/cmpflow directory of an installed cmpflow");
}

}  // namespace cmpflow
