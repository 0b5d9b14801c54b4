#include "synth/shading.h"

#include "synth/random.h"

#include <algorithm>
#include <cmath>

namespace idvo::synth {
namespace {

Rgb C(double r, double g, double b) {
  return Rgb(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b), 0.0f);
}
Rgb Grey(double g) { return C(g, g, g); }

Rgb Mix(const Rgb& a, const Rgb& b, double t) {
  return a + (b - a) * static_cast<float>(std::clamp(t, 0.0, 1.0));
}

// A colour picked from a small palette by a hash.
Rgb Palette(uint32_t seed, const double (*colours)[3], int count) {
  const double* c = colours[Hash32(seed) % static_cast<uint32_t>(count)];
  return C(c[0], c[1], c[2]);
}

double Noise(double x, double y, double coarsest, int octaves, double footprint, uint32_t seed) {
  return BandLimitedNoise(x, y, coarsest, octaves, footprint, seed);
}

Rgb Road(const Hit& hit, double f) {
  const Footprint fp(f);
  const double s = hit.u, l = hit.v;
  double g = 0.30 + 0.16 * Noise(s, l, 4.0, 4, f, 11) + 0.12 * Noise(s, l, 0.3, 3, f, 12);
  // Parking bay separators on the strip, edge lines, the dashed centre line.
  double paint = 0.0;
  paint = std::max(paint, Coverage(l, -1.825, -1.675, fp));
  paint = std::max(paint, Coverage(l, 1.69, 1.81, fp) * PeriodicCoverage(s, 3.0, 9.0, fp));
  paint = std::max(paint, Coverage(l, 5.10, 5.25, fp));
  paint = std::max(paint, Coverage(l, -4.1, -2.4, fp) * PeriodicCoverage(s, 0.12, 5.6, fp));
  const Rgb asphalt = C(g * 0.97, g, g * 1.05);
  return Mix(asphalt, C(0.86, 0.86, 0.82), 0.9 * paint);
}

Rgb Pavement(const Hit& hit, double f) {
  const Footprint fp(f);
  const double s = hit.u, l = hit.v;
  constexpr double kTile = 0.4;
  // Per-tile brightness, faded out once a tile is smaller than ~2 pixels.
  const double tile_weight = std::clamp(1.0 - (f - 0.05) * (1.0 / 0.15), 0.0, 1.0);
  const double tile = CellValue(static_cast<int32_t>(std::floor(s * (1.0 / kTile))),
                                static_cast<int32_t>(std::floor(l * (1.0 / kTile))), 21) -
                      0.5;
  double g = 0.55 + 0.12 * tile_weight * tile + 0.08 * Noise(s, l, 1.6, 5, f, 22);
  const double joint = std::max(PeriodicCoverage(s + 0.01, 0.02, kTile, fp),
                                PeriodicCoverage(l + 0.01, 0.02, kTile, fp));
  g = g * (1.0 - 0.45 * joint);
  return C(g * 1.02, g, g * 0.95);
}

Rgb Lot(const Hit& hit, double f) {
  const double x = hit.u, y = hit.v;
  const double mix = std::clamp(0.5 + 1.6 * Noise(x, y, 9.0, 3, f, 31), 0.0, 1.0);
  const Rgb grass = C(0.22, 0.36, 0.13), dirt = C(0.44, 0.37, 0.27);
  const double detail = 1.0 + 0.45 * Noise(x, y, 1.5, 6, f, 32);
  return Mix(grass, dirt, mix) * detail;
}

Rgb Kerb(const Hit& hit, double f) {
  const double g = 0.62 + 0.1 * Noise(hit.u, hit.v * 4.0, 1.0, 6, f, 41);
  return C(g, g, g * 0.97);
}

Rgb Facade(const Hit& hit, double f) {
  const Footprint fp(f);
  constexpr double kWalls[][3] = {{0.78, 0.70, 0.56}, {0.62, 0.30, 0.22}, {0.70, 0.70, 0.68},
                                  {0.86, 0.84, 0.78}, {0.80, 0.62, 0.36}, {0.52, 0.55, 0.58},
                                  {0.68, 0.42, 0.30}, {0.74, 0.78, 0.70}};
  const uint32_t seed = hit.seed;
  const Rgb wall = Palette(seed, kWalls, 8);
  const double u = hit.u, v = hit.v;
  if (hit.extra < 0.0) {  // roof
    return C(0.3, 0.3, 0.32) * (1.0 + 0.3 * Noise(u, v, 2.0, 6, f, seed));
  }
  Rgb colour = wall * (1.0 + 0.4 * Noise(u, v, 2.0, 5, f, seed + 1));
  // Masonry courses (brick), rendered bands at every floor, or large stone blocks.
  const uint32_t style = Hash32(seed * 31U + 7U) % 3U;
  if (style == 0) {
    const double course = std::floor(v * (1.0 / 0.075));
    const double shift = (course - 2.0 * std::floor(0.5 * course)) * 0.125;  // odd courses
    const double mortar = std::max(PeriodicCoverage(v + 0.006, 0.012, 0.075, fp),
                                   PeriodicCoverage(u + shift + 0.006, 0.012, 0.25, fp));
    const double brick = CellValue(static_cast<int32_t>(std::floor((u + shift) * 4.0)),
                                   static_cast<int32_t>(course), seed) -
                         0.5;
    const double brick_weight = std::clamp(1.0 - (f - 0.02) * 20.0, 0.0, 1.0);
    colour = Mix(colour * (1.0 + 0.3 * brick_weight * brick), C(0.82, 0.80, 0.76), 0.7 * mortar);
  } else if (style == 1) {
    colour = Mix(colour, colour * 0.72, PeriodicCoverage(v + 0.15, 0.3, 3.0, fp));
  } else {
    const double joints = std::max(PeriodicCoverage(v + 0.01, 0.02, 0.6, fp),
                                   PeriodicCoverage(u + 0.01, 0.02, 1.1, fp));
    colour = Mix(colour, colour * 0.6, 0.8 * joints);
  }
  // Bays of windows; floors 3 m high; a door or a shop window in every ground-floor bay.
  const double pitch = 2.3 + 1.5 * CellValue(static_cast<int32_t>(seed), 1, 51);
  const double width = std::min(1.3, 0.55 * pitch);
  const double bay = std::floor(u / pitch);
  const double x = u - bay * pitch;
  if (u < 0.4 || u > hit.extra - 0.4) return colour;
  const double fade = std::clamp(1.0 - (f - 0.25) * 2.0, 0.0, 1.0);  // windows average out far away
  const double floor_index = std::floor(v * (1.0 / 3.0));
  const double y = v - floor_index * 3.0;
  const Rgb frame = C(0.9, 0.9, 0.88);
  // Glass reflects the street (bright and dark smears), split by a mullion and a transom.
  auto glass_at = [&] {
    const Rgb glass = C(0.16, 0.2, 0.27) * (1.0 + 1.1 * Noise(u * 0.7, v, 1.5, 3, f, seed + 2));
    const double bars = std::max(Coverage(x, 0.5 * pitch - 0.03, 0.5 * pitch + 0.03, fp),
                                 Coverage(y, 1.55, 1.61, fp));
    return Mix(glass, C(0.85, 0.85, 0.83), bars);
  };
  double a0 = 0.5 * (pitch - width), a1 = a0 + width, b0 = 0.9, b1 = 2.4;
  if (floor_index == 0) {
    const bool door = (Hash32(seed ^ static_cast<uint32_t>(bay) * 2654435761U) % 4) == 0;
    if (door) {
      a0 = 0.5 * (pitch - 1.1);
      a1 = a0 + 1.1;
      b0 = 0.0;
      b1 = 2.2;
    } else {
      a0 = 0.3;
      a1 = pitch - 0.3;
      b0 = 0.5;
      b1 = 2.6;
    }
    const double outer =
        Coverage(x, a0 - 0.08, a1 + 0.08, fp) * Coverage(y, b0 - 0.08, b1 + 0.08, fp);
    const double inner = Coverage(x, a0, a1, fp) * Coverage(y, b0, b1, fp);
    colour = Mix(colour, frame, fade * (outer - inner));
    if (inner <= 0.0) return colour;
    const Rgb fill = door ? C(0.35, 0.22, 0.14) * (1.0 + 0.3 * Noise(u, v * 3, 0.5, 3, f, seed + 3))
                          : glass_at();
    return Mix(colour, fill, fade * inner);
  }
  const double outer =
      Coverage(x, a0 - 0.07, a1 + 0.07, fp) * Coverage(y, b0 - 0.07, b1 + 0.07, fp);
  const double inner = Coverage(x, a0, a1, fp) * Coverage(y, b0, b1, fp);
  // A sill under every window.
  const double sill = Coverage(x, a0 - 0.15, a1 + 0.15, fp) * Coverage(y, b0 - 0.2, b0 - 0.07, fp);
  colour = Mix(colour, frame * 0.8, fade * sill);
  colour = Mix(colour, frame, fade * (outer - inner));
  if (inner <= 0.0) return colour;
  return Mix(colour, glass_at(), fade * inner);
}

Rgb Car(const Hit& hit, double f) {
  const Footprint fp(f);
  constexpr double kPaints[][3] = {{0.65, 0.08, 0.07}, {0.10, 0.20, 0.55}, {0.70, 0.72, 0.74},
                                   {0.06, 0.06, 0.07}, {0.90, 0.90, 0.88}, {0.12, 0.35, 0.18},
                                   {0.80, 0.55, 0.10}, {0.35, 0.36, 0.40}};
  // Additive grime and reflections, so that dark paints carry texture too.
  const Rgb paint =
      Palette(hit.seed, kPaints, 8) + Grey(0.12 * Noise(hit.u, hit.v, 1.0, 5, f, hit.seed));
  if (hit.extra < 0.0) return paint;  // roof
  const double v = hit.v;
  const double tyres = Coverage(v, 0.0, 0.38, fp);
  const double windows = Coverage(v, 0.95, 1.35, fp) * Coverage(hit.u, 0.25, hit.extra - 0.25, fp);
  // Door seams, a trim line and a bright reflection band along the body.
  const double seams = PeriodicCoverage(hit.u + 0.02, 0.04, 1.15, fp) * Coverage(v, 0.4, 0.95, fp);
  const double trim = Coverage(v, 0.62, 0.68, fp);
  const double highlight = Coverage(v, 0.78, 0.9, fp);
  Rgb colour = Mix(paint, paint * 0.4, seams);
  colour = Mix(colour, C(0.75, 0.75, 0.75), 0.6 * trim);
  colour = Mix(colour, colour + Grey(0.25), highlight);
  colour = Mix(colour, C(0.05, 0.05, 0.05), tyres);
  const Rgb glass = C(0.14, 0.16, 0.2) + Grey(0.14 * Noise(hit.u, v, 0.8, 4, f, hit.seed + 5));
  return Mix(colour, glass, windows);
}

}  // namespace

