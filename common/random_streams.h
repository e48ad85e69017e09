#pragma once

/// @file
/// The registry of the project's random streams: every consumer of randomness draws from the root
/// seed StreamSeed(scenario seed, its RandomStream), and derives its sub-streams (frame, pixel,
/// sample, restart...) from that root with DeriveSeed. Distinct registry entries give distinct
/// roots, so two consumers can never draw the same stream, however their sub-stream ids overlap.

#include <cstdint>

#include "common/random.h"

namespace ipsim::common {

/// The named random streams of a scenario. The values are stable ids (they determine every
/// random number of a run): append new streams, never renumber.
enum class RandomStream : std::uint64_t {
  kDepthNoise = 1,         ///< The depth camera's noise: sub-stream per frame, then per pixel.
  kForceTorque = 2,        ///< The wrist sensor: its gauge bias, and its noise per sample.
  kInverseKinematics = 3,  ///< Random restarts of the inverse kinematics.
  kRansac = 4,             ///< The rigid-body level's segmentation: per frame.
  kBeliefSampling = 5,     ///< Objects sampled from the belief: per sample.
  kSelector = 6,           ///< The action selector's samplers: per batch, then per action.
};

/// The root seed of `stream` in the scenario seeded `scenario_seed`.
inline std::uint64_t StreamSeed(std::uint64_t scenario_seed, RandomStream stream) {
  // The registry's ids live in their own range of stream ids (the top bit set), so a root can
  // equal no sub-stream a consumer derives from the scenario seed with a small id by mistake.
  constexpr std::uint64_t kRegistryTag = 1ULL << 63;
  return DeriveSeed(scenario_seed, kRegistryTag | static_cast<std::uint64_t>(stream));
}

}  // namespace ipsim::common
