// The texture noise: the lattice, the octave sum's exactness and its band limit.
#include "synth/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace idvo::synth {
namespace {

TEST(NoiseLattice, IsAPermutationWithExactlyUniformValues) {
  std::vector<int> seen(NoiseLattice::kPeriod, 0);
  double mean = 0.0;
  for (uint32_t k = 0; k < NoiseLattice::kPeriod; ++k) {
    ++seen[kNoiseLattice.perm[k]];
    EXPECT_GE(kNoiseLattice.value[k], 0.0f);
    EXPECT_LT(kNoiseLattice.value[k], 1.0f);
    mean += kNoiseLattice.value[k];
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(NoiseLattice::kPeriod));
  EXPECT_NEAR(mean / NoiseLattice::kPeriod, 0.5, 1e-6);  // the cell centres, shuffled
}

// The octave sum from one lattice split equals the plain definition, each octave split in
// double at x 2^k / coarsest: the float fractions of the split are exact.
TEST(BandLimitedNoise, EqualsTheOctaveByOctaveDefinition) {
  Rng rng(17);
  double worst = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const double x = rng.Uniform(-4000.0, 4000.0), y = rng.Uniform(-300.0, 300.0);
    const double coarsest = rng.Uniform(0.3, 9.0), footprint = rng.Uniform(0.0, 0.5) * coarsest;
    const int octaves = 1 + n % 7;
    const uint32_t seed = static_cast<uint32_t>(rng.Next());
    double sum = 0.0, norm = 0.0, amplitude = 1.0;
    uint32_t offset = Hash32(seed);
    for (int o = 0; o < octaves; ++o) {
      const double frequency = std::ldexp(1.0 / coarsest, o);
      const double ratio = 2.0 * footprint * frequency;
      if (ratio >= 1.0) break;
      const double px = x * frequency, py = y * frequency;
      const double fx = std::floor(px), fy = std::floor(py);
      const float value =
          LatticeOctave(static_cast<uint32_t>(static_cast<int32_t>(fx)) + offset,
                        static_cast<uint32_t>(static_cast<int32_t>(fy)) + (offset >> 16),
                        static_cast<float>(px - fx), static_cast<float>(py - fy));
      sum += (ratio < 0.5 ? 1.0 : 2.0 * (1.0 - ratio)) * amplitude * (value - 0.5);
      norm += amplitude;
      amplitude *= 0.6;
      offset += 0x9e3779b9U;
    }
    const double expected = norm > 0.0 ? 1.6 * sum / norm : 0.0;
    worst = std::max(
        worst, std::abs(BandLimitedNoise(x, y, coarsest, octaves, footprint, seed) - expected));
  }
  // Float fractions of the coarsest split differ from per-octave double splits by < 2^-24
  // of a cell, which moves a value by far less than this.
  EXPECT_LT(worst, 1e-4);
}

TEST(BandLimitedNoise, IsZeroMeanBoundedContinuousAndBandLimited) {
  Rng rng(5);
  double mean = 0.0, square = 0.0, worst_step = 0.0, extreme = 0.0;
  constexpr int kSamples = 100000;
  for (int n = 0; n < kSamples; ++n) {
    const double x = rng.Uniform(-2000.0, 2000.0), y = rng.Uniform(-50.0, 50.0);
    const double v = BandLimitedNoise(x, y, 2.0, 5, 0.001, 9);
    mean += v;
    square += v * v;
    extreme = std::max(extreme, std::abs(v));
    // C1 lattice interpolation: a millimetre moves the value by little at 12.5 cm grain.
    worst_step =
        std::max(worst_step, std::abs(BandLimitedNoise(x + 1e-3, y, 2.0, 5, 0.001, 9) - v));
  }
  mean /= kSamples;
  const double sd = std::sqrt(square / kSamples - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_GT(sd, 0.1);
  EXPECT_LT(sd, 0.3);
  EXPECT_LT(extreme, 0.8);
  EXPECT_LT(worst_step, 0.05);
  // A footprint of half the coarsest wavelength or more leaves nothing to draw; other seeds
  // give other textures.
  EXPECT_EQ(BandLimitedNoise(3.7, 1.2, 2.0, 5, 1.0, 9), 0.0);
  EXPECT_NE(BandLimitedNoise(3.7, 1.2, 2.0, 5, 0.01, 9),
            BandLimitedNoise(3.7, 1.2, 2.0, 5, 0.01, 10));
}

}  // namespace
}  // namespace idvo::synth
