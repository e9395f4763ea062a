// Seed mixing, written once: splitmix64 (Steele, Lea & Flood, "Fast splittable pseudorandom
// number generators", OOPSLA 2014). The finaliser turns related words (a seed plus a small index)
// into unrelated ones; the generator steps a state by the golden-ratio increment and mixes it.
// Graph resolution derives node and tick seeds with it; plugins derive their own streams with it.
#pragma once

#include <cstdint>

namespace cmpflow {

inline constexpr std::uint64_t kSplitMixIncrement = 0x9e3779b97f4a7c15ULL;

// The splitmix64 finaliser of z.
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The output of one splitmix64 step from state x: mix(x + increment).
constexpr std::uint64_t splitmix64(std::uint64_t x) { return splitmix64_mix(x + kSplitMixIncrement); }

// The generator: a tiny, fast, well-mixed stream (e.g. restart samples).
struct SplitMix64 {
  std::uint64_t state = 0;
  constexpr std::uint64_t next() { return splitmix64_mix(state += kSplitMixIncrement); }
  // Uniform in [0, 1) from the top 53 bits.
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

}  // namespace cmpflow
