#pragma once

/// @file
/// The position part of an arm's reach, for arms whose first three joint axes meet in one point
/// (a spherical shoulder) and whose last three do too (a spherical wrist), as the WAM's: the
/// wrist centre's distance from the shoulder depends on the elbow alone, so a tip pose whose
/// wrist centre lies outside that distance's range is out of reach whatever its orientation.
/// It rejects such poses in microseconds, before an inverse-kinematics solve spends restarts on
/// them.

#include <optional>

#include <Eigen/Core>

#include "common/pose.h"
#include "robot/wam_kinematics.h"

namespace ipsim::robot {

/// Where a spherical-wrist arm's wrist centre can be.
struct WristReach {
  Eigen::Vector3d p_TWc_T = Eigen::Vector3d::Zero();  ///< The wrist centre in the tip frame T.
  Eigen::Vector3d p_BSo_B = Eigen::Vector3d::Zero();  ///< The shoulder in the base frame B.
  /// The wrist centre's distances from the shoulder over the joints' ranges (from a dense
  /// sample of configurations, so the true range may be wider by a fraction of a millimetre).
  double min_distance = 0.0, max_distance = 0.0;

  /// The wrist centre's distance from the shoulder when the tip is at X_BT.
  double WristDistance(const common::Pose& X_BT) const { return (X_BT * p_TWc_T - p_BSo_B).norm(); }
  /// Whether the tip pose X_BT puts the wrist centre within the range widened by `slack`
  /// (metres): false means that no configuration reaches X_BT.
  bool Admits(const common::Pose& X_BT, double slack) const {
    const double d = WristDistance(X_BT);
    return d >= min_distance - slack && d <= max_distance + slack;
  }
};

/// The WristReach of `arm`, or unset for an arm of fewer than six joints, with a prismatic joint
/// among its first or last three, or whose first or last three axes do not meet within
/// `tolerance` metres. The distance range comes from `samples` configurations drawn uniformly
/// within the joints' ranges (unlimited joints over a turn) by a fixed stream. Deterministic.
std::optional<WristReach> FindWristReach(const ArmKinematics& arm, double tolerance = 1e-4,
                                         int samples = 20000);

}  // namespace ipsim::robot
