#include "world/random.h"

#include <cmath>

namespace ipsim::world {
namespace {

// The Weyl increment of SplitMix64: 2^64 divided by the golden ratio, rounded to odd.
constexpr std::uint64_t kGoldenGamma = 0x9E3779B97F4A7C15ULL;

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

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream_id) {
  // Mixing the seed first keeps nearby seeds apart; multiplying the id by an odd constant is a
  // bijection, so for one seed distinct ids reach the final (bijective) mix as distinct values.
  return MixBits(MixBits(seed ^ 0x2545F4914F6CDD1DULL) + kGoldenGamma * (stream_id + 1));
}

}  // namespace ipsim::world
