// Shared by the framework tests: a session with only the test plugin, and error capture.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <cmpflow/session.hpp>

namespace cmpflow::test {

inline Session& session() {
  static Session s({std::filesystem::path(CMPFLOW_TEST_PLUGIN_ROOT) / "good"}, false);
  return s;
}

inline ResolvedGraph graph(const std::string& yaml, const std::vector<Override>& sets = {}) {
  return session().check_text(yaml, sets, "t.yaml");
}

// All diagnostics of an invalid graph, one per line; "" when the graph is valid.
inline std::string errors(const std::string& yaml, const std::vector<Override>& sets = {}) {
  try {
    graph(yaml, sets);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A fresh directory under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("cmpflow-test-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};

// The cmpflow binary run with `args` (and the test plugin), its exit code and its output.
struct CliOut {
  int code;
  std::string text;  // stdout and stderr
};
inline CliOut cli(const std::string& args) {
  const std::string cmd = std::string(CMPFLOW_BINARY) + " " + args + " --plugin-path " +
                          CMPFLOW_TEST_PLUGIN_ROOT + "/good 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) text += buf.data();
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

// A whole file as text ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline std::int64_t int_output(const RunResult& r, const std::string& name) {
  return r.outputs.at(name).value.get<std::int64_t>();
}

}  // namespace cmpflow::test
