// Portable, seedable random numbers for everything the scene plugin draws. std::*_distribution
// are implementation-defined, so datasets would differ between standard libraries; these are
// written out (uniform from the top 53 bits, normal by Box-Muller) so that a seed fixes the bytes.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include <cmpflow/seed.hpp>

namespace cmpflow::scene {

// One splitmix64 step (cmpflow/seed.hpp): decorrelates seeds derived by adding small integers.
inline std::uint64_t mix_seed(std::uint64_t x) { return splitmix64(x); }
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  return mix_seed(seed ^ mix_seed(stream + 0x632be59bd9b4e019ULL));
}

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(mix_seed(seed)) {}

  std::uint64_t bits() { return engine_(); }
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int uniform_int(int lo, int hi) {  // inclusive
    const auto span = static_cast<std::uint64_t>(hi - lo + 1);
    return lo + static_cast<int>(engine_() % span);
  }
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = uniform();
    while (u <= 0.0) u = uniform();
    const double v = uniform();
    const double r = std::sqrt(-2.0 * std::log(u));
    spare_ = r * std::sin(2.0 * std::numbers::pi * v);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * v);
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace cmpflow::scene
