#include "common/random.h"

#include <cmath>

namespace ipsim::common {
namespace {

// The Weyl increment of SplitMix64: 2^64 divided by the golden ratio, rounded to odd.
constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;
// What DeriveSeed xors into the seed before mixing it.
constexpr std::uint64_t kDeriveSeedSalt = 0x2545F4914F6CDD1DULL;

}  // namespace

std::uint64_t MixBits(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint64_t SplitMix64::Next() {
  state_ += kGoldenGamma;
  return MixBits(state_);
}

double SplitMix64::Uniform01() {
  // 53 bits fill a double's significand exactly; the low bits of SplitMix64 are as good as the
  // high ones, but taking the top ones is the usual convention (Vigna).
  return static_cast<double>(Next() >> 11) * 0x1.0p-53;
}

double StandardNormal(SplitMix64& rng) {
  while (true) {
    const double x = 2.0 * rng.Uniform01() - 1.0;
    const double y = 2.0 * rng.Uniform01() - 1.0;
    const double s = x * x + y * y;
    // s == 0 would take log(0); the rejection probability is 1 - pi/4.
    if (s > 0.0 && s < 1.0) {
      return x * std::sqrt(-2.0 * std::log(s) / s);
    }
  }
}

namespace {

// The ziggurat of the standard normal density f(x) = exp(-x^2 / 2) with 128 layers of equal
// area V; R is the start of the tail (Marsaglia and Tsang 2000, Doornik 2005).
constexpr int kZigguratLayers = 128;
constexpr double kZigguratR = 3.442619855899;
constexpr double kZigguratV = 9.91256303526217e-3;

struct ZigguratTables {
  // x[i]: right edge of layer i (x[0] = V / f(R), the bottom layer's width including its tail;
  // x[1] = R; x[128] = 0); ratio[i] = x[i + 1] / x[i], below which a point lies in the part of
  // layer i that is inside the density for sure.
  double x[kZigguratLayers + 1];
  double ratio[kZigguratLayers];

  ZigguratTables() {
    double f = std::exp(-0.5 * kZigguratR * kZigguratR);
    x[0] = kZigguratV / f;
    x[1] = kZigguratR;
    x[kZigguratLayers] = 0.0;
    for (int i = 2; i < kZigguratLayers; ++i) {
      x[i] = std::sqrt(-2.0 * std::log(kZigguratV / x[i - 1] + f));
      f = std::exp(-0.5 * x[i] * x[i]);
    }
    for (int i = 0; i < kZigguratLayers; ++i) ratio[i] = x[i + 1] / x[i];
  }
};

const ZigguratTables& Ziggurat() {
  static const ZigguratTables tables;
  return tables;
}

// A draw from the normal tail beyond `r` (Marsaglia 1964), positive or negative.
double NormalTail(SplitMix64& rng, double r, bool negative) {
  while (true) {
    // 1 - U lies in (0, 1]: log never sees 0.
    const double x = std::log(1.0 - rng.Uniform01()) / r;
    const double y = std::log(1.0 - rng.Uniform01());
    if (-2.0 * y >= x * x) return negative ? x - r : r - x;
  }
}

// The rest of a ziggurat draw whose first try, the 64 bits `bits` of one Next(), missed the fast
// path (about 1% of the draws): the tail or the wedge of that try's layer, and further tries.
double ZigguratNormalSlowPath(std::uint64_t bits, SplitMix64& rng) {
  const ZigguratTables& z = Ziggurat();
  while (true) {
    const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
    const int i = static_cast<int>(bits & (kZigguratLayers - 1));
    if (std::abs(u) < z.ratio[i]) return u * z.x[i];
    if (i == 0) return NormalTail(rng, kZigguratR, u < 0.0);
    // The wedge of layer i, between the density at x[i] and at x[i + 1].
    const double x = u * z.x[i];
    const double f0 = std::exp(-0.5 * (z.x[i] * z.x[i] - x * x));
    const double f1 = std::exp(-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x));
    if (f1 + rng.Uniform01() * (f0 - f1) < 1.0) return x;
    bits = rng.Next();
  }
}

}  // namespace

double ZigguratNormal(SplitMix64& rng) { return ZigguratNormalSlowPath(rng.Next(), rng); }

void ZigguratNormalsAsSecondDraws(std::uint64_t seed, std::uint64_t first_stream_id, std::size_t n,
                                  std::uint64_t* stream_seed, double* normal) {
  const ZigguratTables& z = Ziggurat();
  // DeriveSeed with its first (per-seed) mix hoisted, and SplitMix64's Next() written out on the
  // stream's state: the same operations, so the same bits.
  const std::uint64_t mixed_seed = MixBits(seed ^ kDeriveSeedSalt);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t derived = MixBits(mixed_seed + kGoldenGamma * (first_stream_id + k + 1));
    stream_seed[k] = derived;
    const std::uint64_t state = derived + 2 * kGoldenGamma;  // Past the first draw.
    const std::uint64_t bits = MixBits(state);
    const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
    const int i = static_cast<int>(bits & (kZigguratLayers - 1));
    if (std::abs(u) < z.ratio[i]) {
      normal[k] = u * z.x[i];
    } else {
      SplitMix64 rng(state);
      normal[k] = ZigguratNormalSlowPath(bits, rng);
    }
  }
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream_id) {
  // Mixing the seed first keeps nearby seeds apart; multiplying the id by an odd constant is a
  // bijection, so for one seed distinct ids reach the final (bijective) mix as distinct values.
  return MixBits(MixBits(seed ^ kDeriveSeedSalt) + kGoldenGamma * (stream_id + 1));
}

}  // namespace ipsim::common
