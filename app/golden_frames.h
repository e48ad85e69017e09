#pragma once

/// @file
/// Golden comparison of a run's rendered frames (frames/rgb_NNNN.png and depth_NNNN.png): the
/// golden folder keeps downsampled colour references and depth hashes in frames.json.

#include <cstddef>
#include <cstdint>
#include <string>

#include "app/golden_result.h"

namespace ipsim::app {

/// The name of the golden frames manifest in a golden directory.
inline constexpr const char* kGoldenFramesManifest = "frames.json";

/// How rendered frames are compared with their golden references (frames.json).
///
/// Colour is compared by tolerance, not bytes: llvmpipe's rasterization may round differently
/// on another CPU, and a regression in what the camera sees moves many pixels by much. The golden
/// folder keeps a reference of every colour frame downsampled by `downsample` (block means), a
/// few tens of kilobytes where the full VGA PNGs are a few hundred each; a run's frame passes
/// when at most `budget` of the reference's pixels differ by more than `tolerance` in some
/// channel. Depth is the exact tier: the frame's millimetres (as depth_NNNN.png holds them) must
/// have the recorded FNV-1a hash and count of valid pixels, since the depth noise is seeded and
/// deterministic. The colour frame's own hash is recorded too, for the message only.
struct FrameTolerance {
  int downsample = 4;     ///< Block size of the colour reference, pixels.
  int tolerance = 8;      ///< Largest channel difference a reference pixel may have, 0-255.
  double budget = 0.005;  ///< Fraction of reference pixels allowed beyond the tolerance.
};

/// The FNV-1a 64-bit hash of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
std::uint64_t Fnv1a64(const std::uint8_t* bytes, size_t size);

/// Writes the golden frames of the run directory `run_dir` (its frames/rgb_NNNN.png and
/// depth_NNNN.png) into `golden_dir`: frames.json (per frame the file names, size, colour hash,
/// depth hash and valid-pixel count, and `tolerance`) and frames/rgb_NNNN.png, the downsampled
/// colour references. Removes them from `golden_dir` when the run has no frames.
void WriteGoldenFrames(const std::string& run_dir, const std::string& golden_dir,
                       const FrameTolerance& tolerance = {});

/// Compares the frames of `run_dir` with golden_dir/frames.json and its references. Each
/// failure names the frame file; a colour failure names its worst pixel and both values.
GoldenResult CompareFramesWithGolden(const std::string& run_dir, const std::string& golden_dir);

}  // namespace ipsim::app
