// What the learning plugin records about torch's libraries: the BLAS behind libblas.so.3 named
// by its real path (the Debian alternatives' choice), and a warning for the reference BLAS.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>

#include "cmpflow/learning/environment.hpp"

#include <ATen/Parallel.h>
#include <future>
#include <thread>

namespace cmpflow::learning {
namespace {

using ::testing::HasSubstr;

TEST(Environment, BlasIsNamedByTheLibrarysRealPath) {
  EXPECT_EQ(blas_kind("/usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3"),
            "OpenBLAS (pthread)");
  EXPECT_EQ(blas_kind("/usr/lib/x86_64-linux-gnu/openblas-openmp/libblas.so.3"),
            "OpenBLAS (OpenMP)");
  EXPECT_EQ(blas_kind("/usr/lib/x86_64-linux-gnu/blis-pthread/libblas.so.3"), "BLIS");
  EXPECT_EQ(blas_kind("/usr/lib/x86_64-linux-gnu/blas/libblas.so.3"), "reference BLAS (netlib)");
  EXPECT_EQ(blas_kind("/opt/something/libfoo.so"), "");
}

TEST(Environment, TheFactsNameTorchItsBlasAndItsKernels) {
  const auto facts = torch_environment();
  std::map<std::string, EnvironmentFact> by_key;
  for (const auto& f : facts) by_key[f.key] = f;
  ASSERT_TRUE(by_key.count("torch"));
  EXPECT_THAT(by_key["torch"].value, HasSubstr("1."));
  ASSERT_TRUE(by_key.count("blas"));
  EXPECT_THAT(by_key["blas"].value, HasSubstr("libblas"));  // libtorch links libblas.so.3
  // Only the reference BLAS warns.
  const bool reference = by_key["blas"].value.find("reference BLAS") != std::string::npos;
  EXPECT_EQ(by_key["blas"].warning.empty(), !reference);
  EXPECT_TRUE(by_key.count("torch_cpu_capability"));
}

// Two nodes' threads: one sets its count and computes later, after the other set another count.
// The first keeps its own (before the fix, its first parallel op took the other's count, so a
// training's numbers depended on what else had just started).
TEST(Environment, AThreadKeepsTheCountItSet) {
  std::promise<void> first_set, second_set;
  std::thread first([&] {
    set_compute_threads(1);
    first_set.set_value();
    second_set.get_future().wait();
    EXPECT_EQ(at::get_num_threads(), 1);
  });
  std::thread second([&] {
    first_set.get_future().wait();
    set_compute_threads(2);
    second_set.set_value();
    EXPECT_EQ(at::get_num_threads(), 2);
  });
  first.join();
  second.join();
}

}  // namespace
}  // namespace cmpflow::learning
