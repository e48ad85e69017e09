#pragma once

/// @file
/// The header of the tiny logs (3 x 2 pixels, 3 arm joints) that the log tests and the log
/// fuzzer's seed corpus are written with.

#include <Eigen/Geometry>

#include "sensors/interaction_log.h"

namespace ipsim::testing {

/// A 3 x 2 camera with distinct intrinsics and a rotated pose, 3 arm joints, empty metadata.
inline sensors::LogHeader TinyLogHeader() {
  sensors::LogHeader h;
  h.num_arm_joints = 3;
  h.camera.intrinsics = {3, 2, 100.0, 101.0, 1.25, 0.75, 0.2, 8.0};
  h.camera.X_WC.R =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  h.camera.X_WC.p = {0.1, -2.0, 1.5};
  return h;
}

}  // namespace ipsim::testing
