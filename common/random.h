#pragma once

/// @file
/// The project's one family of random streams (DESIGN.md, determinism rules): a SplitMix64
/// generator, a standard normal draw written here rather than taken from the standard library
/// (whose distributions differ between implementations), and the derivation of independent
/// stream seeds from a scenario seed and a stable stream id.

#include <cstddef>
#include <cstdint>

namespace ipsim::common {

/// The SplitMix64 generator (Steele, Lea, Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a 64-bit state advanced by a Weyl sequence and passed through a
/// bijective mixing function. Small, fast and fully determined by its seed; every random stream
/// of the project is one of these.
class SplitMix64 {
 public:
  /// A stream fully determined by `seed` (any value, zero included).
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

  /// The next 64 random bits.
  std::uint64_t Next();

  /// A uniform draw from [0, 1): the top 53 bits of Next() times 2^-53, so every value is exactly
  /// representable and 1 is never returned.
  double Uniform01();

  /// A uniform draw from [lower, upper): lower + (upper - lower) Uniform01().
  double Uniform(double lower, double upper) { return lower + (upper - lower) * Uniform01(); }

 private:
  std::uint64_t state_;
};

/// The SplitMix64 output function (a bijection of the 64-bit integers with good avalanche): the
/// building block of DeriveSeed, exposed for callers that hash their own stream ids.
std::uint64_t MixBits(std::uint64_t x);

/// A standard normal draw (mean 0, variance 1) by Marsaglia's polar method, consuming pairs of
/// uniforms from `rng` until one falls inside the unit disc. The second normal of the pair is
/// discarded so that the draw has no hidden state besides `rng` itself. Uses only +, *, sqrt
/// (exact in IEEE 754) and log.
double StandardNormal(SplitMix64& rng);

/// A standard normal draw (mean 0, variance 1) by the ziggurat method (Marsaglia and Tsang, "The
/// ziggurat method for generating random variables", J. Stat. Softw. 2000) in Doornik's form
/// ("An improved ziggurat method to generate normal random samples", 2005): 128 layers, the
/// layer chosen by the low 7 bits and the uniform made of the top 53 bits of the same Next(), so
/// that the two are independent. Exact in distribution like StandardNormal, but about 99% of the
/// draws take one Next(), a multiplication and a comparison, and only the rest (the wedges and
/// the tail beyond 3.44) call exp or log: for per-pixel noise, where StandardNormal's log and
/// sqrt dominate. The two functions give different values for the same stream.
double ZigguratNormal(SplitMix64& rng);

/// The seeds of `n` consecutive derived streams and the normal that each gives as its second
/// draw: for k in [0, n), stream_seed[k] = DeriveSeed(seed, first_stream_id + k), and normal[k]
/// is, bit for bit, what `SplitMix64 rng(stream_seed[k]); rng.Next(); ZigguratNormal(rng)`
/// returns. For per-pixel streams (a row of an image, a stream per pixel) whose first draw only
/// some pixels need (they take it as SplitMix64(stream_seed[k]).Uniform01()), where a call or
/// three per stream would cost more than the draws: DeriveSeed's mixing of `seed` is done once
/// and the ziggurat's fast path runs inline.
void ZigguratNormalsAsSecondDraws(std::uint64_t seed, std::uint64_t first_stream_id, std::size_t n,
                                  std::uint64_t* stream_seed, double* normal);

/// The seed of the stream `stream_id` of the scenario seed `seed` (a frame index, a sensor id, a
/// pixel index...). For a fixed `seed`, distinct ids give distinct seeds (the map is a
/// composition of bijections), and the outputs of related ids (k, k+1) are decorrelated by the
/// mixing, so streams derived this way are independent for practical purposes. Nesting
/// (DeriveSeed(DeriveSeed(seed, sensor), frame)) gives hierarchical streams. A consumer's root
/// seed comes from StreamSeed() (common/random_streams.h), never from DeriveSeed on the scenario
/// seed directly, so that no two consumers share a stream.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream_id);

}  // namespace ipsim::common
