#pragma once

/// @file
/// A demonstration watched by the robot's camera: the object moved by scripted interactions (a
/// person pulling the handle, as the paper's runs begin), the robot's arm out of the scene. The
/// estimator sees it through the same Backend interface as the robot's own actions.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot/backend.h"
#include "robot/sim_backend.h"
#include "world/articulated_object.h"
#include "world/scripted_interaction.h"
#include "world/simulation.h"

namespace ipsim::robot {

/// A Backend with no arm (num_arm_joints() == 0, the wrist reads nothing) over an object moved by
/// scripted interactions and watched by a static simulated camera. A diverging simulation throws
/// BackendError from AdvanceTo(); the ground-truth accessors are for outputs and tests.
class DemonstrationBackend : public Backend {
 public:
  /// Builds the world at rest. `camera` may be absent (a demonstration nobody watches). Throws
  /// std::invalid_argument for an invalid object, interaction or settings.
  DemonstrationBackend(const world::ArticulatedObject& object,
                       const std::vector<world::Interaction>& interactions,
                       const world::SimulationSettings& settings,
                       const std::optional<SimCamera>& camera);
  ~DemonstrationBackend() override;

  int num_arm_joints() const override { return 0; }
  double Now() const override;
  void AdvanceTo(double time) override;
  /// The empty arm's state (no joints) at Now().
  common::ArmState GetArmState() const override;
  /// Accepts only the empty command: there is no arm to move.
  void CommandArm(const common::ArmCommand& command) override;
  /// Throws BackendError: there is no hand to actuate.
  void CommandHand(double pressure) override;
  /// A zero wrench at Now(): no hand loads the wrist.
  common::Wrench GetWristWrench() const override;
  void TareWristSensor() override {}
  /// Renders the object (and the room) now, if there is a camera.
  std::optional<common::RgbdFrame> GetRgbdFrame() const override;
  std::optional<common::CameraCalibration> GetCameraCalibration() const override;

  /// Ground truth for outputs: the columns and a row of the world's state now (as
  /// world::Simulate() writes them), and the outcome so far.
  std::vector<std::string> ObjectColumns() const;
  std::vector<double> SampleObject();
  world::SimulationResult Outcome() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ipsim::robot
