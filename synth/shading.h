#pragma once

#include "synth/world.h"

#include <Eigen/Core>

namespace idvo::synth {

// A colour: linear red, green, blue and an unused fourth lane (zero), one SIMD register.
using Rgb = Eigen::Array4f;

// Surface colour (linear RGB in [0, 1]) of a hit, with every pattern band-limited to the
// pixel footprint `footprint_m` (metres covered by one pixel at the hit): lane markings,
// paving joints, window frames and noise octaves fade out before they could alias.
Rgb Albedo(const Hit& hit, double footprint_m);

// Albedo lit by the sun (Lambert) and the sky (ambient); no shadows, so a surface looks
// the same from every frame (brightness constancy holds for static surfaces).
Rgb Shade(const World& world, const Hit& hit, double footprint_m);

// The sky seen along `direction` (any length): a horizon-to-zenith gradient with clouds,
// band-limited to the angular footprint `footprint_rad`.
Rgb SkyColor(const World& world, const Eigen::Vector3d& direction, double footprint_rad);

// Velodyne reflectance in [0, 1] (the albedo's luminance at a coarse footprint).
float Reflectance(const Hit& hit);

}  // namespace idvo::synth
