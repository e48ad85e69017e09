#pragma once

/// @file
/// Comparison of a run's outputs with approved ("golden") outputs, in the three tiers of
/// DESIGN.md: exact for discrete values, per-channel tolerance for continuous ones, and a report
/// of the first diverging time and the worst channel.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "common/name_value.h"
#include "world/time_series.h"

namespace ipsim::app {

/// A value a passes against golden value b when |a - b| <= atol + rtol * |b|.
struct Tolerance {
  double atol = 1e-9;  ///< Absolute tolerance, in the value's unit.
  double rtol = 1e-6;  ///< Relative tolerance.

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("atol", &atol)
                 .NonNegative()
                 .Doc("Absolute tolerance: a passes against golden b when abs(a - b) <= atol + "
                      "rtol abs(b)."));
    a->Visit(Field("rtol", &rtol).NonNegative().Doc("Relative tolerance."));
  }
};

/// The outcome of a comparison: `ok`, or the reasons it failed, each a readable line.
struct GoldenResult {
  bool ok = true;
  std::vector<std::string> failures;
};

/// Compares two summary.json documents. Objects must have the same keys and arrays the same
/// length; strings, booleans, null and integer numbers must be equal exactly; floating-point
/// numbers within `tol`. Each failure names the JSON path (e.g. "joints.drawer.final_q").
GoldenResult CompareSummaries(const nlohmann::json& actual, const nlohmann::json& golden,
                              const Tolerance& tol);

/// Compares two time series: the same columns in the same order and the same number of rows
/// (exact), then every cell within `tol`. On failure it reports the first diverging time (value of
/// column "t" at the first row with any cell out of tolerance) and the worst channel (the column
/// with the largest |a - b| / (atol + rtol |b|), with its time and both values).
GoldenResult CompareSeries(const world::TimeSeries& actual, const world::TimeSeries& golden,
                           const Tolerance& tol);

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

/// Compares the run directory `run_dir` with the golden directory `golden_dir`: every file that
/// the golden directory holds (summary.json by CompareSummaries, *.csv by CompareSeries,
/// frames.json by CompareFramesWithGolden, any other file byte for byte) must exist in the run
/// directory and match. A missing golden directory is a
/// failure that says how to create it (`ipsim golden update`).
GoldenResult CompareRunWithGolden(const std::string& run_dir, const std::string& golden_dir,
                                  const Tolerance& tol);

}  // namespace ipsim::app
