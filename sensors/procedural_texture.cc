#include "sensors/procedural_texture.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ipsim::sensors {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A well-mixed 32-bit hash of a lattice point and a seed (Chris Wellons' lowbias32 finalizer),
/// so that the textures need no random-number generator state.
uint32_t Hash(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = x * 0x9E3779B1u ^ (y + 0x7F4A7C15u) * 0x85EBCA77u ^ seed * 0xC2B2AE3Du;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

/// Hash mapped to [0, 1).
double Unit(uint32_t x, uint32_t y, uint32_t seed) { return Hash(x, y, seed) / 4294967296.0; }

/// Value noise in [0, 1) on a `cells` x `cells` lattice over the unit square, wrapping at its
/// edges so that textures tile; s and t in [0, 1).
double PeriodicNoise(double s, double t, int cells, uint32_t seed) {
  const double x = s * cells, y = t * cells;
  const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
  const double fx = x - i, fy = y - j;
  // Smoothstep weights keep the noise continuous in slope, so it has no lattice-aligned creases
  // that a corner detector would pick up as fake features.
  const double wx = fx * fx * (3.0 - 2.0 * fx), wy = fy * fy * (3.0 - 2.0 * fy);
  auto at = [&](int a, int b) {
    return Unit(static_cast<uint32_t>(((a % cells) + cells) % cells),
                static_cast<uint32_t>(((b % cells) + cells) % cells), seed);
  };
  const double bottom = at(i, j) + wx * (at(i + 1, j) - at(i, j));
  const double top = at(i, j + 1) + wx * (at(i + 1, j + 1) - at(i, j + 1));
  return bottom + wy * (top - bottom);
}

/// The shortest difference a - b on the unit circle, in [-0.5, 0.5].
double Wrapped(double a, double b) {
  double d = a - b;
  return d - std::round(d);
}

uint8_t ToByte(double value) {
  return static_cast<uint8_t>(std::clamp(std::lround(value * 255.0), 0L, 255L));
}

void Put(TextureImage& image, int x, int y, double r, double g, double b) {
  uint8_t* texel = &image.rgb[3 * (static_cast<size_t>(y) * image.size + x)];
  texel[0] = ToByte(r);
  texel[1] = ToByte(g);
  texel[2] = ToByte(b);
}

/// Growth rings running along s, bent by low-frequency noise and around a few knots, with fine
/// fibre noise; knots have dark cores.
void FillWoodGrain(TextureImage& image) {
  struct Knot {
    double s, t, radius;
  };
  std::vector<Knot> knots;
  for (uint32_t k = 0; k < 5; ++k)
    knots.push_back({Unit(k, 0, 11), Unit(k, 1, 11), 0.05 + 0.05 * Unit(k, 2, 11)});
  const int n = image.size;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const double s = (x + 0.5) / n, t = (y + 0.5) / n;
      // An integer number of rings across t keeps the texture periodic.
      double phase = 9.0 * t + 0.8 * PeriodicNoise(s, t, 4, 1) + 0.3 * PeriodicNoise(s, t, 8, 2);
      double core = 0.0;
      for (const Knot& knot : knots) {
        // Knots are stretched along the grain, as branches cut lengthwise are.
        const double ds = Wrapped(s, knot.s) * 0.6, dt = Wrapped(t, knot.t);
        const double r = std::sqrt(ds * ds + dt * dt) / knot.radius;
        // Rings swirl around the knot and fade out within a few knot radii.
        phase += 2.0 * std::exp(-0.5 * r * r) * r;
        // The knot itself: a dark disc with a steep rim, a blob with a well-defined corner
        // response at every scale.
        core = std::max(core, std::clamp(3.0 * (0.6 - r), 0.0, 1.0));
      }
      const double ring = 0.5 + 0.5 * std::sin(2.0 * kPi * phase);
      // Late wood (the dark part of a ring) is narrow: sharpen the ring profile.
      const double late = std::pow(ring, 4.0);
      const double fibre = PeriodicNoise(s, t, 64, 3) - 0.5;
      double r = 0.82 - 0.34 * late + 0.08 * fibre;
      double g = 0.62 - 0.30 * late + 0.07 * fibre;
      double b = 0.40 - 0.22 * late + 0.05 * fibre;
      r += (0.25 - r) * core;
      g += (0.14 - g) * core;
      b += (0.07 - b) * core;
      Put(image, x, y, r, g, b);
    }
  }
}

