#pragma once

/// @file
/// Kinematics of the 7-DoF Barrett WAM: its published Denavit-Hartenberg table, forward
/// kinematics and geometric Jacobian of a serial chain taken from an imported URDF, and a damped
/// least-squares inverse kinematics that respects joint limits and restarts deterministically.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/name_value.h"
#include "world/articulated_object.h"

namespace ipsim::robot {

/// One row of a classic (standard) Denavit-Hartenberg table: the transform from frame i-1 to
/// frame i is Rz(q_i + theta_offset) Tz(d) Tx(a) Rx(alpha).
struct DhParameters {
  double a = 0.0;             ///< Metres, along x_i.
  double alpha = 0.0;         ///< Radians, about x_i.
  double d = 0.0;             ///< Metres, along z_{i-1}.
  double theta_offset = 0.0;  ///< Radians, added to the joint angle.
};

/// The 7-DoF WAM's DH table (libbarrett wam7w.conf, with frame 7 on the tool flange).
std::array<DhParameters, 7> WamDhTable();

/// Lower and upper bounds of each joint of an arm, in radians (revolute) or metres (prismatic);
/// an unlimited joint has infinite bounds. Not to be confused with common::JointLimits, the limit
/// stop of a single joint of an articulated object.
struct JointRanges {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

/// The 7-DoF WAM's joint ranges, the same as in scenarios/robots/wam7.urdf.
JointRanges WamJointRanges();

/// X_0F_7: the pose of DH frame 7 in frame 0 at joint angles `q` (7 entries).
common::Pose DhForwardKinematics(const std::array<DhParameters, 7>& table,
                                 const Eigen::VectorXd& q);

/// X_0F_i for i = 1..7, the poses of all DH frames in frame 0 at joint angles `q` (7 entries).
std::array<common::Pose, 7> DhFramePoses(const std::array<DhParameters, 7>& table,
                                         const Eigen::VectorXd& q);

/// Kinematics of a serial chain of an articulated object (a robot arm imported from URDF), from
/// a base link B to a tip link T. Revolute and prismatic joints along the chain are its joints q,
/// in chain order; rigid joints are folded into the fixed transforms.
class ArmKinematics {
 public:
  /// Walks `object`'s tree from `tip_link` up to `base_link`. Throws std::invalid_argument if a
  /// link does not exist, the base is not an ancestor of the tip, or the chain has no joint.
  ArmKinematics(const world::ArticulatedObject& object, const std::string& base_link,
                const std::string& tip_link);

  /// The number of joints (degrees of freedom) of the chain.
  int num_joints() const { return static_cast<int>(joints_.size()); }
  /// The joints' names, base to tip.
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// The name of each joint's child link, base to tip.
  const std::vector<std::string>& link_names() const { return link_names_; }
  /// The joints' bounds.
  const JointRanges& joint_limits() const { return limits_; }

  /// Whether every q_i lies within its bounds widened by `tolerance`.
  bool IsWithinLimits(const Eigen::VectorXd& q, double tolerance = 0.0) const;
  /// `q` with every entry clamped into its bounds.
  Eigen::VectorXd ClampToLimits(const Eigen::VectorXd& q) const;

  /// X_BT, the tip link's pose in the base link at `q`.
  common::Pose ForwardKinematics(const Eigen::VectorXd& q) const;
  /// X_BL for the child link L of every joint, base to tip (the last is X_BT unless rigid
  /// joints follow the last joint).
  std::vector<common::Pose> LinkPoses(const Eigen::VectorXd& q) const;
  /// The 6 x n geometric Jacobian of the tip at `q`, expressed in B: rows 0-2 map qdot to the
  /// tip's angular velocity w_BT_B, rows 3-5 to the velocity of its origin v_BTo_B (the
  /// spatial-velocity order of Drake, angular first).
  Eigen::MatrixXd GeometricJacobian(const Eigen::VectorXd& q) const;

  /// An upper bound on the distance from the first joint's origin to the tip's origin over all
  /// configurations (the sum of the chain's link offsets); a target farther away is unreachable.
  double reach() const { return reach_; }
  /// The first joint's origin in B, the centre of the sphere of radius reach().
  const Eigen::Vector3d& p_BoJ1o_B() const { return p_BoJ1o_B_; }

 private:
  struct ChainJoint {
    common::Pose X_PJ;  // Joint frame in the previous joint's child frame (rigid joints folded).
    Eigen::Vector3d axis_J;
    bool revolute = true;  // Otherwise prismatic.
  };

  void CheckSize(const Eigen::VectorXd& q) const;
  static common::Pose JointMotion(const ChainJoint& joint, double q);

