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

#include "common/camera.h"
#include "common/rgbd_frame.h"
#include "common/robot_signals.h"

namespace ipsim::robot {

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
  virtual common::ArmState GetArmState() const = 0;

  /// Sets the arm's impedance set point (sizes num_arm_joints()).
  virtual void CommandArm(const common::ArmCommand& command) = 0;

  /// Sets the hand's actuation pressure, in [0, 1] of its working pressure.
  virtual void CommandHand(double pressure) = 0;

  /// The wrist sensor's wrench now (in simulation: ideal, or through the sensor model when the
  /// robot description asks for it).
  virtual common::Wrench GetWristWrench() const = 0;

  /// Tares the wrist sensor as its bias command does: readings from now on are relative to the
  /// load of the latest readings (take them with the hand at rest and free).
  virtual void TareWristSensor() = 0;

  /// The latest RGB-D frame, if the backend has a camera.
  virtual std::optional<common::RgbdFrame> GetRgbdFrame() const = 0;

  /// The calibration of the camera whose frames GetRgbdFrame() returns; none without a camera.
  virtual std::optional<common::CameraCalibration> GetCameraCalibration() const = 0;
};

}  // namespace ipsim::robot
