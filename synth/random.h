#pragma once

#include "common/random.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace idvo::synth {

// Textures and lattice noise; the generator itself is common/random.h.
using idvo::Rng;

// A 32-bit integer hash (lowbias32 by C. Wellons) for lattice noise.
inline uint32_t Hash32(uint32_t x) {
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

// Smoothly interpolated lattice value noise in [0, 1), period-free, C1 continuous. The
// lattice position is split in double (world coordinates reach kilometres) and the
// interpolation runs in float, which is plenty for a texture and twice as fast.
inline float ValueNoise(double x, double y, uint32_t seed) {
  // floor without the libm call (coordinates stay far inside the int32 range).
  int32_t i = static_cast<int32_t>(x);
  int32_t j = static_cast<int32_t>(y);
  i -= x < static_cast<double>(i);
  j -= y < static_cast<double>(j);
  float tx = static_cast<float>(x - static_cast<double>(i));
  float ty = static_cast<float>(y - static_cast<double>(j));
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  constexpr float kScale = 1.0f / 16777216.0f;
  const float a = static_cast<float>(HashCell(i, j, seed) >> 8) * kScale;
  const float b = static_cast<float>(HashCell(i + 1, j, seed) >> 8) * kScale;
  const float c = static_cast<float>(HashCell(i, j + 1, seed) >> 8) * kScale;
  const float d = static_cast<float>(HashCell(i + 1, j + 1, seed) >> 8) * kScale;
  const float ab = a + (b - a) * tx;
  const float cd = c + (d - c) * tx;
  return ab + (cd - ab) * ty;
}

// Band-limited fractal noise, zero mean, roughly in [-0.5, 0.5]: octaves from wavelength
// `coarsest_m` down by halves; each octave fades out as its wavelength approaches twice the
// pixel footprint `footprint_m`, so textures never alias (they are band-limited to the image
// resolution, as the learning notes ask).
inline double BandLimitedNoise(double x, double y, double coarsest_m, int octaves,
                               double footprint_m, uint32_t seed) {
  // Frequencies rather than wavelengths: a multiplication per octave instead of divisions.
  double frequency = 1.0 / coarsest_m;
  const double nyquist = 2.0 * footprint_m;
  float sum = 0.0f;
  float amplitude = 1.0f;
  float norm = 0.0f;
  for (int o = 0; o < octaves; ++o) {
    const double ratio = nyquist * frequency;  // 1 = Nyquist
    if (ratio >= 1.0) break;
    const float fade = ratio < 0.5 ? 1.0f : static_cast<float>(2.0 * (1.0 - ratio));
    sum += fade * amplitude *
           (ValueNoise(x * frequency, y * frequency, seed + 7919U * static_cast<uint32_t>(o)) -
            0.5f);
    norm += amplitude;
    amplitude *= 0.6f;
    frequency *= 2.0;
  }
  return norm > 0.0f ? static_cast<double>(sum / norm * 1.6f) : 0.0;
}

// The share of [x - w/2, x + w/2] inside [a, b]: a box-filtered edge, so stripes and
// window frames are anti-aliased at any distance.
inline double Coverage(double x, double a, double b, double w) {
  const double lo = std::max(x - 0.5 * w, a);
  const double hi = std::min(x + 0.5 * w, b);
  return std::clamp((hi - lo) / w, 0.0, 1.0);
}

// Box-filtered periodic stripe: the share of [x - w/2, x + w/2] inside the repeated
// interval [0, on) of period `period` (exact integral of the square wave).
inline double PeriodicCoverage(double x, double on, double period, double w) {
  auto integral = [on, period](double t) {  // measure of [0, t) inside the stripes
    const double k = std::floor(t / period);
    const double r = t - k * period;
    return k * on + std::min(r, on);
  };
  const double width = std::max(w, 1e-9);
  return std::clamp((integral(x + 0.5 * width) - integral(x - 0.5 * width)) / width, 0.0, 1.0);
}

}  // namespace idvo::synth
