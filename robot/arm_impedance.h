#pragma once

/// @file
/// The Cartesian impedance that an arm under joint impedance control presents at its hand: what
/// the selector's reduced world holds the hand with, so that a simulated action feels the arm
/// the robot executes it with.

#include <Eigen/Core>

#include "common/pose.h"
#include "robot/wam_kinematics.h"
#include "world/joint_impedance_gains.h"
#include "world/soft_hand.h"

namespace ipsim::robot {

/// The hand's impedance when `arm` (base at X_WA, hand frame H at X_TH on the tip T) holds
/// configuration q under joint stiffness K_q and damping D_q (`gains`): quasi-statically, a
/// wrench W on the hand deflects the joints by K_q^-1 J^T W, so the hand's compliance is
/// J K_q^-1 J^T and its stiffness the inverse (likewise the damping from D_q), with J the hand
/// frame's geometric Jacobian in the world, angular rows first. Directions the arm cannot move
/// the hand in (at a singularity) come out stiff: their compliance is floored at 1e-9 of the
/// largest. The arm's own inertia behind the hand is not part of it. Throws
/// std::invalid_argument when the gains do not match the arm or are not positive.
world::WristImpedance HandImpedance(const ArmKinematics& arm, const common::Pose& X_WA,
                                    const common::Pose& X_TH, const Eigen::VectorXd& q,
                                    const world::JointImpedanceGains& gains);

}  // namespace ipsim::robot
