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
// and a value in (0, 1) per cell; the value at lattice point (i, j) is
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
    // Two Fisher-Yates shuffles: the permutation, and the order of the values, which are
    // the cell centres (k + 1/2) / P, so that they are exactly uniform (mean 1/2).
    uint16_t order[kPeriod] = {};
    for (uint32_t k = 0; k < kPeriod; ++k) {
      perm[k] = static_cast<uint16_t>(k);
      order[k] = static_cast<uint16_t>(k);
    }
    for (uint32_t k = kPeriod - 1; k > 0; --k) {
      const uint32_t r = Hash32(k ^ 0x5bd1e995U) % (k + 1);
      const uint16_t t = perm[k];
      perm[k] = perm[r];
      perm[r] = t;
      const uint32_t q = Hash32(k * 0x27d4eb2dU + 1U) % (k + 1);
      const uint16_t u = order[k];
      order[k] = order[q];
      order[q] = u;
    }
    for (uint32_t k = 0; k < kPeriod; ++k) {
      value[k] = (static_cast<float>(order[k]) + 0.5f) / static_cast<float>(kPeriod);
    }
  }
};
inline constexpr NoiseLattice kNoiseLattice{};

// One octave of lattice value noise in [0, 1), C1 continuous, at lattice position
// (i + fx, j + fy) with fx, fy in [0, 1): smoothstep-interpolated values of the four
// surrounding lattice points.
inline float LatticeOctave(uint32_t i, uint32_t j, float fx, float fy) {
  constexpr uint32_t kMask = NoiseLattice::kMask;
  fx = fx * fx * (3.0f - 2.0f * fx);
  fy = fy * fy * (3.0f - 2.0f * fy);
  const uint32_t p0 = kNoiseLattice.perm[i & kMask] + j;
  const uint32_t p1 = kNoiseLattice.perm[(i + 1) & kMask] + j;
  const float a = kNoiseLattice.value[p0 & kMask];
  const float b = kNoiseLattice.value[p1 & kMask];
  const float c = kNoiseLattice.value[(p0 + 1) & kMask];
  const float d = kNoiseLattice.value[(p1 + 1) & kMask];
  const float ab = a + (b - a) * fx;
  const float cd = c + (d - c) * fx;
  return ab + (cd - ab) * fy;
}

// Band-limited fractal noise, zero mean, roughly in [-0.5, 0.5]: octaves from wavelength
// `coarsest_m` down by halves, amplitudes down by 0.6; each octave fades out as its
// wavelength approaches twice the pixel footprint `footprint_m`, so textures never alias
// (they are band-limited to the image resolution, as the learning notes ask). Each octave's
// lattice is offset by the seed.
//
// The lattice position is split once, in double (world coordinates reach kilometres): at
// (i0 + fx) for the coarsest octave, octave k sits at (i0 + fx) 2^k, whose integer part is
// i0 2^k + floor(fx 2^k) and whose fraction is that of fx 2^k, both exact in float.
inline double BandLimitedNoise(double x, double y, double coarsest_m, int octaves,
                               double footprint_m, uint32_t seed) {
  const double frequency = 1.0 / coarsest_m;
  // Octave k's ratio to the Nyquist frequency is ratio0 2^k: those below 1/2 count fully,
  // at most one more fades (2 (1 - ratio)), the rest are cut.
  const double ratio0 = 2.0 * footprint_m * frequency;
  if (ratio0 >= 1.0 || octaves <= 0) return 0.0;
  const double x0 = x * frequency, y0 = y * frequency;
  int32_t i0 = static_cast<int32_t>(x0);  // floor without the libm call
  int32_t j0 = static_cast<int32_t>(y0);
  i0 -= x0 < static_cast<double>(i0);
  j0 -= y0 < static_cast<double>(j0);
  const float fx = static_cast<float>(x0 - static_cast<double>(i0));
  const float fy = static_cast<float>(y0 - static_cast<double>(j0));
  uint32_t offset = Hash32(seed);
  float sum = 0.0f;
  float amplitude = 1.0f;
  float scale = 1.0f;
  double ratio = ratio0;
  const int count = std::min(octaves, 8);  // at most 8 octaves (2^-7 of the coarsest)
  int o = 0;
  for (; o < count && ratio < 1.0; ++o) {
    const float sx = fx * scale, sy = fy * scale;  // >= 0: truncation is floor
    const int32_t ix = static_cast<int32_t>(sx), iy = static_cast<int32_t>(sy);
    const float value =
        LatticeOctave((static_cast<uint32_t>(i0) << o) + static_cast<uint32_t>(ix) + offset,
                      (static_cast<uint32_t>(j0) << o) + static_cast<uint32_t>(iy) + (offset >> 16),
                      sx - static_cast<float>(ix), sy - static_cast<float>(iy));
    const float fade = ratio < 0.5 ? 1.0f : static_cast<float>(2.0 * (1.0 - ratio));
    sum += fade * amplitude * (value - 0.5f);
    amplitude *= 0.6f;
    scale *= 2.0f;
    ratio *= 2.0;
    offset += 0x9e3779b9U;  // the next octave's lattice elsewhere
  }
  // 1.6 over the sum of the amplitudes of the octaves taken (a multiplication, not a division
  // at the end of the chain).
  constexpr float kScale[] = {
      0.0f,           1.6f / 1.0f,     1.6f / 1.6f,      1.6f / 1.96f,     1.6f / 2.176f,
      1.6f / 2.3056f, 1.6f / 2.38336f, 1.6f / 2.430016f, 1.6f / 2.4580096f};
  return static_cast<double>(sum * kScale[o]);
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
  const double inverse_period = 1.0 / period;               // a constant where the period is one
  auto integral = [on, period, inverse_period](double t) {  // measure of [0, t) in the stripes
    const double k = std::floor(t * inverse_period);
    const double r = t - k * period;
    return k * on + std::min(r, on);
  };
  return std::clamp((integral(x + 0.5 * f.w) - integral(x - 0.5 * f.w)) * f.inverse, 0.0, 1.0);
}

}  // namespace idvo::synth
