#pragma once

/// @file
/// The gains of the simulated arm's joint impedance controller, and the default choice of them.

#include <string>

#include <Eigen/Core>

namespace ipsim::world {

/// Gains of a joint impedance controller, one entry per controlled joint, in the order of the
/// controller's joint list.
struct JointImpedanceGains {
  Eigen::VectorXd stiffness;     ///< K, N m/rad (N/m for a prismatic joint), >= 0.
  Eigen::VectorXd damping;       ///< D, N m s/rad (N s/m), >= 0.
  Eigen::VectorXd torque_limit;  ///< |tau| <= limit, N m (N), > 0; may be infinite.
  double period = 0.002;         ///< Control period, seconds (500 Hz as on the WAM).
  bool gravity_compensation = true;
};

/// Checks `gains` for `num_joints` controlled joints; returns an empty string if they are usable,
/// or a message naming the first problem (e.g. "damping[2]: negative (-1.000000)").
std::string Validate(const JointImpedanceGains& gains, int num_joints);

/// Gains for an arm from its mass matrix M (controlled joints, in order): each joint critically
/// damped at the natural frequency `omega` (rad/s), with stiffness and damping capped so that the
/// zero-order hold at `period` stays stable (D period / (M^-1)_ii^-1 <= 0.5), and torques limited
/// to 60 N m.
JointImpedanceGains DefaultArmGains(const Eigen::MatrixXd& M, double omega, double period);

}  // namespace ipsim::world
