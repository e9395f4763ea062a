// What the libFuzzer harnesses share: a scratch directory of their own (removed at exit), the
// verdict on an exception, splitting an input into parts, and seed files written at start-up.
//
// The verdict: a cmpflow::Error (GraphError included) is the program refusing bad input, which
// is what it must do; any other exception escaping the code under test (a bare std::bad_alloc,
// std::out_of_range, a yaml-cpp or HDF5 exception) is a finding, and the harness aborts so that
// libFuzzer records the input. Crashes and sanitizer reports are findings by themselves.
//
// Seeds: when $CMPFLOW_FUZZ_SEED_OUT names a directory, a harness writes the inputs it derives
// from valid files made by the project's own writers there before fuzzing starts (the CTest
// runner points it at the scratch corpus), so the seeds follow the formats as they change.
#pragma once

#include <unistd.h>

#include <cmpflow/error.hpp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace cmpflow::fuzz {

// A fresh directory under $TMPDIR for this process, removed when it exits.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::string t = (std::filesystem::temp_directory_path() / "cmpflow-fuzz-XXXXXX").string();
    if (mkdtemp(t.data()) == nullptr) std::abort();
    static std::filesystem::path keep = t;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(keep, ec);
    });
    return keep;
  }();
  return dir;
}

inline void write_file(const std::filesystem::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Parts of an input separated by kSeparator (a line no valid part contains).
inline constexpr std::string_view kSeparator = "\n#--cmpflow-fuzz-part--\n";
inline std::vector<std::string_view> split_parts(std::string_view input) {
  std::vector<std::string_view> parts;
  for (;;) {
    const auto at = input.find(kSeparator);
    parts.push_back(input.substr(0, at));
    if (at == std::string_view::npos) return parts;
    input.remove_prefix(at + kSeparator.size());
  }
}
inline std::string join_parts(const std::vector<std::string>& parts) {
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i) s += kSeparator;
    s += parts[i];
  }
  return s;
}

// Writes one seed into $CMPFLOW_FUZZ_SEED_OUT, if set.
inline void emit_seed(const std::string& name, std::string_view bytes) {
  const char* dir = std::getenv("CMPFLOW_FUZZ_SEED_OUT");
  if (dir == nullptr || *dir == '\0') return;
  std::filesystem::create_directories(dir);
  write_file(std::filesystem::path(dir) / ("gen-" + name), bytes);
}

// Runs `f` on one input: an Error is a refusal (fine), another exception a finding.
template <class F>
void expect_only_errors(F&& f) {
  try {
    f();
  } catch (const cmpflow::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: an exception other than cmpflow::Error escaped: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "finding: a non-std exception escaped\n");
    std::abort();
  }
}

}  // namespace cmpflow::fuzz
