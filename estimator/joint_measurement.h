#pragma once

/// @file
/// One observation of the relative pose of two bodies, the input of the joint-model level.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ipsim::estimator {

/// One observation of body B relative to body A at `time`: B's origin position in A, and
/// optionally B's orientation in A (tracks from the TUM data have positions only).
struct JointMeasurement {
  double time = 0.0;                               ///< Seconds.
  Eigen::Vector3d p_AB = Eigen::Vector3d::Zero();  ///< Metres.
  std::optional<Eigen::Quaterniond> R_AB;          ///< Absent for position-only tracks.
  double position_sigma = 0.005;  ///< Metres, standard deviation of each coordinate.
  double rotation_sigma = 0.02;   ///< Radians, standard deviation per axis.
};

}  // namespace ipsim::estimator
