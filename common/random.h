#pragma once

#include <cmath>
#include <cstdint>

namespace idvo {

// Deterministic randomness that does not depend on the standard library's distributions
// (whose algorithms differ between implementations): the same seed gives the same drive,
// byte for byte, everywhere.

// SplitMix64 (Steele, Lea, Flood 2014): a fast generator with good statistics.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi].
  int Int(int lo, int hi) {
    return lo + static_cast<int>(Next() % static_cast<uint64_t>(hi - lo + 1));
  }
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller; one value per call).
  double Normal() {
    const double u1 = 1.0 - Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  // The whole state, for checkpoints that resume exactly.
  uint64_t state() const { return state_; }
  void set_state(uint64_t state) { state_ = state; }
  // A child generator for an independent stream (objects, textures).
  Rng Fork() { return Rng(Next()); }

 private:
  uint64_t state_;
};

}  // namespace idvo