Rgb Albedo(const Hit& hit, double f) {
  switch (hit.material) {
    case Material::kRoad:
      return Road(hit, f);
    case Material::kPavement:
      return Pavement(hit, f);
    case Material::kLot:
      return Lot(hit, f);
    case Material::kKerb:
      return Kerb(hit, f);
    case Material::kFacade:
      return Facade(hit, f);
    case Material::kCar:
      return Car(hit, f);
    case Material::kPole: {
      const double g = 0.42 + 0.12 * Noise(hit.u * 4.0, hit.v, 1.0, 5, f, hit.seed);
      return C(g, g, g * 1.04);
    }
    case Material::kTrunk: {
      const double g = 1.0 + 0.4 * Noise(hit.u * 3.0, hit.v * 0.5, 0.6, 5, f, hit.seed);
      return C(0.30, 0.22, 0.15) * g;
    }
    case Material::kCrown: {
      const double leaf = Noise(hit.u, hit.v, 1.2, 6, f, hit.seed);
      return Mix(C(0.12, 0.26, 0.08), C(0.45, 0.62, 0.22), 0.5 + 1.6 * leaf);
    }
    case Material::kSky:
      break;
  }
  return C(0.5, 0.5, 0.5);
}

Rgb Shade(const World& world, const Hit& hit, double f) {
  const double diffuse = std::max(0.0, hit.normal.dot(world.sun()));
  const Rgb c = Albedo(hit, f) * (0.5 + 0.62 * diffuse);
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

Rgb SkyColor(const World& world, const Eigen::Vector3d& direction, double footprint_rad) {
  const Eigen::Vector3d d = direction.normalized();
  const double elevation = std::asin(std::clamp(d.z(), -1.0, 1.0));
  Rgb colour = Mix(C(0.78, 0.84, 0.90), C(0.36, 0.56, 0.86), elevation * (1.0 / 0.9));
  // Clouds on a plane 1 km up, seen through the direction; footprint grows with distance.
  if (d.z() > 0.02) {
    const double k = 1000.0 / d.z();
    const double x = d.x() * k, y = d.y() * k;
    const double footprint = footprint_rad * k / std::max(d.z(), 0.1);
    const double cloud =
        std::clamp(2.2 * (Noise(x, y, 900.0, 7, footprint, world.seed()) + 0.08), 0.0, 1.0);
    colour = Mix(colour, C(0.95, 0.95, 0.96), cloud);
  }
  return colour;
}

float Reflectance(const Hit& hit) {
  const Rgb a = Albedo(hit, 0.3);  // coarse: only the large-scale pattern matters
  return static_cast<float>(std::clamp(0.299 * a.x() + 0.587 * a.y() + 0.114 * a.z(), 0.0, 1.0));
}

}  // namespace idvo::synth
