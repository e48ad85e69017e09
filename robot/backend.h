#pragma once

/// @file
/// The robot as the estimator and the selector see it, simulated or real: timestamped arm state,
/// arm and hand commands, the wrist wrench, RGB-D frames and the clock. No simulator types: a lab
/// backend implements the same interface on the real WAM.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sensors/camera.h"

namespace ipsim::robot {

/// The arm's joint state at `time`.
struct ArmState {
  double time = 0.0;       ///< Seconds on the backend's clock.
  Eigen::VectorXd q;       ///< Joint angles, rad.
  Eigen::VectorXd qdot;    ///< Joint speeds, rad/s.
  Eigen::VectorXd torque;  ///< Commanded joint torques being applied, N m.
};

/// A joint-space impedance set point; takes effect at the controller's next cycle.
struct ArmCommand {
  Eigen::VectorXd q_desired;
  Eigen::VectorXd qdot_desired;
};

/// The wrench the hand exerts on the wrist force-torque sensor, in the sensor frame S (which is
/// the hand frame H at the sensor's mounting face: z_S along the approach direction).
struct Wrench {
  double time = 0.0;
  Eigen::Vector3d force_S = Eigen::Vector3d::Zero();   ///< N.
  Eigen::Vector3d torque_S = Eigen::Vector3d::Zero();  ///< N m, about S's origin.
};

/// A registered colour and depth image.
struct RgbdFrame {
  double time = 0.0;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3, row-major, top row first.
  std::vector<float> depth_m;     ///< width * height metres; NaN where there is no return.
};

/// What a consumer of RGB-D frames needs to know about the (static) camera that took them.
struct CameraCalibration {
  sensors::CameraIntrinsics intrinsics;
  /// The camera frame C in the world W: X_WC * p_C is the world position of a point p_C given
  /// in C, the computer-vision frame of sensors/camera.h (x right, y down, z forward).
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
};

/// A backend that cannot go on (a diverged simulation, a dropped connection to the robot).
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The interface through which the estimator and the selector talk to a robot.
class Backend {
 public:
  virtual ~Backend() = default;

  /// The number of arm joints (7 for the WAM).
  virtual int num_arm_joints() const = 0;

  /// The backend's clock, seconds.
  virtual double Now() const = 0;

  /// Lets time pass until `time` (>= Now()) with the current commands: a simulator integrates, a
  /// real robot blocks on wall time. Throws BackendError if the robot cannot go on.
  virtual void AdvanceTo(double time) = 0;

  /// The arm's state now.
  virtual ArmState GetArmState() const = 0;

  /// Sets the arm's impedance set point (sizes num_arm_joints()).
  virtual void CommandArm(const ArmCommand& command) = 0;

  /// Sets the hand's actuation pressure, in [0, 1] of its working pressure.
  virtual void CommandHand(double pressure) = 0;

  /// The wrist sensor's wrench now (in simulation: ideal, or through the sensor model when the
  /// robot description asks for it).
  virtual Wrench GetWristWrench() const = 0;

  /// Tares the wrist sensor as its bias command does: readings from now on are relative to the
  /// load of the latest readings (take them with the hand at rest and free).
  virtual void TareWristSensor() = 0;

  /// The latest RGB-D frame, if the backend has a camera.
  virtual std::optional<RgbdFrame> GetRgbdFrame() const = 0;

  /// The calibration of the camera whose frames GetRgbdFrame() returns; none without a camera.
  virtual std::optional<CameraCalibration> GetCameraCalibration() const = 0;
};

}  // namespace ipsim::robot
