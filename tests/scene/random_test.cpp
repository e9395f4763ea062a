// The scene plugin's seeds and random numbers: the bytes of every dataset hang on them.
#include <gtest/gtest.h>

#include <cmpflow/scene/random.hpp>
#include <cmpflow/seed.hpp>

namespace {

using cmpflow::scene::derive_seed;
using cmpflow::scene::mix_seed;
using cmpflow::scene::Random;

TEST(Random, MixSeedIsOneSplitMix64Step) {
  // The first output of splitmix64 from state 0 (Steele, Lea & Flood's reference generator).
  EXPECT_EQ(mix_seed(0), 0xe220a8397b1dcdafULL);
  for (std::uint64_t x : {1ULL, 42ULL, 0x123456789abcdefULL, ~0ULL}) {
    EXPECT_EQ(mix_seed(x), cmpflow::splitmix64(x)) << x;
  }
}

TEST(Random, DerivedStreamsDifferAndRepeat) {
  EXPECT_EQ(derive_seed(7, 3), derive_seed(7, 3));
  EXPECT_NE(derive_seed(7, 3), derive_seed(7, 4));
  EXPECT_NE(derive_seed(7, 3), derive_seed(8, 3));
}

TEST(Random, TheSameSeedDrawsTheSameNumbers) {
  Random a(5), b(5), c(6);
  for (int i = 0; i < 100; ++i) {
    const double u = a.uniform();
    EXPECT_EQ(u, b.uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    const int k = a.uniform_int(-2, 2);
    EXPECT_EQ(k, b.uniform_int(-2, 2));
    EXPECT_GE(k, -2);
    EXPECT_LE(k, 2);
    EXPECT_EQ(a.normal(), b.normal());
  }
  EXPECT_NE(Random(5).bits(), c.bits());
}

}  // namespace
