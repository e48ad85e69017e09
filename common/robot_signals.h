#pragma once

/// @file
/// The robot's own signals, the same from a simulator, a log or the lab robot: the arm's joint
/// state and command and the wrist wrench.

#include <Eigen/Core>

namespace ipsim::common {

/// The arm's joint state at `time`.
struct ArmState {
  double time = 0.0;       ///< Seconds on the backend's clock.
  Eigen::VectorXd q;       ///< Joint angles, rad.
  Eigen::VectorXd qdot;    ///< Joint speeds, rad/s.
  Eigen::VectorXd torque;  ///< Commanded joint torques being applied, N m.
};

/// A joint-space impedance set point; takes effect at the controller's next cycle.
struct ArmCommand {
  Eigen::VectorXd q_desired;     ///< rad.
  Eigen::VectorXd qdot_desired;  ///< rad/s.
};

/// The wrench the hand exerts on the wrist force-torque sensor, in the sensor frame S (which is
/// the hand frame H at the sensor's mounting face: z_S along the approach direction).
struct Wrench {
  double time = 0.0;                                   ///< Seconds.
  Eigen::Vector3d force_S = Eigen::Vector3d::Zero();   ///< N.
  Eigen::Vector3d torque_S = Eigen::Vector3d::Zero();  ///< N m, about S's origin.
};

}  // namespace ipsim::common
