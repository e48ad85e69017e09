#pragma once

/// @file
/// One registered colour and depth image: what the renderer makes, a backend returns, a log
/// stores and the estimator reads.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ipsim::common {

/// A registered colour and depth image: depth_m[i] belongs to the same pixel as rgb[3i..3i+2].
struct RgbdFrame {
  double time = 0.0;  ///< Seconds on the clock of whatever took it.
  int width = 0;      ///< Pixels.
  int height = 0;     ///< Pixels.
  /// 8-bit RGB triples, row-major with the top row first: pixel (u, v) at 3 (v width + u).
  std::vector<std::uint8_t> rgb;
  /// Depth along the camera's z axis (not along the ray), metres, row-major with the top row
  /// first; NaN where nothing returned.
  std::vector<float> depth_m;

  /// The depth of pixel (u, v), metres (NaN: no return).
  float depth(int u, int v) const { return depth_m[static_cast<std::size_t>(v) * width + u]; }
  /// Channel c (0 red, 1 green, 2 blue) of pixel (u, v).
  std::uint8_t color(int u, int v, int c) const {
    return rgb[3 * (static_cast<std::size_t>(v) * width + u) + c];
  }
};

}  // namespace ipsim::common
