// A test program's scratch directory: one per process under the system temp directory
// (cmpflow_<program>_<pid>), removed when the program ends. Not created here: a test that needs
// it to exist creates it.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace cmpflow::test_support {

inline std::filesystem::path scratch_dir(const std::string& program) {
  struct Scratch {
    std::filesystem::path dir;
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Scratch s{std::filesystem::temp_directory_path() /
                         ("cmpflow_" + program + "_" + std::to_string(::getpid()))};
  return s.dir;
}

}  // namespace cmpflow::test_support
