#pragma once

/// @file
/// The vocabulary of a single-DoF joint shared by the world, the robot and the estimator: its type,
/// its limit stops, and one joint hypothesis in the world frame (what an action actuates).

#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "common/pose.h"

namespace ipsim::common {

/// The joint types of the paper. An articulated object's joints are rigid, prismatic or
/// revolute; "disconnected" (the child moves freely of the parent) exists only in a belief. The
/// values index the estimator's type probabilities.
enum class JointType { kRigid = 0, kPrismatic = 1, kRevolute = 2, kDisconnected = 3 };

/// The number of JointType values.
inline constexpr int kNumJointTypes = 4;

/// The name used in scenario files and outputs: "rigid", "prismatic", "revolute" or
/// "disconnected".
const char* ToString(JointType type);

/// The type named `name` (as ToString() writes it), or none.
std::optional<JointType> ParseJointType(std::string_view name);

/// Limit stops of one joint, in metres (prismatic) or radians (revolute).
struct JointLimits {
  double lower = 0.0;  ///< m or rad.
  double upper = 0.0;  ///< m or rad.
  /// Stiffness of the compliant stop beyond a limit, N/m or N m/rad.
  double stop_stiffness = 1e4;
  /// Hunt-Crossley dissipation of the stop, s/m (or s/rad): 0 is elastic.
  double stop_dissipation = 10.0;
};

/// One hypothesis of a single joint in the world frame W: what an action needs to follow the
/// joint (the estimator's most probable model, or the ground truth in scripted runs).
struct JointModel {
  JointType type = JointType::kPrismatic;
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitX();  ///< Unit; positive q moves along it.
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  ///< A point on a revolute axis.
  double q = 0.0;                                     ///< Current configuration, m or rad.
  double range_lower = 0.0;  ///< Borders of the range observed so far, m or rad.
  double range_upper = 0.0;
};

/// X: the rigid motion, in W, that `joint` gives every point of its child when its configuration
/// changes by dq (identity for a rigid or disconnected joint).
Pose JointMotion(const JointModel& joint, double dq);

/// The configuration change of `joint` whose motion (JointMotion) comes nearest the rigid motion
/// `X` (in W) at the point p_W: for a prismatic joint the displacement of p_W along the axis, for a
/// revolute one the rotation's angle about the axis. A tracked pose's small rotation off a
/// drawer's slide, or its slip along a door's hinge, does not count. 0 for other types.
double JointDisplacement(const JointModel& joint, const Pose& X, const Eigen::Vector3d& p_W);

}  // namespace ipsim::common