  std::vector<ChainJoint> joints_;
  common::Pose X_LastT_;  // Tip in the last joint's child frame (rigid joints after it).
  std::vector<std::string> joint_names_;
  std::vector<std::string> link_names_;
  JointRanges limits_;
  double reach_ = 0.0;
  Eigen::Vector3d p_BoJ1o_B_ = Eigen::Vector3d::Zero();
};

/// Settings of SolveInverseKinematics.
struct InverseKinematicsOptions {
  double position_tolerance = 1e-4;     ///< Metres: |p_target - p_BTo_B| at success.
  double orientation_tolerance = 1e-3;  ///< Radians: angle of R_target R_BT^T at success.
  int max_iterations = 100;             ///< Per attempt.
  /// Attempts from random configurations within the limits after the one from the seed.
  int max_restarts = 100;
  /// The search stops once this many attempts have succeeded (or the restarts are spent) and
  /// returns the success closest to the seed; 1 returns the first success.
  int solutions_to_compare = 3;
  /// Seed of the random restart configurations (SplitMix64).
  std::uint64_t seed = 0x5eed'1a2b'3c4d'5e6fULL;
  /// Levenberg-Marquardt damping floor added to the error-dependent damping (Sugihara 2011).
  double damping_floor = 1e-3;
  /// Per-iteration caps on the corrected error (the linearization holds only nearby) and on the
  /// largest joint step.
  double max_position_step = 0.1;     ///< Metres.
  double max_orientation_step = 0.5;  ///< Radians.
  double max_joint_step = 0.5;        ///< Radians or metres.
  /// An attempt is abandoned when its error has not dropped below this fraction of its best
  /// value within `stall_iterations` iterations (a local minimum, usually at a joint limit).
  double stall_ratio = 0.99;
  int stall_iterations = 15;

  /// Declares every field once, for the scenario reader and writer and the docs.
  template <typename Archive>
  void Serialize(Archive* a) {
    using common::Field;
    a->Visit(Field("position_tolerance", &position_tolerance)
                 .Unit("m")
                 .Positive()
                 .Doc("Position error at which a solution succeeds."));
    a->Visit(Field("orientation_tolerance", &orientation_tolerance)
                 .Unit("rad")
                 .Positive()
                 .Doc("Orientation error at which a solution succeeds."));
    a->Visit(Field("max_iterations", &max_iterations).AtLeast(1).Doc("Iterations per attempt."));
    a->Visit(Field("max_restarts", &max_restarts)
                 .NonNegative()
                 .Doc("Attempts from random configurations after the one from the seed."));
    a->Visit(Field("solutions_to_compare", &solutions_to_compare)
                 .AtLeast(1)
                 .Doc("Successes after which the one closest to the seed is returned."));
    // No `seed` key: a scenario roots it at its RandomStream::kInverseKinematics.
    a->Visit(Field("damping_floor", &damping_floor)
                 .NonNegative()
                 .Doc("Levenberg-Marquardt damping added to the error-dependent damping."));
    a->Visit(Field("max_position_step", &max_position_step)
                 .Unit("m")
                 .Positive()
                 .Doc("Cap on the corrected position error per iteration."));
    a->Visit(Field("max_orientation_step", &max_orientation_step)
                 .Unit("rad")
                 .Positive()
                 .Doc("Cap on the corrected orientation error per iteration."));
    a->Visit(Field("max_joint_step", &max_joint_step)
                 .Unit("rad or m")
                 .Positive()
                 .Doc("Cap on the largest joint step per iteration."));
    a->Visit(Field("stall_ratio", &stall_ratio)
                 .InRange(0.0, 1.0)
                 .Doc("An attempt stalls when its error stays above this fraction of its best."));
    a->Visit(Field("stall_iterations", &stall_iterations)
                 .AtLeast(1)
                 .Doc("Iterations without progress after which an attempt is abandoned."));
  }
};

/// The outcome of SolveInverseKinematics. q is always finite and within the joint limits, and
/// no field is NaN (the errors are infinite for a non-finite target).
struct InverseKinematicsResult {
  bool success = false;
  /// The solution, or on failure the configuration with the smallest error found.
  Eigen::VectorXd q;
  double position_error = 0.0;     ///< Metres, at q.
  double orientation_error = 0.0;  ///< Radians, at q.
  int iterations = 0;              ///< Summed over all attempts.
  int restarts = 0;                ///< Attempts started after the one from the seed.
  std::string failure_reason;      ///< Empty on success.
};

/// Finds q within `arm`'s joint limits with ForwardKinematics(q) = X_BT_target (position and
/// orientation) by damped least squares (Levenberg-Marquardt with error-dependent damping),
/// keeping joints at a bound out of the step that would push them beyond it. The first attempt
/// starts from `q_seed` (clamped into the limits), later ones from random configurations of a
/// SplitMix64 stream; among the successes it returns the one nearest to `q_seed` (Euclidean in
/// joint space, earliest on ties). Deterministic: the same inputs give the same q bit for bit.
/// Targets beyond arm.reach() fail at once. Throws std::invalid_argument if `q_seed` has the
/// wrong size or is not finite.
InverseKinematicsResult SolveInverseKinematics(const ArmKinematics& arm,
                                               const common::Pose& X_BT_target,
                                               const Eigen::VectorXd& q_seed,
                                               const InverseKinematicsOptions& options = {});

}  // namespace ipsim::robot
