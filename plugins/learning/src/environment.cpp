#include "cmpflow/learning/environment.hpp"

#include <ATen/Parallel.h>
#include <ATen/Version.h>
#include <dlfcn.h>
#include <link.h>
#include <torch/version.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace cmpflow::learning {
namespace {

// The real paths of the loaded shared libraries whose names say BLAS.
std::vector<std::string> loaded_blas_libraries() {
  std::vector<std::string> found;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        const std::string file = std::filesystem::path(name).filename().string();
        if (file.find("blas") != std::string::npos || file.find("mkl_rt") != std::string::npos) {
          std::error_code ec;
          const auto real = std::filesystem::canonical(name, ec);
          static_cast<std::vector<std::string>*>(out)->push_back(ec ? name : real.string());
        }
        return 0;
      },
      &found);
  return found;
}

// A line of at::show_config() that starts with `prefix` (after "  - "), without the prefix.
std::string config_line(const std::string& config, const std::string& prefix) {
  std::istringstream in(config);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find(prefix);
    if (at != std::string::npos) return line.substr(at + prefix.size());
  }
  return "";
}

}  // namespace

void set_compute_threads(int threads) {
  const int n = std::max(1, threads);
  // torch's count is per thread, but a thread's first parallel op sets it to the count the
  // process last stored (lazy_init_num_threads): were that first op to come after another node set
  // its own count, this thread would compute with that one. get_num_threads() makes the lazy
  // initialisation happen now, inside libtorch, before this thread's count is set.
  (void)at::get_num_threads();
  at::set_num_threads(n);
  using SetThreads = void (*)(int);
  static const auto openblas_set =
      reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  // OpenBLAS's count is process-wide: one node's setting would change another's mid-training, and
  // a GEMM's rounding may follow it. It stays at one thread (torch's GEMMs are the small fully
  // connected layers; the convolutions run in oneDNN on torch's threads).
  if (openblas_set) openblas_set(1);
}

void set_blas_threads(int threads) {
  using SetThreads = void (*)(int);
  static const auto openblas_set =
      reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (openblas_set) openblas_set(std::max(1, threads));
}

std::string blas_kind(const std::string& real_path) {
  const auto has = [&](const char* s) { return real_path.find(s) != std::string::npos; };
  if (has("openblas-pthread")) return "OpenBLAS (pthread)";
  if (has("openblas-openmp")) return "OpenBLAS (OpenMP)";
  if (has("openblas-serial")) return "OpenBLAS (serial)";
  if (has("openblas")) return "OpenBLAS";
  if (has("blis")) return "BLIS";
  if (has("atlas")) return "ATLAS";
  if (has("mkl")) return "MKL";
  if (has("/blas/libblas")) return "reference BLAS (netlib)";
  return "";
}

std::vector<EnvironmentFact> torch_environment() {
  std::vector<EnvironmentFact> facts;
  facts.push_back({"torch", TORCH_VERSION, ""});
  const std::string config = at::show_config();
  const std::string capability = config_line(config, "CPU capability usage: ");
  if (!capability.empty()) facts.push_back({"torch_cpu_capability", capability, ""});
  const std::string onednn = config_line(config, "MKL-DNN ");
  if (!onednn.empty()) facts.push_back({"onednn", onednn.substr(0, onednn.find(' ')), ""});
  // libblas.so.3 is what libtorch links; an implementation's own library may be loaded too.
  auto libraries = loaded_blas_libraries();
  std::stable_partition(libraries.begin(), libraries.end(), [](const std::string& l) {
    return std::filesystem::path(l).filename().string().rfind("libblas", 0) == 0;
  });
  if (libraries.empty()) {
    facts.push_back({"blas", "none loaded", ""});
    return facts;
  }
  const std::string& lib = libraries.front();
  const std::string kind = blas_kind(lib);
  std::string value = (kind.empty() ? "unknown" : kind) + " at " + lib;
  using ConfigFn = char* (*)();
  if (auto get_config = reinterpret_cast<ConfigFn>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) {
    value += " (" + std::string(get_config()) + ")";
  }
  std::string warning;
  if (kind == "reference BLAS (netlib)") {
    warning = "torch's BLAS is the reference BLAS (" + lib +
              "): matrix products run ~50x slower; apt-get install libopenblas0-pthread";
  }
  facts.push_back({"blas", value, warning});
  return facts;
}

}  // namespace cmpflow::learning