/// A printed label: cream paper with a red header band, lines of black "words", a blue logo
/// square and a barcode, inside a thin black border.
void FillLabel(TextureImage& image) {
  const int n = image.size;
  const double paper[3] = {0.95, 0.93, 0.86};
  std::vector<double> value(3 * static_cast<size_t>(n) * n);
  auto fill = [&](double s0, double t0, double s1, double t1, const double(&c)[3]) {
    const int x0 = static_cast<int>(s0 * n), x1 = static_cast<int>(s1 * n);
    const int y0 = static_cast<int>(t0 * n), y1 = static_cast<int>(t1 * n);
    for (int y = std::max(y0, 0); y < std::min(y1, n); ++y)
      for (int x = std::max(x0, 0); x < std::min(x1, n); ++x)
        for (int k = 0; k < 3; ++k) value[3 * (static_cast<size_t>(y) * n + x) + k] = c[k];
  };
  fill(0.0, 0.0, 1.0, 1.0, paper);
  const double black[3] = {0.08, 0.08, 0.08}, red[3] = {0.80, 0.12, 0.10},
               blue[3] = {0.10, 0.25, 0.70};
  fill(0.05, 0.05, 0.95, 0.22, red);
  fill(0.10, 0.09, 0.30, 0.18, paper);  // A white title block inside the band.
  fill(0.70, 0.28, 0.92, 0.50, blue);
  fill(0.76, 0.34, 0.86, 0.44, paper);
  // Text lines: words of hashed lengths separated by gaps.
  for (uint32_t line = 0; line < 5; ++line) {
    const double t0 = 0.28 + 0.075 * line;
    double s = 0.08;
    const double end = line < 3 ? 0.64 : 0.92;
    for (uint32_t word = 0; s < end; ++word) {
      const double length = 0.04 + 0.10 * Unit(line, word, 21);
      fill(s, t0, std::min(s + length, end), t0 + 0.04, black);
      s += length + 0.025;
    }
  }
  // Barcode: bars of hashed widths.
  double s = 0.10;
  for (uint32_t bar = 0; s < 0.90; ++bar) {
    const double width = 0.006 * (1 + Hash(bar, 0, 31) % 4);
    if (bar % 2 == 0) fill(s, 0.70, std::min(s + width, 0.90), 0.90, black);
    s += width;
  }
  // Border.
  fill(0.02, 0.02, 0.98, 0.03, black);
  fill(0.02, 0.97, 0.98, 0.98, black);
  fill(0.02, 0.02, 0.03, 0.98, black);
  fill(0.97, 0.02, 0.98, 0.98, black);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double* c = &value[3 * (static_cast<size_t>(y) * n + x)];
      Put(image, x, y, c[0], c[1], c[2]);
    }
}

void FillChecker(TextureImage& image) {
  const int n = image.size, square = n / 8;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const double v = ((x / square + y / square) % 2 == 0) ? 0.9 : 0.1;
      Put(image, x, y, v, v, v);
    }
}

}  // namespace

TextureImage MakeTexture(RenderMesh::Texture texture, int size) {
  if (size < 8 || (size & (size - 1)) != 0)
    throw std::invalid_argument("texture size " + std::to_string(size) +
                                " is not a power of two of at least 8");
  TextureImage image{size, std::vector<uint8_t>(3 * static_cast<size_t>(size) * size, 255)};
  switch (texture) {
    case RenderMesh::kNone:
      break;
    case RenderMesh::kWoodGrain:
      FillWoodGrain(image);
      break;
    case RenderMesh::kLabel:
      FillLabel(image);
      break;
    case RenderMesh::kChecker:
      FillChecker(image);
      break;
  }
  return image;
}

TextureImage Downsample(const TextureImage& image) {
  if (image.size < 2) throw std::invalid_argument("cannot downsample a 1x1 texture");
  const int n = image.size / 2;
  TextureImage half{n, std::vector<uint8_t>(3 * static_cast<size_t>(n) * n)};
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c) {
        auto at = [&](int dx, int dy) {
          return image.rgb[3 * (static_cast<size_t>(2 * y + dy) * image.size + 2 * x + dx) + c];
        };
        half.rgb[3 * (static_cast<size_t>(y) * n + x) + c] =
            static_cast<uint8_t>((at(0, 0) + at(1, 0) + at(0, 1) + at(1, 1) + 2) / 4);
      }
  return half;
}

}  // namespace ipsim::sensors
