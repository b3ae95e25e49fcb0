// headmotion core: a small seeded generator whose sequence is the same on every platform and
// standard library (std::uniform_*_distribution is not), so that a seed gives byte-identical
// output (synthesis variants, evaluation baselines).
//
//   SplitMix64 rng(seed);
//   double u = rng.Uniform();   // (0, 1)
//   double g = rng.Gaussian();  // standard normal
#pragma once

#include <cmath>
#include <cstdint>

namespace headmotion {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in (0, 1).
  double Uniform() { return (static_cast<double>(Next() >> 11) + 0.5) * 0x1.0p-53; }
  // Uniform in [0, n) for n >= 1 (the tiny modulo bias is irrelevant here).
  uint64_t Below(uint64_t n) { return n <= 1 ? 0 : Next() % n; }
  // Standard Gumbel: -log(-log(U)).
  double Gumbel() { return -std::log(-std::log(Uniform())); }
  // Standard normal (Box-Muller, one of the pair).
  double Gaussian() {
    const double u = Uniform();
    const double v = Uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
  }

 private:
  uint64_t state_;
};

}  // namespace headmotion
