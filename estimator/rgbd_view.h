#pragma once

/// @file
/// The estimator's view of one RGB-D frame and of the camera that took it. The estimator owns
/// these small types (rather than taking robot:: or sensors:: ones) so that it depends on
/// nothing but the world description; the command line converts a backend's frames into them.

#include <cstdint>

namespace ipsim::estimator {

/// Pinhole intrinsics in the computer-vision camera frame C (x right, y down, z forward); pixel
/// (u, v) is column u, row v from the top left, with pixel centres at integer coordinates.
struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
};

/// A registered colour and depth frame, not owning its pixels (they must outlive the call that
/// receives the view).
struct RgbdView {
  double time = 0.0;                  ///< Seconds.
  int width = 0;                      ///< Pixels; must match the camera's.
  int height = 0;                     ///< Pixels; must match the camera's.
  const std::uint8_t* rgb = nullptr;  ///< width * height * 3 bytes, row-major, top row first.
  const float* depth_m = nullptr;     ///< width * height metres along z_C; NaN: no return.
  /// Optional, width * height: nonzero where the pixel shows the robot itself (its self-filter),
  /// which no feature may come from.
  const std::uint8_t* ignore = nullptr;
};

}  // namespace ipsim::estimator
