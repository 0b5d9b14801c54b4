#pragma once

#include "common/random.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace idvo::synth {

// Textures and lattice noise; the generator itself is common/random.h.
using idvo::Rng;

// A 32-bit integer hash (lowbias32 by C. Wellons) for lattice noise.
constexpr uint32_t Hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

inline uint32_t HashCell(int32_t i, int32_t j, uint32_t seed) {
  return Hash32(static_cast<uint32_t>(i) * 0x8da6b343U ^ static_cast<uint32_t>(j) * 0xd8163841U ^
                seed * 0xcb1ab31fU);
}

// A value in [0, 1) for lattice cell (i, j).
inline double CellValue(int32_t i, int32_t j, uint32_t seed) {
  return static_cast<double>(HashCell(i, j, seed) >> 8) * (1.0 / 16777216.0);
}

// The lattice of value noise (Perlin's scheme): a permutation of the cells of one period
// and a value in [0, 1) per cell; the value at lattice point (i, j) is
// value[(perm[i mod P] + j) mod P]. Built at compile time from Hash32, the same in every
// build. The period, 1024 cells, is 77 m at the finest road grain and kilometres at the
// coarse octaves; the octaves' periods differ and their lattices are offset per seed, so the
// sum never repeats within a view.
struct NoiseLattice {
  static constexpr uint32_t kPeriod = 1024;
  static constexpr uint32_t kMask = kPeriod - 1;
  uint16_t perm[kPeriod] = {};
  float value[kPeriod] = {};

  constexpr NoiseLattice() {
    for (uint32_t k = 0; k < kPeriod; ++k) {
      perm[k] = static_cast<uint16_t>(k);
      value[k] = static_cast<float>(Hash32(k * 2U + 1U) >> 8) * (1.0f / 16777216.0f);
    }
    for (uint32_t k = kPeriod - 1; k > 0; --k) {  // Fisher-Yates
      const uint32_t r = Hash32(k ^ 0x5bd1e995U) % (k + 1);
      const uint16_t t = perm[k];
      perm[k] = perm[r];
      perm[r] = t;
    }
  }
};
inline constexpr NoiseLattice kNoiseLattice{};

// Smoothly interpolated lattice value noise in [0, 1), C1 continuous, its lattice shifted by
// (offset_i, offset_j) cells. The lattice position is split in double (world coordinates
// reach kilometres) and the interpolation runs in float, which is plenty for a texture.
inline float ValueNoise(double x, double y, uint32_t offset_i, uint32_t offset_j) {
  // floor without the libm call (coordinates stay far inside the int32 range).
  int32_t i = static_cast<int32_t>(x);
  int32_t j = static_cast<int32_t>(y);
  i -= x < static_cast<double>(i);
  j -= y < static_cast<double>(j);
  float tx = static_cast<float>(x - static_cast<double>(i));
  float ty = static_cast<float>(y - static_cast<double>(j));
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  constexpr uint32_t kMask = NoiseLattice::kMask;
  const uint32_t ui = static_cast<uint32_t>(i) + offset_i;
  const uint32_t uj = static_cast<uint32_t>(j) + offset_j;
  const uint32_t p0 = kNoiseLattice.perm[ui & kMask] + uj;
  const uint32_t p1 = kNoiseLattice.perm[(ui + 1) & kMask] + uj;
  const float a = kNoiseLattice.value[p0 & kMask];
  const float b = kNoiseLattice.value[p1 & kMask];
  const float c = kNoiseLattice.value[(p0 + 1) & kMask];
  const float d = kNoiseLattice.value[(p1 + 1) & kMask];
  const float ab = a + (b - a) * tx;
  const float cd = c + (d - c) * tx;
  return ab + (cd - ab) * ty;
}

// Band-limited fractal noise, zero mean, roughly in [-0.5, 0.5]: octaves from wavelength
// `coarsest_m` down by halves; each octave fades out as its wavelength approaches twice the
// pixel footprint `footprint_m`, so textures never alias (they are band-limited to the image
// resolution, as the learning notes ask). Each octave's lattice is offset by the seed.
inline double BandLimitedNoise(double x, double y, double coarsest_m, int octaves,
                               double footprint_m, uint32_t seed) {
  double frequency = 1.0 / coarsest_m;  // frequencies: a multiplication per octave
  const double nyquist = 2.0 * footprint_m;
  uint32_t offset = Hash32(seed);
  float sum = 0.0f;
  float amplitude = 1.0f;
  float norm = 0.0f;
  for (int o = 0; o < octaves; ++o) {
    const double ratio = nyquist * frequency;  // 1 = Nyquist
    if (ratio >= 1.0) break;
    const float fade = ratio < 0.5 ? 1.0f : static_cast<float>(2.0 * (1.0 - ratio));
    sum += fade * amplitude *
           (ValueNoise(x * frequency, y * frequency, offset, offset >> 16) - 0.5f);
    norm += amplitude;
    amplitude *= 0.6f;
    frequency *= 2.0;
    offset += 0x9e3779b9U;  // the next octave's lattice elsewhere
  }
  return norm > 0.0f ? static_cast<double>(sum / norm * 1.6f) : 0.0;
}

// A pixel footprint w (metres) with its inverse: the box filters below divide by it many
// times per pixel.
struct Footprint {
  explicit Footprint(double metres) : w(std::max(metres, 1e-9)), inverse(1.0 / w) {}
  double w;
  double inverse;
};

// The share of [x - w/2, x + w/2] inside [a, b]: a box-filtered edge, so stripes and
// window frames are anti-aliased at any distance.
inline double Coverage(double x, double a, double b, Footprint f) {
  const double lo = std::max(x - 0.5 * f.w, a);
  const double hi = std::min(x + 0.5 * f.w, b);
  return std::clamp((hi - lo) * f.inverse, 0.0, 1.0);
}

// Box-filtered periodic stripe: the share of [x - w/2, x + w/2] inside the repeated
// interval [0, on) of period `period` (exact integral of the square wave).
inline double PeriodicCoverage(double x, double on, double period, Footprint f) {
  const double inverse_period = 1.0 / period;  // a constant where the period is one
  auto integral = [on, period, inverse_period](double t) {  // measure of [0, t) in the stripes
    const double k = std::floor(t * inverse_period);
    const double r = t - k * period;
    return k * on + std::min(r, on);
  };
  return std::clamp((integral(x + 0.5 * f.w) - integral(x - 0.5 * f.w)) * f.inverse, 0.0, 1.0);
}

}  // namespace idvo::synth
