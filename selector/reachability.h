#pragma once

/// @file
/// The robot-consistency part of constrain(a): whether the arm reaches every pose of an action's
/// hand command, within its joint limits and without a reconfiguration on the way.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/pose.h"
#include "robot/wam_kinematics.h"
#include "robot/wrist_reach.h"
#include "world/joint_impedance_gains.h"
#include "world/mesh_io.h"
#include "world/soft_hand.h"

namespace ipsim::selector {

/// The arm that executes the selected action, as the selector checks it.
struct ArmReach {
  robot::ArmKinematics arm;
  common::Pose X_WA;        ///< The arm's base in the world.
  common::Pose X_TH;        ///< The hand frame H in the arm's tip frame T.
  Eigen::VectorXd q_start;  ///< Where the arm starts (the first solve's seed).
  /// Each pose's solve. The first pose, far from q_start, may take first_pose_restarts random
  /// restarts; the later ones start from the previous pose's solution and take ik.max_restarts.
  robot::InverseKinematicsOptions ik;
  int first_pose_restarts = 30;
  /// Largest joint change between two checked poses of the path, rad.
  double max_joint_jump = 0.3;
  /// Poses checked between two knots of the hand command (besides the knots themselves).
  int poses_between_knots = 1;
  /// The gains of the arm's joint impedance controller. Set, the reduced world holds the hand
  /// with the arm's impedance along the checked path (AttachArmImpedance); empty, with the
  /// hand's own wrist spring.
  world::JointImpedanceGains gains = {};
  /// Set (robot::FindWristReach), a pose whose wrist centre lies beyond the arm's range by more
  /// than wrist_slack metres fails without an inverse-kinematics solve.
  std::optional<robot::WristReach> wrist = std::nullopt;
  double wrist_slack = 0.002;
};

/// The verdict on one command.
struct ReachCheck {
  bool feasible = false;
  std::string reason;  ///< Why not; empty when feasible.
  int solves = 0;      ///< Inverse-kinematics solves made.
  /// The arm's configuration at each checked time of the command (up to the first failure).
  std::vector<double> times;
  std::vector<Eigen::VectorXd> q;

  /// The checked path's configuration at time t, linear between checked times (held outside).
  /// Requires at least one checked pose.
  Eigen::VectorXd ConfigurationAt(double t) const;
};

/// Whether every pose that CheckReach() would solve for puts the arm's wrist centre within its
/// range (ArmReach::wrist; true without one): a necessary condition of reach, in microseconds.
/// `t_out`, if given, receives the time of the first pose that fails.
bool WristAdmits(const ArmReach& reach, const world::HandCommand& command, double* t_out = nullptr);

/// Solves the arm's inverse kinematics at every knot of `command` (and poses_between_knots
/// between two), each seeded by the previous solution, and fails at the first pose out of reach
/// or the first joint jump; a command that WristAdmits() rejects fails before any solve.
/// Deterministic.
ReachCheck CheckReach(const ArmReach& reach, const world::HandCommand& command);

/// Sets `command`'s wrist impedance (world::HandCommand::wrist) at every knot to the arm's
/// (robot::HandImpedance) along the path `check` found, the knot at time t taken where the
/// checked command was at t + time_shift (a command without the reach starts time_shift earlier
/// than the robot's). Does nothing when `reach` has no gains or `check` is not feasible.
void AttachArmImpedance(const ArmReach& reach, const ReachCheck& check, double time_shift,
                        world::HandCommand* command);

/// The triangles of `mesh_W` that the hand can touch at all: those with a vertex within the
/// arm's reach of its first joint (ArmKinematics::reach()) plus the hand frame's offset from the
/// tip plus `hand_extent` (how far from the hand frame's origin the hand grasps, metres). Every
/// grasp on a dropped triangle would fail the reach check, so this changes no verdict; it only
/// keeps samplers from proposing there.
world::TriangleMesh WithinReach(const ArmReach& reach, const world::TriangleMesh& mesh_W,
                                double hand_extent);

}  // namespace ipsim::selector
